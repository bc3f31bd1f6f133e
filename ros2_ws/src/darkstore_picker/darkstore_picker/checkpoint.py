# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Training checkpoints read without unpickling, and their export to ONNX.

An SB3 zip holds ``data`` (JSON whose class and schedule fields are base64
pickles), ``policy.pth`` (the network's state dict, ``torch.save``) and optimiser
state. :func:`load_actor` reads only ``policy.pth``, with
``torch.load(weights_only=True)``, which refuses any pickle opcode that would
build an arbitrary object (a ``__reduce__`` that runs code raises
``UnpicklingError`` before anything runs); ``data`` is never decoded. The
actor network is rebuilt from the training config recorded in the model card
(``net_arch``, ``activation_fn``, observation size) and the weights are loaded
strictly: a missing, extra or misshapen tensor is an error.

:func:`export_onnx` writes that actor (observation → the action logits) as an
ONNX graph, the form the picker runs with ``onnxruntime``. Imports torch; the
picker at run time does not import this module.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any, Mapping, Sequence
import warnings
import zipfile

import numpy as np

ACTIVATIONS = ('tanh', 'relu', 'elu', 'leaky_relu')
"""Activation names a config may give (``policy_kwargs.activation_fn``)."""

SB3_DEFAULT_NET = (64, 64)
SB3_DEFAULT_ACTIVATION = 'tanh'
N_ACTIONS = 4


class CheckpointError(ValueError):
    """A checkpoint that cannot be read safely or does not fit its config."""


POLICIES = ('MlpPolicy', 'PointerPolicy')
"""Actor architectures: SB3's MLP, or the item-pointer actor (:class:`PointerActor`)."""


def policy_kind(config: Mapping[str, Any]) -> str:
    """Return the actor architecture a training config names (``policy``)."""
    cfg = config.get('darkstore/DarkStore-v0', config)
    kind = str(cfg.get('policy', 'MlpPolicy'))
    if kind not in POLICIES:
        raise CheckpointError(f'unknown policy architecture {kind!r}; choose from {POLICIES}')
    return kind


def actor_spec(config: Mapping[str, Any]) -> tuple[tuple[int, ...], str]:
    """Return ``(hidden sizes, activation)`` of the actor from a training config mapping.

    ``config`` is the resolved run config (``{'darkstore/DarkStore-v0': {...}}``
    or its inner mapping).
    """
    cfg = config.get('darkstore/DarkStore-v0', config)
    pk = dict(cfg.get('policy_kwargs') or {})
    arch = pk.get('net_arch', list(SB3_DEFAULT_NET))
    if isinstance(arch, Mapping):
        arch = arch.get('pi', list(SB3_DEFAULT_NET))
    try:
        hidden = tuple(int(h) for h in arch)
    except (TypeError, ValueError):
        raise CheckpointError(f'net_arch must list layer sizes, got {arch!r}') from None
    act = str(pk.get('activation_fn', SB3_DEFAULT_ACTIVATION))
    if act not in ACTIVATIONS or any(h < 1 for h in hidden):
        raise CheckpointError(f'unsupported actor: net_arch {arch!r}, activation {act!r}')
    return hidden, act


PREV_MOVE_LOGITS = ('off', 'bias', 'gated', 'heading')
"""How the pointer actor's move logits may use the previous move
(``policy_kwargs.prev_move_logits``).

``'off'`` (the default, and every model trained before the option existed): the previous
move reaches only the item scorer's context, i.e. which item the robot heads for.
``'bias'``: two learned scalars add ``w_rev * reverses[a] + w_same * repeats[a]`` to the
logit of each move ``a`` (``reverses[a]``: ``a`` is the opposite of the previous move;
``repeats[a]``: ``a`` is the previous move). ``'gated'``: the same two terms, their
weights given per state by a small learned MLP (32 hidden units) of the robot's context
and the pointer's per-move pull. ``'heading'``: ``'gated'``, and the item scorer also sees,
per item, the change in that item's distance that *repeating* the previous move would bring
from the current cell (``-1`` when going on that way brings the robot nearer it; this is not
always the change the previous move brought, e.g. just after turning into an aisle), so it can
learn to keep the item it was heading for. All need the
``'ranked_prev'`` observation (``'gated'`` also takes ``'ranked_prev2'``: its gate then sees
both past moves and gives two more weights, on "this move reverses / repeats the move before
the previous one"); none is a rule: the weights are trained with the rest of the actor."""


def prev_move_logits_of(config: Mapping[str, Any]) -> str:
    """Return the pointer actor's ``policy_kwargs.prev_move_logits`` (default ``'off'``)."""
    cfg = config.get('darkstore/DarkStore-v0', config)
    mode = str(dict(cfg.get('policy_kwargs') or {}).get('prev_move_logits', 'off'))
    if mode not in PREV_MOVE_LOGITS:
        raise CheckpointError(f'unknown prev_move_logits {mode!r}; choose from {PREV_MOVE_LOGITS}')
    return mode


def mlp(width: int, hidden: tuple[int, ...], out: int, activation: str) -> Any:
    """Return ``Linear → activation`` per hidden size, then a ``Linear`` to ``out``."""
    import torch.nn as nn

    act = {'tanh': nn.Tanh, 'relu': nn.ReLU, 'elu': nn.ELU, 'leaky_relu': nn.LeakyReLU}[activation]
    layers: list[Any] = []
    for h in hidden:
        layers += [nn.Linear(int(width), h), act()]
        width = h
    layers.append(nn.Linear(int(width), int(out)))
    return nn.Sequential(*layers)


def build_actor(obs_size: int, hidden: tuple[int, ...], activation: str) -> Any:
    """Return the MLP actor ``torch.nn.Sequential``: SB3's policy net then ``action_net``."""
    return mlp(obs_size, hidden, N_ACTIONS, activation)


def _pointer_class() -> type:
    import torch
    import torch.nn as nn

    class PointerActor(nn.Module):
        """Item-pointer actor on the ``ranked`` observation (``max_items`` item slots).

        One small MLP, shared by every item slot, scores each item still to pick
        from its own features (present, distance, its four per-move distance
        changes, its distance to the depot, its distances to the other items)
        and the robot's context (blocked moves, depot distance and changes,
        return flag, and any features after the ranked ones, e.g. the previous
        move of ``'ranked_prev'``). A softmax over the scores says which item the robot heads
        for; the logit of each move is ``gain`` times the score-weighted sum of
        the items' distance changes for that move, plus ``blocked_bias`` for a
        move into a shelf. Everything is learned (scorer, ``gain``,
        ``blocked_bias``); no route is planned. With ``prev_move_logits`` other than
        ``'off'`` (:data:`PREV_MOVE_LOGITS`) the previous move also reaches the move
        logits: learned weights on "this move reverses / repeats the previous one".
        """

        def __init__(self, max_items: int, hidden: tuple[int, ...], activation: str,
                     obs_size: int | None = None, prev_move_logits: str = 'off') -> None:
            super().__init__()
            if prev_move_logits not in PREV_MOVE_LOGITS:
                raise CheckpointError(f'unknown prev_move_logits {prev_move_logits!r}; '
                                      f'choose from {PREV_MOVE_LOGITS}')
            m = int(max_items)
            self.m = m
            self.base = 4 + 6 * m + m * (m - 1) // 2 + m + 6  # the ranked observation
            self.extra = 0 if obs_size is None else int(obs_size) - self.base
            if self.extra < 0:
                raise CheckpointError(f'observation size {obs_size} is smaller than the ranked '
                                      f'observation of {m} items ({self.base})')
            full = np.zeros((m, m), dtype=np.int64)  # 0 indexes a zero column
            for k, (i, j) in enumerate(zip(*np.triu_indices(m, 1))):
                full[i, j] = full[j, i] = k + 1
            self.register_buffer('pair_index', torch.as_tensor(full.reshape(-1)))
            self.heading = prev_move_logits == 'heading'
            self.scorer = mlp(6 + 1 + m + 10 + self.extra + int(self.heading), hidden, 1,
                              activation)
            self.gain = nn.Parameter(torch.tensor(2.0))
            self.blocked_bias = nn.Parameter(torch.tensor(-1.0))
            self.prev_move_logits = prev_move_logits
            # 'gated' on 'ranked_prev2' (two one-hot past moves) also weighs the move before
            self.two_moves = prev_move_logits == 'gated' and self.extra == 2 * N_ACTIONS
            if prev_move_logits != 'off':
                if self.extra != N_ACTIONS and not self.two_moves:
                    raise CheckpointError(f'prev_move_logits {prev_move_logits!r} needs the '
                                          f"'ranked_prev' observation (the ranked one + "
                                          f'{N_ACTIONS}; gated also ranked_prev2, + '
                                          f'{2 * N_ACTIONS}), got {self.extra} extra features')
                # only the new modules are added: an 'off' actor's state dict is unchanged
                if prev_move_logits == 'bias':
                    self.prev_weight = nn.Parameter(torch.zeros(2))
                else:
                    self.prev_gate = mlp(10 + self.extra + N_ACTIONS, (32,),
                                         4 if self.two_moves else 2, activation)
                    self.zero_prev_gate()

        def zero_prev_gate(self) -> None:
            """Set the gate's output layer to zero (the logits then start as the scorer's)."""
            if self.prev_move_logits in ('gated', 'heading'):
                with torch.no_grad():
                    self.prev_gate[-1].weight.zero_()
                    self.prev_gate[-1].bias.zero_()

        def forward(self, obs: Any) -> Any:
            m = self.m
            b = obs.shape[0]
            blocked = obs[:, :4]
            per = obs[:, 4:4 + 6 * m].reshape(b, m, 6)
            t0 = 4 + 6 * m
            t1 = t0 + m * (m - 1) // 2
            tri = torch.cat([obs[:, :1] * 0.0, obs[:, t0:t1]], dim=1)
            pair = tri[:, self.pair_index].reshape(b, m, m)
            depot = obs[:, t1:t1 + m].reshape(b, m, 1)
            context = torch.cat([blocked, obs[:, t1 + m:t1 + m + 6], obs[:, self.base:]], dim=1)
            parts = [per, depot, pair, context.unsqueeze(1).expand(b, m, 10 + self.extra)]
            if self.heading:  # per item: the distance change repeating the last move brings
                prev = obs[:, self.base:self.base + N_ACTIONS]
                parts.append((per[:, :, 2:6] * prev.unsqueeze(1)).sum(dim=2, keepdim=True))
            feats = torch.cat(parts, dim=2)
            score = self.scorer(feats).squeeze(-1) + (per[:, :, 0] - 1.0) * 1e4
            weight = torch.softmax(score, dim=1)
            toward = (weight.unsqueeze(-1) * per[:, :, 2:6]).sum(dim=1)
            logits = self.gain * toward + self.blocked_bias * blocked
            if self.prev_move_logits == 'off':
                return logits
            prev = obs[:, self.base:self.base + N_ACTIONS]  # one-hot UP, RIGHT, DOWN, LEFT
            reverses = prev[:, [2, 3, 0, 1]]  # move a is the opposite of the previous move
            if self.prev_move_logits == 'bias':
                w = self.prev_weight.unsqueeze(0)
            else:
                w = self.prev_gate(torch.cat([context, toward], dim=1))
            logits = logits + w[:, :1] * reverses + w[:, 1:2] * prev
            if not self.two_moves:
                return logits
            before = obs[:, self.base + N_ACTIONS:self.base + 2 * N_ACTIONS]  # the move before
            return logits + w[:, 2:3] * before[:, [2, 3, 0, 1]] + w[:, 3:4] * before

    return PointerActor


def build_pointer_actor(max_items: int, hidden: tuple[int, ...], activation: str,
                        obs_size: int | None = None, prev_move_logits: str = 'off') -> Any:
    """Return a ``PointerActor`` (see :func:`_pointer_class`) for ``max_items`` slots.

    ``obs_size`` beyond the ranked observation's size adds those trailing features
    to the robot's context (``'ranked_prev'``: the previous move); ``prev_move_logits``
    (:data:`PREV_MOVE_LOGITS`) lets the previous move reach the move logits too.
    """
    return _pointer_class()(max_items, hidden, activation, obs_size, prev_move_logits)


def max_items_of(config: Mapping[str, Any]) -> int:
    """Return ``env_kwargs.max_items`` of a training config (default 10)."""
    cfg = config.get('darkstore/DarkStore-v0', config)
    return int(dict(cfg.get('env_kwargs') or {}).get('max_items', 10))


def read_state_dict(zip_path: str | Path) -> dict[str, Any]:
    """Return ``policy.pth`` of an SB3 zip, loaded with ``weights_only=True`` (no code runs)."""
    import pickle

    import torch

    try:
        with zipfile.ZipFile(zip_path) as zf:
            raw = zf.read('policy.pth')
    except (OSError, KeyError, zipfile.BadZipFile) as exc:
        raise CheckpointError(f'{zip_path}: not an SB3 checkpoint ({exc})') from None
    try:
        state = torch.load(io.BytesIO(raw), map_location='cpu', weights_only=True)
    except (pickle.UnpicklingError, RuntimeError, EOFError, ValueError) as exc:
        reason = f'{type(exc).__name__}: {str(exc).splitlines()[0][:200]}'
        raise CheckpointError(f'{zip_path}: policy.pth is not a plain state dict; '
                              f'refusing it ({reason})') from None
    if not isinstance(state, dict) or not all(isinstance(k, str) for k in state):
        raise CheckpointError(f'{zip_path}: policy.pth does not hold a state dict')
    return state


def load_actor(zip_path: str | Path, config: Mapping[str, Any], obs_size: int) -> Any:
    """Rebuild the actor from ``config`` and load its weights from the zip (strictly)."""
    hidden, activation = actor_spec(config)
    if policy_kind(config) == 'PointerPolicy':
        state = read_state_dict(zip_path)
        actor = build_pointer_actor(max_items_of(config), hidden, activation, obs_size,
                                    prev_move_logits_of(config))
        prefix = 'mlp_extractor.actor.'
        own = {k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)}
        try:
            actor.load_state_dict(own, strict=True)
        except RuntimeError as exc:
            raise CheckpointError(f'{zip_path}: weights do not fit the pointer actor '
                                  f'{hidden}: {str(exc)[:300]}') from None
        actor.eval()
        return actor
    return load_mlp_actor(zip_path, obs_size, hidden, activation)


def load_mlp_actor(zip_path: str | Path, obs_size: int, hidden: Sequence[int], activation: str,
                   n_actions: int = N_ACTIONS) -> Any:
    """Rebuild SB3's MLP actor (``policy_net`` then ``action_net``) from a zip's weights.

    The single picker has four actions, the fleet policy five (a WAIT). Strict:
    a missing, extra or misshapen tensor raises :class:`CheckpointError`.
    """
    hidden = tuple(int(h) for h in hidden)
    if activation not in ACTIVATIONS or not hidden or any(h < 1 for h in hidden):
        raise CheckpointError(f'unsupported actor: net_arch {hidden!r}, activation {activation!r}')
    state = read_state_dict(zip_path)
    actor = mlp(obs_size, hidden, n_actions, activation)
    n = len(hidden)
    mapping = {f'{2 * i}.{p}': f'mlp_extractor.policy_net.{2 * i}.{p}'
               for i in range(n) for p in ('weight', 'bias')}
    mapping.update({f'{2 * n}.weight': 'action_net.weight', f'{2 * n}.bias': 'action_net.bias'})
    missing = [src for src in mapping.values() if src not in state]
    if missing:
        raise CheckpointError(f'{zip_path}: state dict lacks {missing} for net_arch {hidden}')
    own = {dst: state[src] for dst, src in mapping.items()}
    try:
        actor.load_state_dict(own, strict=True)
    except RuntimeError as exc:
        raise CheckpointError(f'{zip_path}: weights do not fit net_arch {hidden} and '
                              f'observation size {obs_size}: {str(exc)[:300]}') from None
    actor.eval()
    return actor


def export_onnx(actor: Any, obs_size: int, out: str | Path) -> Path:
    """Write ``actor`` as ONNX (input ``obs`` float32 ``[batch, obs_size]``, output ``logits``)."""
    import torch

    out = Path(out)
    dummy = torch.zeros(1, int(obs_size), dtype=torch.float32)
    with warnings.catch_warnings():
        # the TorchScript exporter is deprecated but exact for these small static graphs
        warnings.simplefilter('ignore', DeprecationWarning)
        torch.onnx.export(actor, (dummy,), str(out), input_names=['obs'],
                          output_names=['logits'],
                          dynamic_axes={'obs': {0: 'batch'}, 'logits': {0: 'batch'}},
                          opset_version=17, dynamo=False)
    return out
