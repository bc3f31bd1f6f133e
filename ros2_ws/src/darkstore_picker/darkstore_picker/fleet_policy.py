# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The learned fleet policy as a fleet traffic planner (shared parameters, one pass per tick).

One network for every robot (shared-parameter MaskablePPO; the shipped weights by DAgger
from the prioritized planner, a teacher in training only, then PPO:
``training/fleet_imitation.py``; PPO alone: ``training/fleet_train.py``): each robot acts
on its own observation of the store, the robots near it and its goal
(:class:`darkstore_sim.fleet_env.FleetParallelEnv`'s observation, built here
from any :class:`~darkstore_sim.fleet.FleetTwin`). It plugs into the fleet sim
as the planner ``mappo`` (entry point group ``darkstore.fleet_planners``, see
:func:`darkstore_sim.planner_plugins.make_planner`): ``ros2 run darkstore_sim
fleet_sim_node --ros-args -p planner:=mappo``, ``darkstore launch --robots 4
--planner mappo``.

Backends: the shipped ``mappo_fleet.onnx`` runs with onnxruntime (no torch, no
pickle; its SHA-256 pinned in :mod:`darkstore_picker.artefacts`); a training
run's ``model.zip`` (with its card ``model.json``) runs with torch, its weights
read with ``torch.load(weights_only=True)``
(:func:`darkstore_picker.checkpoint.load_mlp_actor`).

Decisions: sampled from the policy (``deterministic=False``, the policy as
trained; a seeded Gumbel draw, so a run is reproducible) or its most likely
action. Two named safety layers (``shield``): ``'mask'``, the env's action mask
(moves into a shelf or off the grid, and moves of a robot that is picking or
dropping); ``'pibt'``, the mask and then PIBT, which takes every robot's masked
choice as its first preference and resolves the conflicts between robots
(:meth:`darkstore_sim.fleet_planners.PIBTPlanner.plan`, CS-PIBT). With
``masked=True`` every decision where the layer changed the action the bare
policy would have taken with the same draw is counted (``overrides`` of
``decisions``, either layer; of those, ``mask_overrides`` where the mask changed
the draw and ``shield_overrides`` where PIBT changed the masked choice; a decision
both changed counts in both). With the ``'pibt'`` shield a robot without a pick-list
hands PIBT WAIT as its first choice instead of its draw: the policy never trained in that
state (the training env hands out the next list at once), so its draw there is noise, and
PIBT still pushes such a robot aside for one that needs its cell; ``idle_waits`` counts
the decisions where that changed PIBT's input (the benchmark's dispatcher keeps every robot
busy, so it counts 0 there). So ``overrides <= mask_overrides + shield_overrides +
idle_waits``. With the mask alone an idle robot keeps its draw (nothing else would move it
out of another robot's way). ``masked=False`` is
the bare policy (a masked move becomes a shelf bump in the twin, counted as a
collision).

An optional look-ahead layer (``lookahead``; off in this class by default, on in the fleet sim,
which serves ``mappo`` with :data:`~darkstore_sim.fleet_planners.DEFAULT_LOOKAHEAD` unless told
otherwise: ``planner_lookahead``) over the safety layer plays the
best of several draws, each scored on a fork of the twin (:meth:`FleetPolicyPlanner._look_ahead`);
it reads the whole twin (every robot's task, as ``prioritized`` does; of the people only
what a planner sees), so it is a centralised planning layer, not the robots' own decisions.
``overrides`` stays the safety layer's count (of the tick's own draw); the decisions the
look-ahead changed from that draw are ``lookahead_overrides``, over ``lookahead_ticks``
ticks where it had more than one candidate.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from darkstore_picker.policy import (
    _OnnxActor,
    LEARNED_POLICIES,
    load_model_card,
    ModelCard,
    PolicyError,
    shipped_model_path,
)
from darkstore_sim.fleet import FleetTwin, WAIT
from darkstore_sim.fleet_env import decide_in_waves, fleet_observation_size, FleetParallelEnv
from darkstore_sim.fleet_planners import (
    DEFAULT_LOOKAHEAD,
    DEFAULT_SHIELD,
    LOOKAHEAD_ROLLOUTS,
    LOOKAHEAD_TICKS,
    PIBTPlanner,
    SHIELDS,
)

FLEET_MODEL_BASENAME = 'mappo_fleet'
"""Stem of the shipped fleet policy in ``share/darkstore_picker/models``."""

FLEET_CONFIG_KEY = 'darkstore/Fleet-v0'
LEARNED_FLEET_PLANNER = 'mappo'
"""The fleet planner name of this policy (entry point group ``darkstore.fleet_planners``)."""
N_FLEET_ACTIONS = 5


def fleet_settings(card: ModelCard) -> dict[str, Any]:
    """Return the training config of a fleet model card; :class:`PolicyError` if it is not one."""
    config = card.meta.get('config')
    if card.observation != 'fleet' or not isinstance(config, dict) \
            or not isinstance(config.get(FLEET_CONFIG_KEY), dict):
        raise PolicyError(f'{card.path.name} is not a fleet policy (observation '
                          f'{card.observation!r}, no {FLEET_CONFIG_KEY} config)')
    return config[FLEET_CONFIG_KEY]


class _TorchFleetActor:
    """A training run's zip, rebuilt in torch from its weights only."""

    def __init__(self, card: ModelCard, obs_size: int) -> None:
        import torch

        from darkstore_picker.checkpoint import CheckpointError, load_mlp_actor

        torch.set_num_threads(1)
        cfg = fleet_settings(card)
        try:
            self._net = load_mlp_actor(card.path, obs_size, cfg['net_arch'],
                                       str(cfg['activation_fn']), N_FLEET_ACTIONS)
        except CheckpointError as exc:
            raise PolicyError(str(exc)) from None
        self._torch = torch

    def logits(self, obs: np.ndarray) -> np.ndarray:
        with self._torch.no_grad():
            return self._net(self._torch.from_numpy(np.asarray(obs, np.float32))).numpy()


class FleetPolicyPlanner:
    """The learned fleet policy as a planner: ``reset(twin)``, ``plan(twin) -> intents``.

    The fleet sim builds it with its ``planner_model_path``, ``planner_seed``,
    ``planner_deterministic``, ``planner_shield``, ``planner_lookahead`` and
    ``planner_rollouts`` parameters (:data:`darkstore_sim.planner_plugins.PLANNER_OPTIONS`).
    A model is refused (:class:`PolicyError`) when its file fails its digest, its card
    is not a fleet card, or the observation size of card, window and graph disagree.

    Args:
        model_path: ``.onnx`` (onnxruntime) or a run's ``model.zip`` (torch); default
            (``None`` or ``''``) the shipped ``mappo_fleet.onnx``.
        deterministic: most likely action instead of a seeded sample.
        masked: apply the safety layer; False is the bare policy.
        seed: seeds the sampling.
        temperature: the sample is drawn from ``softmax(logits / temperature)``; 1 is the
            policy as trained (colder draws jam N = 8 sooner: training/EXPERIMENTS.md).
        shield: the safety layer, one of :data:`~darkstore_sim.fleet_planners.SHIELDS`;
            :data:`~darkstore_sim.fleet_planners.DEFAULT_SHIELD` (``'pibt'``) by default.
        lookahead: ticks of the look-ahead layer (0: off, the default): each tick the fleet
            plays the best of ``rollouts`` draws of the policy (through the safety layer),
            each scored by the work it gets done in ``lookahead`` ticks played out with the
            policy on a fork of the twin (:meth:`_look_ahead`). A centralised planning
            layer over the policy (it reads the whole twin), named and counted
            (``lookahead_overrides``), never part of the bare policy.
        rollouts: candidate draws per tick of the look-ahead (>= 2 with ``lookahead``).
        actor: an object with ``logits(obs) -> (N, 5)`` in the network's place, on the
            card's observation (a baseline such as ``bench_fleet_rl.DistanceRule``); by
            default the model's own network.
    """

    name = LEARNED_FLEET_PLANNER
    counters = ('mask_overrides', 'shield_overrides', 'idle_waits', 'lookahead_overrides',
                'lookahead_ticks')

    def __init__(self, model_path: str | Path | None = None, deterministic: bool = False,
                 masked: bool = True, seed: int = 0, temperature: float = 1.0,
                 shield: str = DEFAULT_SHIELD, lookahead: int = 0,
                 rollouts: int = DEFAULT_LOOKAHEAD[1], actor: Any = None) -> None:
        if not np.isfinite(temperature) or temperature <= 0:
            raise PolicyError(f'temperature must be a finite number > 0, got {temperature}')
        if shield not in SHIELDS:
            raise PolicyError(f'shield must be one of {", ".join(SHIELDS)}, got {shield!r}')
        (lo, hi), (few, most) = LOOKAHEAD_TICKS, LOOKAHEAD_ROLLOUTS
        if not lo <= int(lookahead) <= hi:
            raise PolicyError(f'lookahead must be {lo} (off) … {hi} ticks, got {lookahead}')
        if int(lookahead) and not few <= int(rollouts) <= most:
            raise PolicyError(f'a look-ahead needs rollouts >= {few} candidate draws (at most '
                              f'{most}), got {rollouts}')
        if int(lookahead) and not masked:
            raise PolicyError('the look-ahead is a layer over the safety layer; the bare policy '
                              '(masked=False) has none')
        if int(lookahead) and deterministic:
            raise PolicyError('the look-ahead chooses between sampled draws; the most likely '
                              'action (deterministic) gives only one: turn the look-ahead off '
                              '(lookahead 0, the fleet sim: planner_lookahead 0) with it')
        self.lookahead, self.rollouts = int(lookahead), int(rollouts)
        self.shield = shield
        self.temperature = float(temperature)
        self.card = load_model_card(model_path or shipped_model_path(FLEET_MODEL_BASENAME))
        cfg = fleet_settings(self.card)
        try:
            self.window = int(cfg['window'])
            self.sight = int(cfg.get('sight', 0))
            self.intent = int(cfg.get('intent', 0))
            self.dwell_wants = bool(cfg.get('dwell_wants', False))
            self.sequential = bool(cfg.get('sequential', False))
            self.obs_size = int(self.card.meta['obs_size'])
            expected = fleet_observation_size(self.window, self.sight, self.intent,
                                              self.sequential)
        except (KeyError, TypeError, ValueError) as exc:
            raise PolicyError(f'model card of {self.card.path.name} lacks a valid window or '
                              f'obs_size: {exc!r}') from None
        if self.obs_size != expected:
            raise PolicyError(f'{self.card.path.name}: its card records observations of size '
                              f'{self.obs_size}, but the fleet observation with window '
                              f'{self.window} and sight {self.sight} has {expected}'
                              + (f' (intent {self.intent})' if self.intent else '')
                              + (' (sequential)' if self.sequential else ''))
        self.backend = self.card.backend
        if actor is not None:
            self._actor = actor
        elif self.backend == 'onnx':
            self._actor = _OnnxActor(self.card.path)
        else:
            self._actor = _TorchFleetActor(self.card, self.obs_size)
        width = getattr(self._actor, 'input_size', None)
        if width is not None and width != self.obs_size:
            raise PolicyError(f'{self.card.path.name} takes observations of size {width}, '
                              f'its card and window {self.window} give {self.obs_size}')
        self.deterministic, self.masked, self.seed = bool(deterministic), bool(masked), int(seed)
        self.env: FleetParallelEnv | None = None
        self.decisions = 0
        self.overrides = 0
        self.mask_overrides = 0
        self.shield_overrides = 0
        self.idle_waits = 0
        self.lookahead_overrides = 0
        self.lookahead_ticks = 0
        self.rows: np.ndarray | None = None

    def reset(self, twin: FleetTwin) -> None:
        """Build the observation tables for the twin's store; zero the counters and the draw."""
        self.env = FleetParallelEnv(store=twin.store, n_robots=twin.n, n_items=1,
                                    window=self.window, sight=self.sight,
                                    intent=self.intent, dwell_wants=self.dwell_wants,
                                    sequential=self.sequential)
        self.rng = np.random.default_rng(self.seed)
        self._look_rng = np.random.default_rng([self.seed, 1])
        self.decisions = 0
        self.overrides = 0
        self.mask_overrides = 0
        self.shield_overrides = 0
        self.idle_waits = 0
        self.lookahead_overrides = 0
        self.lookahead_ticks = 0
        self._pibt: PIBTPlanner | None = None
        if self.shield in ('pibt', 'pibt_ranked'):
            self._pibt = PIBTPlanner(seed=self.seed)
            self._pibt.reset(twin)

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """Return the action logits ``(N, 5)`` for observations ``(N, obs_size)``."""
        return np.asarray(self._actor.logits(obs), dtype=np.float64)

    def _decide(self, twin: FleetTwin, noise: np.ndarray, pibt: PIBTPlanner | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                           np.ndarray]:
        """Return ``(act, bare, choice, first, idle, rows)`` for one draw ``noise`` ``(N, 5)``.

        ``act`` is what the robots do (through the safety layer; ``pibt`` is the PIBT
        planner it uses, advanced by the call), ``bare`` the policy's draw without the
        mask, ``choice`` the masked draw, ``first`` what PIBT was handed, ``idle`` the
        robots whose draw PIBT got as WAIT (no pick-list) and ``rows`` the observations
        the network decided from (sequential: each robot's as it saw it at its turn).
        """
        obs, masks = self.env.observe_twin(twin)
        if self.sequential:
            # robots decide in priority order, each seeing the next cells of those before
            # it (fleet_env's commitment channel); a robot broadcasts what it will do
            # (the masked choice, or its bare draw without the mask). A robot without a
            # pick-list has the lowest priority: only other idle robots see its draw.
            logits = np.zeros((twin.n, N_FLEET_ACTIONS))

            def choose(robots: np.ndarray, rows: np.ndarray) -> np.ndarray:
                logits[robots] = self.logits(rows) / self.temperature
                z = logits[robots] + noise[robots]
                return np.argmax(np.where(masks[robots], z, -np.inf) if self.masked else z,
                                 axis=1)

            decide_in_waves(self.env, obs, choose)
        else:
            logits = self.logits(obs) / self.temperature
        bare = np.argmax(logits + noise, axis=1)
        if not self.masked:
            return bare, bare, bare, bare, np.zeros(twin.n, dtype=bool), obs
        choice = np.argmax(np.where(masks, logits + noise, -np.inf), axis=1)
        act = first = choice
        idle = np.zeros(twin.n, dtype=bool)
        if pibt is not None:
            # a robot without a pick-list asks PIBT to wait: training never has one (the env
            # hands out the next list at once), so the network's draw there is noise, and
            # PIBT still pushes it aside for a robot that needs its cell. (With the mask
            # alone it keeps its draw: nothing else would move it out of another's way.)
            idle = (twin.goal < 0) & (choice != WAIT)
            first = np.where(idle, WAIT, choice)
            ranking = None
            if self.shield == 'pibt_ranked':
                # every move in the policy's order of the same draw (masked moves last): the
                # first is `choice`; an idle robot keeps WAIT, then PIBT's order
                z = np.where(masks, logits + noise, -np.inf)
                ranking = np.argsort(np.argsort(-z, axis=1, kind='stable'), axis=1)
                ranking[twin.goal < 0] = -1
            act = pibt.plan(twin, first=first, ranking=ranking)
        return act, bare, choice, first, idle, obs

    def _draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return (np.zeros((n, N_FLEET_ACTIONS)) if self.deterministic
                else rng.gumbel(size=(n, N_FLEET_ACTIONS)))

    def _look_ahead(self, twin: FleetTwin, own: np.ndarray, rows: np.ndarray,
                    pibt: PIBTPlanner | None, after: PIBTPlanner | None
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the best of ``rollouts`` candidate moves of the fleet and its rows.

        ``rows`` are ``own``'s; the rows returned are the chosen candidate's (what the
        network decided that draw from). The best is by the work done in ``lookahead`` ticks.

        Candidate 0 is ``own`` (the draw this tick would play without look-ahead); the
        others are fresh draws of the policy through the same safety layer (``pibt``: the
        PIBT planner as it was before this tick), duplicates dropped. Each candidate is
        played on a fork of the twin, then the policy (and layer; ``after``: PIBT as
        it is after this tick) drives ``lookahead - 1`` more ticks with the same draws for
        every candidate. The score is the work done: the drop of the fleet's
        :meth:`~darkstore_sim.fleet.FleetTwin.remaining_work`. Ties keep ``own``.

        The forks keep only what a planner sees of the people (where each stands and steps
        next; their later lists come from one draw of the planner's own per tick, the same
        for every candidate), and nobody hands out pick-lists in them: a robot that finishes
        within the horizon waits there, and its work counts up to the drop-off.
        """
        cands = [own]
        cand_rows = [rows]
        seen = {own.tobytes()}
        for _ in range(self.rollouts - 1):
            out = self._decide(twin, self._draw(self._look_rng, twin.n),
                               None if pibt is None else pibt.fork())
            act = out[0]
            if act.tobytes() not in seen:
                seen.add(act.tobytes())
                cands.append(act)
                cand_rows.append(out[5])
        if len(cands) == 1:
            return own, rows
        self.lookahead_ticks += 1
        draws = [self._draw(self._look_rng, twin.n) for _ in range(self.lookahead - 1)]
        people = int(self._look_rng.integers(2**63)) if twin.humans else 0
        start = int(twin.remaining_work().sum())
        best, best_rows, best_score = own, rows, None
        for act, seen_rows in zip(cands, cand_rows):
            score = self._score(twin, act, draws, after, start, people)
            if best_score is None or score > best_score:
                best, best_rows, best_score = act, seen_rows, score
        return best, best_rows

    def _score(self, twin: FleetTwin, act: np.ndarray, draws: Sequence[np.ndarray],
               after: PIBTPlanner | None, start: int, people: int) -> int:
        """Return the work done by playing ``act``, then the policy on ``draws``, on a fork.

        ``start``: the twin's summed remaining work; ``people``: seeds the fork's people.
        """
        sim = twin.fork(observed_only=True, rng=np.random.default_rng(people))
        shield = None if after is None else after.fork()
        sim.tick(act)
        for noise in draws:
            sim.tick(self._decide(sim, noise, shield)[0])
        return start - int(sim.remaining_work().sum())

    def plan(self, twin: FleetTwin) -> np.ndarray:
        """Return one Direction per robot; count decisions where the safety layer changed it.

        :attr:`rows` then holds the observations ``(N, obs_size)`` the network decided the
        played draw from (sequential networks: each robot's row as it saw it at its turn,
        the commitment channel showing the masked draws of the robots before it; with the
        look-ahead, the chosen candidate's).
        """
        if self.env is None or self.env.store is not twin.store or self.env.n != twin.n:
            self.reset(twin)
        pibt = self._pibt if self.masked else None
        before = None if pibt is None or not self.lookahead else pibt.fork()
        act, bare, choice, first, idle, rows = self._decide(twin, self._draw(self.rng, twin.n),
                                                            pibt)
        own = act
        if self.lookahead:
            act, rows = self._look_ahead(twin, own, rows, before, pibt)
            self.env.twin = twin            # the env observes the real twin again
        self.rows = rows
        free = ~twin.frozen()   # a dwelling robot's WAIT is the twin's rule, not an override
        if self.masked:
            self.decisions += int(free.sum())
            self.overrides += int((free & (own != bare)).sum())   # the safety layer's
            self.mask_overrides += int((free & (choice != bare)).sum())
            self.shield_overrides += int((free & (own != first)).sum())
            self.idle_waits += int((free & idle).sum())
            self.lookahead_overrides += int((free & (act != own)).sum())
        return act.astype(np.int64)


#: single-robot policies that, with several robots, mean the learned fleet policy: the
#: bare network and its sampled draw (the fleet planner always samples, at T = 1)
LEARNED_PICKER_POLICIES = tuple(p for p in LEARNED_POLICIES if p in ('ppo', 'ppo_sampled'))


def launch_overrides(robots: int, policy: str | None = None, planner: str | None = None,
                     options: Mapping[str, str | None] | None = None
                     ) -> dict[str, dict[str, Any]]:
    """Return the per-node parameter overrides that launch arguments ask for.

    The one rule behind ``ros2 launch darkstore_bringup darkstore.launch.py``,
    ``darkstore launch`` and ``darkstore demo``; ``None`` or ``''`` means not
    given (the parameter file's value stands).

    * One robot: ``policy`` goes to the picker; a fleet planner or a ``planner_*``
      option is refused (there is no fleet sim to take it).
    * Several robots: ``planner`` and the ``planner_*`` options
      (``options``: option name → text, :data:`~darkstore_sim.planner_plugins.PLANNER_OPTIONS`)
      go to the fleet sim; ``policy`` ``ppo`` or ``ppo_sampled`` means the learned fleet
      policy, ``planner`` ``mappo``; any other policy (a router, a masked variant)
      drives one robot and is refused, and so is ``policy:=ppo`` with another planner.

    Raises ``ValueError`` with the reason.
    """
    from darkstore_sim.planner_plugins import planner_names, planner_parameters

    if int(robots) < 1:
        raise ValueError(f'robots must be >= 1, got {robots}')
    policy, planner = (policy or '').strip(), (planner or '').strip()
    fleet: dict[str, Any] = planner_parameters(dict(options or {}))
    if int(robots) == 1:
        given = ([f'planner {planner!r}'] if planner else []) + sorted(fleet)
        if given:
            raise ValueError(f'{", ".join(given)}: fleet planner settings apply with robots > 1;'
                             ' one robot walks with its picker policy')
        return {'picker_node': {'policy': policy}} if policy else {}
    if policy:
        if policy not in LEARNED_PICKER_POLICIES:
            raise ValueError(f'policy {policy!r} drives one robot; with several robots the '
                             f'fleet walks with planner:=<{"|".join(planner_names())}> (or '
                             f'policy:=ppo for the learned fleet policy, {LEARNED_FLEET_PLANNER})')
        if planner and planner != LEARNED_FLEET_PLANNER:
            raise ValueError(f'policy {policy!r} asks for the learned fleet policy '
                             f'({LEARNED_FLEET_PLANNER}) but planner is {planner!r}: give one '
                             'of the two')
        planner = LEARNED_FLEET_PLANNER
    if planner:
        fleet['planner'] = planner
    return {'fleet_sim_node': fleet} if fleet else {}


def _flag(name: str, value: bool | str | None) -> bool:
    """Return a launch flag (``True``, ``'true'``, ``'1'`` …; ``None`` or ``''``: false)."""
    from darkstore_sim.planner_plugins import parse_flag

    if isinstance(value, bool):
        return value
    return bool((value or '').strip()) and parse_flag(name, value)


def time_overrides(robots: int, nodes: Sequence[str], use_sim_time: bool | str | None = None,
                   publish_clock: bool | str | None = None) -> dict[str, dict[str, Any]]:
    """Return the sim-time parameters of every node of a bring-up (the launch file's rule).

    ``use_sim_time`` goes to every node in ``nodes`` (each keeps its own, as ROS 2 has no
    global parameter); ``publish_clock`` makes the single-robot ``sim_node`` own
    ``/clock``. The fleet sim has no clock of its own, so ``publish_clock`` with
    ``robots`` > 1 is refused (``ValueError`` with the reason): play one
    (``ros2 bag play --clock``) or leave ``use_sim_time`` off. Flags not given leave the
    parameter file's values standing.
    """
    sim_time = _flag('use_sim_time', use_sim_time)
    clock = _flag('publish_clock', publish_clock)
    if clock and int(robots) > 1:
        raise ValueError('publish_clock: only the single-robot sim_node owns /clock; with '
                         'robots > 1 play a clock (`ros2 bag play --clock`) or leave '
                         'use_sim_time off')
    out: dict[str, dict[str, Any]] = {n: {'use_sim_time': True} for n in nodes} if sim_time else {}
    if clock:
        out.setdefault('sim_node', {})['publish_clock'] = True
    return out
