# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``PointerPolicy``: SB3's actor-critic with the item-pointer actor.

The actor is :func:`darkstore_picker.checkpoint.build_pointer_actor` (one home
for the architecture: the picker rebuilds the same module from a zip, and
exports it to ONNX); the critic is a plain MLP on the whole observation. The
actor outputs the four move logits itself, so SB3's ``action_net`` is the
identity. Select it in a config with ``policy: PointerPolicy`` and
``policy_kwargs.net_arch: {pi: [...], vf: [...]}``.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.policies import ActorCriticPolicy
import torch.nn as nn

from training import ensure_workspace_path

ensure_workspace_path()

from darkstore_picker.checkpoint import build_pointer_actor, mlp, N_ACTIONS  # noqa: E402

_ACT_NAMES = {nn.Tanh: 'tanh', nn.ReLU: 'relu', nn.ELU: 'elu', nn.LeakyReLU: 'leaky_relu'}


class PointerExtractor(nn.Module):
    """SB3 ``mlp_extractor``: ``forward_actor`` gives move logits, ``forward_critic`` a latent."""

    def __init__(self, obs_size: int, max_items: int, pi: tuple[int, ...],
                 vf: tuple[int, ...], activation: str) -> None:
        super().__init__()
        self.actor = build_pointer_actor(max_items, pi, activation, obs_size)
        self.value = mlp(obs_size, vf[:-1], vf[-1], activation)
        self.value_act = nn.ReLU() if activation == 'relu' else nn.Tanh()
        self.latent_dim_pi = N_ACTIONS
        self.latent_dim_vf = int(vf[-1])

    def forward(self, features: Any) -> tuple[Any, Any]:
        """Return ``(actor logits, critic latent)``."""
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: Any) -> Any:
        """Return the four move logits."""
        return self.actor(features)

    def forward_critic(self, features: Any) -> Any:
        """Return the critic's last hidden layer."""
        return self.value_act(self.value(features))


class PointerPolicy(ActorCriticPolicy):
    """Actor-critic whose actor is the item pointer (needs the ``ranked`` observation)."""

    def __init__(self, *args: Any, max_items: int = 10, **kwargs: Any) -> None:
        self.max_items = int(max_items)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        arch = self.net_arch if isinstance(self.net_arch, dict) else {'pi': self.net_arch,
                                                                      'vf': self.net_arch}
        pi = tuple(int(h) for h in arch.get('pi', [64, 64]))
        vf = tuple(int(h) for h in arch.get('vf', [128, 128]))
        self.mlp_extractor = PointerExtractor(self.features_dim, self.max_items, pi, vf,
                                              _ACT_NAMES.get(self.activation_fn, 'relu'))

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        self.action_net = nn.Identity()  # the actor already outputs the logits
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)
