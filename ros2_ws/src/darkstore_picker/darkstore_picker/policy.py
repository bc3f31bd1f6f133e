# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Picking policies behind one interface: the learned PPO policy, its variants, the baselines.

A policy is told where a pick-list starts (:meth:`Policy.start`) and then asked
for one move at a time (:meth:`Policy.act`) from the robot's cell and the
target slots still to pick. The picker node, ``darkstore eval`` and the tests
all drive policies through this interface. ROS-free.

Learned policies (:data:`LEARNED_POLICIES`)
--------------------------------------------
``'ppo'`` is the **bare** policy: the network's most probable move, nothing
else. ``'ppo_sampled'`` is the same bare network *sampled* (softmax of the logits
at :data:`SAMPLING_TEMPERATURE`, chosen on validation, with a seeded draw): no
rule, only the policy's own randomness, which is how PPO trained it; it breaks
the 2-cycles a deterministic memoryless policy can fall into. ``'ppo_masked'``
is a named variant with two inference-time rules: moves into shelves are masked,
and so are moves back into a cell visited since the last pick;
:attr:`LearnedPolicy.shelf_overrides` and :attr:`LearnedPolicy.revisit_overrides`
count the decisions each rule changed.
``'paper'`` is the reference paper's configuration, run bare.
``'dagger'`` and ``'dagger_sampled'`` are the same network (observation and
architecture) trained by imitation of the exact router instead of PPO
(``training/imitation.py``; the router is the expert at training time only), run
bare: its most probable move, or sampled at :data:`DAGGER_SAMPLING_TEMPERATURE`
(its own temperature, chosen on validation for that network).

Baselines
---------
``'distance_rule'`` (:class:`DistanceRulePolicy`) is the one-line rule "take the
move that most shortens the way to the first listed item" of the ranked
observation (``argmax`` over its four per-move numbers): it shows what the
observation gives away without learning. The routers (:data:`ROUTER_POLICIES`)
plan whole routes.

Checkpoints
-----------
At run time a learned policy is an ONNX graph (``<name>.onnx``, observation →
four logits) run with ``onnxruntime``: no torch, no pickle. Its model card
(``<name>.json``, plain JSON) gives the observation mode, ``max_items`` and the
training config. The shipped artefacts' SHA-256 digests are pinned in
:mod:`darkstore_picker.artefacts` and checked before a shipped file is read;
for another checkpoint the card's digest (``onnx_sha256`` / ``sha256``) is
checked. An SB3 ``.zip`` (training only) is run with torch, its weights read by
:func:`darkstore_picker.checkpoint.load_actor` with
``torch.load(weights_only=True)`` and the network rebuilt from the card's
config: nothing in the zip is ever unpickled.
"""

from __future__ import annotations

from dataclasses import dataclass
import hashlib
import json
from pathlib import Path
from typing import Any, Protocol, Sequence

import numpy as np

from darkstore_sim.observation import build_observation, observation_size
from darkstore_sim.routers import ROUTERS
from darkstore_sim.store import Cell, Direction, MOVE_DIRECTIONS, Store

ROUTER_POLICIES = tuple(sorted(ROUTERS))
"""Names of the router baselines a picker can run instead of the learned policy."""

LEARNED_POLICIES = ('ppo', 'ppo_sampled', 'ppo_masked', 'paper', 'dagger', 'dagger_sampled')
"""Learned policies: ``'ppo'`` (the bare shipped policy, most probable move),
``'ppo_sampled'`` (the bare policy sampled at :data:`SAMPLING_TEMPERATURE`),
``'ppo_masked'`` (the same network with the shelf and revisit masks, a named variant),
``'paper'`` (the reference paper's observation and hyperparameters, run bare) and
``'dagger'`` / ``'dagger_sampled'`` (the network trained by DAgger from the exact
router, whose move logits also see the previous move, most probable move / sampled at
its own temperature; ``dagger_picker.onnx``)."""

SAMPLED_POLICIES = ('ppo_sampled', 'dagger_sampled')
"""The learned policies that draw their move (a temperature and a seed apply)."""

SAMPLING_TEMPERATURE = 0.5
"""Temperature of ``'ppo_sampled'`` (logits / T): chosen on the validation stores and
lists over the three shipped-configuration seeds (training/EXPERIMENTS.md,
"Sampling the single-robot policy"); never on test."""

DAGGER_SAMPLING_TEMPERATURE = 0.2
"""Temperature of ``'dagger_sampled'``: chosen for the shipped DAgger network's configuration
(``prev_move_logits: gated``, 2M steps) on validation only, over its three seeds
(``python -m training.sweep_temperature --stem dagger_prev_2m --temperatures 0.1 0.2 0.35 0.5
0.7 1.0 --episodes 50 --min-success 0.999``; training/EXPERIMENTS.md "Session 6b"; the 1M
configuration chose the same value in session 6);
never on test. (The session-5 DAgger networks, no longer shipped, have their own: 0.35.)"""

SAMPLING_TEMPERATURES = {'ppo_sampled': SAMPLING_TEMPERATURE,
                         'dagger_sampled': DAGGER_SAMPLING_TEMPERATURE}
"""Each sampled policy's default temperature: each network has its own, chosen on validation."""

BASELINE_POLICIES = ('distance_rule',)
"""Rule baselines that use the ranked observation but no learning."""
PAPER_BASENAME = 'paper_picker'
DAGGER_BASENAME = 'dagger_picker'
MODEL_BASENAME = 'ppo_picker'
"""File stem of the shipped checkpoint in ``share/darkstore_picker/models/``."""
BACKENDS = ('onnx', 'torch')
"""How a learned policy runs: ``onnxruntime`` on the ``.onnx`` file, or torch on the zip."""


class PolicyError(ValueError):
    """A policy that cannot be built or loaded; the message says why."""


class Policy(Protocol):
    """What the dispatcher and the evaluator need from a policy."""

    name: str

    def start(self, store: Store, cell: Cell, target_slots: Sequence[int]) -> None:
        """Begin a pick-list at ``cell`` with these target slots (pick-list order)."""

    def act(self, cell: Cell, remaining_slots: Sequence[int]) -> Direction:
        """Return the next move from ``cell`` with ``remaining_slots`` still to pick."""


class RouterPolicy:
    """A named router (baseline) as a policy: plan once, replan after a surprise."""

    def __init__(self, name: str) -> None:
        if name not in ROUTERS:
            raise PolicyError(f'unknown router {name!r}; choose from {ROUTER_POLICIES}')
        self.name = name
        self._router = ROUTERS[name]
        self.store: Store | None = None
        self._moves: list[Direction] = []
        self._expected: Cell | None = None
        self._remaining: tuple[int, ...] = ()
        self.replans = 0

    def start(self, store: Store, cell: Cell, target_slots: Sequence[int]) -> None:
        """Plan the route for a new pick-list."""
        self.store = store
        self._plan(cell, target_slots)

    def _plan(self, cell: Cell, slots: Sequence[int]) -> None:
        items = [self.store.slots[t].faces for t in slots]
        self._moves = list(self._router(self.store, items, cell).moves)
        self._expected = cell
        self._remaining = tuple(sorted(slots))

    def act(self, cell: Cell, remaining_slots: Sequence[int]) -> Direction:
        """Next move of the plan; replan if the robot is not where the plan expects."""
        if (cell != self._expected or not self._moves
                or not set(remaining_slots) <= set(self._remaining)):
            self.replans += 1
            self._plan(cell, remaining_slots)
        self._remaining = tuple(sorted(remaining_slots))
        if not self._moves:
            raise PolicyError(f'router {self.name} has no move left with items '
                              f'{list(remaining_slots)} to pick')
        move = self._moves.pop(0)
        self._expected = self.store.step(cell, move)[0]
        return move


@dataclass(frozen=True)
class ModelCard:
    """The record beside a checkpoint: what it is and how to check it.

    Attributes:
        path: the checked file (``.onnx`` or ``.zip``).
        sha256: its SHA-256, as checked.
        algo: ``'ppo'`` or ``'maskable_ppo'``.
        observation: observation mode (:data:`darkstore_sim.observation.OBSERVATIONS`).
        max_items: observation padding.
        mode: ``'no_depot'`` or ``'return'``.
        meta: the whole card (training config, reproduce command, ...).
        pinned: whether the digest came from :mod:`darkstore_picker.artefacts`.
    """

    path: Path
    sha256: str
    algo: str
    observation: str
    max_items: int
    mode: str
    meta: dict[str, Any]
    pinned: bool = False

    @property
    def backend(self) -> str:
        """``'onnx'`` for an ``.onnx`` file, ``'torch'`` for an SB3 zip."""
        return 'onnx' if self.path.suffix == '.onnx' else 'torch'


def sha256_of(path: Path) -> str:
    """SHA-256 hex digest of a file."""
    h = hashlib.sha256()
    with open(path, 'rb') as f:
        for block in iter(lambda: f.read(1 << 20), b''):
            h.update(block)
    return h.hexdigest()


def shipped_model_dir() -> Path:
    """Return the folder of the shipped models (share/darkstore_picker/models)."""
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory('darkstore_picker'))
    except (ImportError, LookupError, OSError):  # OSError: AMENT_PREFIX_PATH unset
        share = Path(__file__).resolve().parents[1]
    return share / 'models'


def shipped_model_path(basename: str = MODEL_BASENAME) -> Path:
    """Return the shipped ONNX policy ``<basename>.onnx`` installed with darkstore_picker."""
    return shipped_model_dir() / f'{basename}.onnx'


def _pinned_digest(path: Path) -> str | None:
    """Return the pinned SHA-256 of ``path`` if it is a shipped artefact (folder and name)."""
    from darkstore_picker.artefacts import SHA256

    if path.name not in SHA256:
        return None
    here = path.parent.resolve()
    shipped = {shipped_model_dir().resolve(), (Path(__file__).resolve().parents[1] / 'models')}
    return SHA256[path.name] if here in shipped else None


def _check_digest(path: Path, expected: str, where: str) -> str:
    actual = sha256_of(path)
    if actual != expected:
        raise PolicyError(f'checkpoint {path} fails its integrity check: SHA-256 {actual[:16]}… '
                          f'but {where} records {expected[:16]}…; refusing to load it')
    return actual


def load_model_card(model_path: str | Path) -> ModelCard:
    """Check a checkpoint (``.onnx``, or ``.zip`` for training) and read its card.

    A shipped artefact is checked against the digest pinned in
    :mod:`darkstore_picker.artefacts` (the card too); another file against its
    card's ``onnx_sha256`` (ONNX) or ``sha256`` (zip). A path without a known
    suffix means its ``.onnx``. Raises :class:`PolicyError` when a file or the
    card is missing or malformed, or a digest differs (the file is refused unread).
    """
    path = Path(model_path)
    if path.suffix not in ('.onnx', '.zip'):
        path = path.with_suffix('.onnx')
    card_path = path.with_suffix('.json')
    if not path.is_file():
        raise PolicyError(f'checkpoint not found: {path}')
    if not card_path.is_file():
        raise PolicyError(f'checkpoint {path.name} has no model card {card_path.name}: '
                          'refusing an unrecorded file')
    pinned = _pinned_digest(path)
    if pinned is not None:
        card_pin = _pinned_digest(card_path)
        if card_pin is None:
            raise PolicyError(f'shipped checkpoint {path.name}: its card {card_path.name} '
                              'has no pinned digest')
        _check_digest(card_path, card_pin, 'darkstore_picker.artefacts')
    try:
        card = json.loads(card_path.read_text())
        algo, obs = str(card['algo']), str(card['observation'])
        max_items, mode = int(card['max_items']), str(card.get('mode', 'no_depot'))
        recorded = str(card['onnx_sha256' if path.suffix == '.onnx' else 'sha256'])
    except (ValueError, KeyError, TypeError) as exc:
        raise PolicyError(f'model card {card_path} is malformed: {exc!r}') from None
    if pinned is not None:
        actual = _check_digest(path, pinned, 'darkstore_picker.artefacts')
    else:
        actual = _check_digest(path, recorded, f'the card {card_path.name}')
    if algo not in ('ppo', 'maskable_ppo'):
        raise PolicyError(f'model card {card_path}: unknown algo {algo!r}')
    return ModelCard(path, actual, algo, obs, max_items, mode, card, pinned is not None)


def write_model_card(model_path: Path, algo: str, observation: str, max_items: int,
                     mode: str, **meta: Any) -> Path:
    """Record a freshly saved checkpoint's hash and settings beside it."""
    card = {'sha256': sha256_of(model_path), 'algo': algo, 'observation': observation,
            'max_items': int(max_items), 'mode': mode, **meta}
    onnx_path = model_path.with_suffix('.onnx')
    if onnx_path.is_file():
        card['onnx_sha256'] = sha256_of(onnx_path)
    out = model_path.with_suffix('.json')
    out.write_text(json.dumps(card, indent=2, sort_keys=True) + '\n')
    return out


class _OnnxActor:
    """The exported actor run with onnxruntime (one thread, CPU)."""

    def __init__(self, path: Path) -> None:
        try:
            import onnxruntime as ort
        except ImportError as exc:  # pragma: no cover - pinned dependency
            raise PolicyError(f'onnxruntime is needed to run {path.name}: {exc}') from None
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = 1
        opts.inter_op_num_threads = 1
        try:
            self._session = ort.InferenceSession(path.read_bytes(), sess_options=opts,
                                                 providers=['CPUExecutionProvider'])
        except Exception as exc:  # onnxruntime raises its own error types
            raise PolicyError(f'{path}: not a loadable ONNX policy ({exc})') from None
        self._input = self._session.get_inputs()[0].name

    @property
    def input_size(self) -> int | None:
        """Return the graph's observation width, or ``None`` if the graph leaves it open."""
        shape = self._session.get_inputs()[0].shape
        return shape[-1] if shape and isinstance(shape[-1], int) else None

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """Return the action logits of one or a batch of observations."""
        batch = np.asarray(obs, dtype=np.float32)
        single = batch.ndim == 1
        out = self._session.run(None, {self._input: batch[None] if single else batch})[0]
        return out[0] if single else out


class _TorchActor:
    """The actor rebuilt in torch from a zip's weights (training and comparison only)."""

    def __init__(self, card: ModelCard) -> None:
        import torch

        from darkstore_picker.checkpoint import CheckpointError, load_actor

        # One small forward pass per decision: extra threads only add wake-up latency.
        torch.set_num_threads(1)
        config = card.meta.get('config')
        if not isinstance(config, dict):
            raise PolicyError(f'model card of {card.path.name} records no training config')
        try:
            self._net = load_actor(card.path, config,
                                   observation_size(card.observation, card.max_items))
        except CheckpointError as exc:
            raise PolicyError(str(exc)) from None
        self._torch = torch

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """Return the four action logits of one or a batch of observations."""
        batch = np.asarray(obs, dtype=np.float32)
        with self._torch.no_grad():
            out = self._net(self._torch.from_numpy(batch[None] if batch.ndim == 1 else batch))
        out = out.numpy()
        return out[0] if batch.ndim == 1 else out


class LearnedPolicy:
    """A trained actor choosing moves from the shared observation.

    Args:
        model_path: ``.onnx`` (run with onnxruntime) or SB3 ``.zip`` (torch);
            default the shipped ONNX policy.
        masked: apply the shelf and revisit masks (the ``'ppo_masked'`` variant);
            ``False`` is the bare policy.
        name: the policy's name in tables and logs.
        temperature: 0 takes the most probable move; above 0 the move is drawn from
            ``softmax(logits / temperature)`` (a Gumbel draw from a generator seeded
            with ``seed``, one stream over every pick-list of this object).
        seed: seeds the draw.
    """

    def __init__(self, model_path: str | Path | None = None, masked: bool = False,
                 name: str = 'ppo', temperature: float = 0.0, seed: int = 0) -> None:
        if not np.isfinite(temperature) or temperature < 0:
            raise PolicyError(f'temperature must be a finite number >= 0, got {temperature}')
        self.temperature = float(temperature)
        self.seed = int(seed)
        self._rng = np.random.default_rng(self.seed)
        self.card = load_model_card(model_path or shipped_model_path())
        self.backend = self.card.backend
        self._actor = (_OnnxActor(self.card.path) if self.backend == 'onnx'
                       else _TorchActor(self.card))
        self.name = name
        self.masked = bool(masked)
        self.max_items = self.card.max_items
        self.observation = self.card.observation
        self.return_to_depot = self.card.mode == 'return'
        self.store: Store | None = None
        self._targets: list[int] = []
        self._visited: set[Cell] = set()
        self._remaining_count = 0
        self._last_move: int | None = None
        self._move_before: int | None = None  # the move before _last_move ('ranked_prev2')
        self.shelf_overrides = 0
        self.revisit_overrides = 0
        self.decisions = 0

    @property
    def overrides(self) -> int:
        """Decisions in which an inference-time rule replaced the network's move."""
        return self.shelf_overrides + self.revisit_overrides

    def start(self, store: Store, cell: Cell, target_slots: Sequence[int]) -> None:
        """Remember the pick-list; the visited set restarts."""
        if len(target_slots) > self.max_items:
            raise PolicyError(f'{len(target_slots)} items exceed the {self.max_items} this '
                              'policy was trained for')
        self.store = store
        self._targets = list(target_slots)
        self._visited = {cell}
        self._remaining_count = len(target_slots)
        self._last_move = None
        self._move_before = None

    def observe(self, cell: Cell, remaining_slots: Sequence[int]) -> np.ndarray:
        """Return the observation the network sees in this state."""
        remaining = set(remaining_slots)
        picked = [t not in remaining for t in self._targets]
        return build_observation(self.observation, self.store, cell, self._targets, picked,
                                 self.max_items, return_to_depot=self.return_to_depot,
                                 last_move=self._last_move, move_before=self._move_before)

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """Return the network's four action logits (one observation or a batch)."""
        return self._actor.logits(obs)

    def act(self, cell: Cell, remaining_slots: Sequence[int]) -> Direction:
        """Return the network's move (most probable, or drawn at ``temperature``).

        With ``masked``, the best allowed one.
        """
        if self.store is None:
            raise PolicyError('call start() before act()')
        remaining = set(remaining_slots)
        if len(remaining) < self._remaining_count:
            self._visited = {cell}
            self._remaining_count = len(remaining)
        self._visited.add(cell)
        logits = np.asarray(self.logits(self.observe(cell, remaining_slots)),
                            dtype=np.float64).reshape(-1)
        if self.temperature > 0:
            logits = logits / self.temperature + self._rng.gumbel(size=logits.shape)
        best = int(np.argmax(logits))
        self.decisions += 1
        if not self.masked:
            self._move_before, self._last_move = self._last_move, best
            return MOVE_DIRECTIONS[best]
        nxt = [self.store.step(cell, d) for d in MOVE_DIRECTIONS]
        allowed = np.array([not hit for _, hit in nxt])
        shelf_choice = int(np.argmax(np.where(allowed, logits, -np.inf)))
        fresh = allowed & np.array([c not in self._visited for c, _ in nxt])
        choice = int(np.argmax(np.where(fresh, logits, -np.inf))) if fresh.any() else shelf_choice
        self.shelf_overrides += int(shelf_choice != best)
        self.revisit_overrides += int(choice != shelf_choice)
        self._move_before, self._last_move = self._last_move, choice
        return MOVE_DIRECTIONS[choice]


class DistanceRulePolicy:
    """The one-line rule: the move that most shortens the way to the first ranked item.

    ``argmax`` over the four per-move distance changes of the first item slot of
    the ranked observation (:func:`darkstore_sim.observation.ranked_observation`):
    no learning, no planning beyond that item. Ties go to the first direction.
    """

    name = 'distance_rule'

    def __init__(self) -> None:
        self.store: Store | None = None
        self._targets: list[int] = []

    def start(self, store: Store, cell: Cell, target_slots: Sequence[int]) -> None:
        """Remember the pick-list."""
        self.store = store
        self._targets = list(target_slots)

    def act(self, cell: Cell, remaining_slots: Sequence[int]) -> Direction:
        """Return ``argmax`` of the first ranked item's per-move distance changes."""
        if self.store is None:
            raise PolicyError('call start() before act()')
        remaining = set(remaining_slots)
        picked = [t not in remaining for t in self._targets]
        obs = build_observation('ranked', self.store, cell, self._targets, picked,
                                max(1, len(self._targets)))
        # obs: blocked[4], then the first item's present, distance and four deltas
        return MOVE_DIRECTIONS[int(np.argmax(obs[6:10]))]


def make_policy(name: str, model_path: str | Path | None = None,
                temperature: float | None = None, seed: int = 0) -> Policy:
    """Build a policy by name: learned (:data:`LEARNED_POLICIES`), rule or router.

    ``model_path`` (learned policies only): an ``.onnx`` file (onnxruntime) or
    an SB3 ``.zip`` (torch); default the shipped ONNX file. ``temperature`` and
    ``seed`` (:data:`SAMPLED_POLICIES` only): default the policy's own temperature
    (:data:`SAMPLING_TEMPERATURES`) and 0.
    """
    if temperature is not None and name not in SAMPLED_POLICIES:
        raise PolicyError(f'a temperature applies to {" and ".join(SAMPLED_POLICIES)} only, '
                          f'not {name!r}')
    if name == 'paper':
        return LearnedPolicy(model_path or shipped_model_path(PAPER_BASENAME), name=name)
    default = shipped_model_path(DAGGER_BASENAME) if name.startswith('dagger') else None
    if name in SAMPLED_POLICIES:
        return LearnedPolicy(model_path or default, name=name, seed=seed,
                             temperature=SAMPLING_TEMPERATURES[name] if temperature is None
                             else temperature)
    if name == 'dagger':
        return LearnedPolicy(model_path or default, name=name)
    if name in LEARNED_POLICIES:
        return LearnedPolicy(model_path or None, masked=name == 'ppo_masked', name=name)
    if name in BASELINE_POLICIES:
        return DistanceRulePolicy()
    if name in ROUTERS:
        return RouterPolicy(name)
    raise PolicyError(f'unknown policy {name!r}; choose from '
                      f'{LEARNED_POLICIES + BASELINE_POLICIES + ROUTER_POLICIES}')
