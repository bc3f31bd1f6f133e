# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``PointerPolicy``: SB3's actor-critic with the item-pointer actor.

The actor is :func:`darkstore_picker.checkpoint.build_pointer_actor` (one home
for the architecture: the picker rebuilds the same module from a zip, and
exports it to ONNX); the critic is a plain MLP on the whole observation. The
actor outputs the four move logits itself, so SB3's ``action_net`` is the
identity. Select it in a config with ``policy: PointerPolicy`` and
``policy_kwargs.net_arch: {pi: [...], vf: [...]}`` (and optionally
``policy_kwargs.prev_move_logits``, :data:`darkstore_picker.checkpoint.PREV_MOVE_LOGITS`).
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
                 vf: tuple[int, ...], activation: str, prev_move_logits: str = 'off') -> None:
        super().__init__()
        self.actor = build_pointer_actor(max_items, pi, activation, obs_size, prev_move_logits)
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

    def __init__(self, *args: Any, max_items: int = 10, prev_move_logits: str = 'off',
                 **kwargs: Any) -> None:
        self.max_items = int(max_items)
        self.prev_move_logits = str(prev_move_logits)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        arch = self.net_arch if isinstance(self.net_arch, dict) else {'pi': self.net_arch,
                                                                      'vf': self.net_arch}
        pi = tuple(int(h) for h in arch.get('pi', [64, 64]))
        vf = tuple(int(h) for h in arch.get('vf', [128, 128]))
        self.mlp_extractor = PointerExtractor(self.features_dim, self.max_items, pi, vf,
                                              _ACT_NAMES.get(self.activation_fn, 'relu'),
                                              self.prev_move_logits)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)  # (its orthogonal init also re-draws the gate's last layer)
        self.mlp_extractor.actor.zero_prev_gate()  # the gated actor starts as the 'off' one
        self.action_net = nn.Identity()  # the actor already outputs the logits
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)
