# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""DAgger from a fleet planner, then (optionally) PPO: the fleet policy by imitation.

The learned fleet policy is the same network as :mod:`training.fleet_train`'s (SB3
MaskablePPO ``MlpPolicy``, shared by every robot, acting on the robot's own
observation, 168 numbers with the default 5 × 5 view; same ``model.zip`` + ``model.json``
run folder, same ONNX export). Only the training differs: a planner is a **teacher at
training time only** (``dagger: teacher:``, :data:`TEACHERS`): ``prioritized`` (the default,
:class:`darkstore_sim.fleet_planners.PrioritizedPlanner`, cooperative A* over a
space-time reservation table of the *whole* fleet; :class:`PrioritizedTeacher`) or
``pibt`` (:class:`darkstore_sim.fleet_planners.PIBTPlanner`, one reactive step per
tick from the robots' cells, goals and goal ages; :class:`PIBTTeacher`) or, for sequential
envs, ``committed`` (prioritized, replanned before each wave around the moves the robots
decided before it made; :class:`CommittedTeacher`) or ``lookahead`` (the fleet sim's look-ahead
layer over a trained network, ``teacher_model`` or ``init``: expert iteration;
:class:`LookaheadTeacher`). ``init`` starts the learner from a run's weights. The teacher
sees the whole store; the robot never does, at run time the policy acts on its own
observation alone, as before.

Stage 1, DAgger (Ross, Gordon & Bagnell 2011). Iteration ``i`` rolls out the fleet env
(13 × 13, one env per entry of ``fleets``, fresh training pick-lists of the
``'train'`` bucket of :mod:`training.splits` every episode: :func:`episode_env`) with a
β-mixture: each free robot, each tick, takes the teacher's action with probability
``β_i = beta0 · beta_decay^i`` and otherwise the learner's (sampled through the action
mask at T = 1, as the planner ``mappo`` runs it). Every free robot's observation is
labelled with the teacher's action **for the current state** (:class:`PrioritizedTeacher`,
:class:`PIBTTeacher`),
the dataset is aggregated over iterations and the actor (``policy_net`` +
``action_net``) is trained on it by masked cross-entropy (:func:`masked_cross_entropy`).

Stage 2 (the fleet config's ``n_timesteps`` > 0; 0 is DAgger only): PPO for
``n_timesteps`` agent-steps from the BC weights, on the fleet config's PPO keys and
rewards, after ``value_warmup`` agent-steps of PPO with the actor frozen (the
value head starts untrained; its first advantages would otherwise wreck the actor), at the
config's ``learning_rate``, constant or decayed linearly to 0 (``lr_decay``, :data:`LR_DECAYS`).
With ``checkpoint_every: K`` > 0 the weights are also saved at the first rollout boundary
past every K PPO steps (and at the end), each as a complete run folder
``runs/<name>_<seed>/checkpoints/<name>_<seed>_p<PPO steps>/`` (``model.zip`` + card,
``checkpoint_of`` naming the run), so the benchmark and the export take a checkpoint as
they take a run: per-seed early stopping on a validation sample (``training.fleet_select``).

Config: a fleet config (:func:`training.fleet_train.load_config`'s keys) with one more
key, ``dagger:`` (:data:`DAGGER_DEFAULTS`; unknown keys are refused), e.g.
``training/configs/mappo_fleet_dagger.yaml``. Run:
``python -m training.fleet_imitation --config FILE --seed S`` → ``runs/<name>_<seed>/``.
"""

from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path
import sys
import time
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import yaml

from training import ensure_workspace_path, model_zip, ROOT

ensure_workspace_path()

from darkstore_picker.policy import write_model_card  # noqa: E402
from darkstore_sim.fleet import FleetTwin, WAIT  # noqa: E402
from darkstore_sim.fleet_env import decide_in_waves, FleetParallelEnv, priority_key  # noqa: E402
from darkstore_sim.fleet_planners import (  # noqa: E402
    DEFAULT_LOOKAHEAD,
    DEFAULT_ORDERS,
    human_view,
    PIBTPlanner,
    PrioritizedOrders,
    PrioritizedPlanner,
)
from training.fleet_rl import actor_logits, FleetVecEnv  # noqa: E402
from training.fleet_train import (  # noqa: E402
    ENV_NAME,
    episode_env,
    load_config,
    make_vec_env,
    PPO_KEYS,
    store_pool,
)

DAGGER_DEFAULTS: dict[str, Any] = {
    'teacher': 'prioritized',     # TEACHERS: the best planner of the benchmark by default
    'iterations': 8,              # DAgger iterations (0: PPO alone from scratch, the control)
    'beta0': 1.0,                 # teacher share of the actions in iteration 0
    'beta_decay': 0.5,            # beta_i = beta0 * beta_decay ** i
    'episodes': 1,                # episodes per entry of fleets per iteration
    'epochs': 4,                  # BC passes over the aggregated dataset per iteration
    'bc_lr': 1e-3,                # Adam step size of the BC updates
    'bc_batch': 512,              # BC minibatch
    'value_warmup': 40_000,       # stage 2: agent-steps of PPO with the actor frozen first
    'drop_unplanned': False,      # leave out robots the teacher holds no plan for (search failed;
                                  # prioritized only: PIBTTeacher always decides, drops none)
    'consistent_rows': False,     # sequential only: leave out a robot's row when a robot it saw
                                  # decide before it did not take the teacher's action (the
                                  # label, the teacher's joint plan, assumes it did)
    'lr_decay': 'constant',       # stage 2 PPO step size: LR_DECAYS
    'checkpoint_every': 0,        # stage 2: save a checkpoint run folder every this many PPO steps
    'checkpoint_iterations': 0,   # stage 1: save a checkpoint run folder every this many DAgger
                                  # iterations (0: none)
    'init': '',                   # a run folder (or its model.zip) whose weights the learner
                                  # starts from ('' : fresh weights); the config must build the
                                  # same network
    'teacher_model': '',          # the lookahead teacher's base network (a run folder or zip;
                                  # '' : init)
    'teacher_lookahead': DEFAULT_LOOKAHEAD[0],   # the lookahead teacher's ticks and candidate
    'teacher_rollouts': DEFAULT_LOOKAHEAD[1],    # draws (the fleet sim's serving by default)
    'teacher_orders': DEFAULT_ORDERS,   # the prioritized_orders teacher's priority orders per
                                        # planning tick (the planner's default)
}

LOOKAHEAD_KEYS = ('teacher_model', 'teacher_lookahead', 'teacher_rollouts')
"""Dagger keys only the ``lookahead`` teacher reads (refused with another teacher)."""
ORDERS_KEYS = ('teacher_orders',)
"""Dagger keys only the ``prioritized_orders`` teacher reads (refused with another teacher)."""

OBSERVATION_KEYS = ('window', 'sight', 'intent', 'sequential', 'dwell_wants')
"""Fleet config keys that fix what a network observes: a teacher's and an init's must match."""

NETWORK_KEYS = ('net_arch', 'activation_fn')
"""Fleet config keys that fix the actor's shape: an init's must match too."""

LR_DECAYS = ('constant', 'linear')
"""Stage 2's PPO step size over its ``n_timesteps``: ``constant`` (``learning_rate``
throughout) or ``linear`` (from ``learning_rate`` down to 0 at the last PPO step; the
value warm-up before it keeps ``learning_rate``)."""


def linear_decay(lr: float, warm: int, steps: int) -> Any:
    """Return SB3's step-size schedule for the PPO phase after ``warm`` warm-up steps.

    SB3 calls it with the progress remaining of the ``learn`` call, whose horizon is
    ``warm + steps``: ``p = 1 - t / (warm + steps)``, so the step size is
    ``lr * (warm + steps) * p / steps``: ``lr`` at ``t = warm``, 0 at ``t = warm + steps``.
    """
    total = int(warm) + int(steps)

    def schedule(progress_remaining: float) -> float:
        return float(lr) * min(1.0, max(0.0, progress_remaining * total / int(steps)))
    return schedule


def check_network(card: Any, cfg: Mapping[str, Any], what: str, keys: Sequence[str]) -> None:
    """Refuse (``ValueError``) a trained network whose ``keys`` differ from the config's."""
    from darkstore_picker.fleet_policy import fleet_settings
    from darkstore_picker.policy import PolicyError

    try:
        theirs = fleet_settings(card)
    except PolicyError as exc:
        raise ValueError(f'{what}: {exc}') from None
    given = load_config({ENV_NAME: {k: theirs[k] for k in keys if k in theirs}})
    differ = [f'{k} {given[k]!r} (config {cfg[k]!r})' for k in keys if given[k] != cfg[k]]
    if differ:
        raise ValueError(f'{what} {card.path.parent.name}: its network differs from the '
                         f"config's: {', '.join(differ)}")


def load_dagger_config(path: str | Path | Mapping[str, Any]) -> tuple[dict[str, Any],
                                                                     dict[str, Any]]:
    """Return ``(fleet config, dagger config)``; ``ValueError`` for unknown or bad keys."""
    raw = path if isinstance(path, Mapping) else yaml.safe_load(Path(path).read_text())
    if not isinstance(raw, Mapping) or not isinstance(raw.get(ENV_NAME), Mapping):
        raise ValueError(f'a fleet config has one top-level key {ENV_NAME!r}')
    inner = dict(raw[ENV_NAME])
    given = inner.pop('dagger', None) or {}
    if not isinstance(given, Mapping):
        raise ValueError('dagger: must be a mapping')
    cfg = load_config({ENV_NAME: inner})
    dcfg = dict(DAGGER_DEFAULTS)
    dcfg.update(given)
    unknown = sorted(set(dcfg) - set(DAGGER_DEFAULTS))
    if unknown:
        raise ValueError(f'unknown dagger keys {unknown}')
    teacher = make_teacher(dcfg['teacher'], dcfg)   # an unknown name or a bad network fails here
    for name, keys in ((LookaheadTeacher.name, LOOKAHEAD_KEYS),
                       (PrioritizedOrdersTeacher.name, ORDERS_KEYS)):
        set_here = sorted(k for k in keys if k in given and given[k] != DAGGER_DEFAULTS[k])
        if dcfg['teacher'] != name and set_here:
            raise ValueError(f"{', '.join(set_here)}: only the {name} teacher reads them "
                             f"(teacher is {dcfg['teacher']!r})")
    if dcfg['teacher'] == LookaheadTeacher.name:
        check_network(teacher.planner.card, cfg, 'teacher', OBSERVATION_KEYS)
        if cfg['sequential'] and (float(dcfg['beta0']) != 1 or float(dcfg['beta_decay']) != 1):
            raise ValueError('the lookahead teacher with sequential: true needs beta0 and '
                             'beta_decay 1: its rows are the ones its network saw (the '
                             'commitment channel showing its own draws), which a mixture '
                             "with the learner's moves would not show")
    if dcfg['init']:
        from darkstore_picker.policy import load_model_card, PolicyError

        if not model_zip(dcfg['init']).is_file():
            raise ValueError(f"init: no checkpoint at {model_zip(dcfg['init'])} (a run folder "
                             'or its model.zip)')
        try:
            card = load_model_card(model_zip(dcfg['init']))
        except PolicyError as exc:
            raise ValueError(f'init: {exc}') from None
        check_network(card, cfg, 'init', OBSERVATION_KEYS + NETWORK_KEYS)
    if dcfg['lr_decay'] not in LR_DECAYS:
        raise ValueError(f"lr_decay must be one of {', '.join(LR_DECAYS)}, "
                         f"got {dcfg['lr_decay']!r}")
    if not 0 <= float(dcfg['beta0']) <= 1 or not 0 <= float(dcfg['beta_decay']) <= 1:
        raise ValueError('beta0 and beta_decay must be in [0, 1]')
    if int(dcfg['iterations']) < 0:
        raise ValueError(f"dagger iterations must be >= 0, got {dcfg['iterations']}")
    if int(dcfg['iterations']) == 0 and int(cfg['n_timesteps']) == 0:
        raise ValueError('no DAgger iterations and no PPO steps: nothing to train')
    for k in ('checkpoint_every', 'checkpoint_iterations'):
        if int(dcfg[k]) < 0:
            raise ValueError(f'{k} must be >= 0, got {dcfg[k]}')
    if int(dcfg['checkpoint_iterations']) > int(dcfg['iterations']):
        raise ValueError(f"checkpoint_iterations {dcfg['checkpoint_iterations']} > iterations "
                         f"{dcfg['iterations']}: no checkpoint would be written")
    for k in ('episodes', 'epochs', 'bc_batch'):
        if int(dcfg[k]) < 1:
            raise ValueError(f'dagger {k} must be >= 1, got {dcfg[k]}')
    if int(dcfg['value_warmup']) < 0 or int(cfg['n_timesteps']) < 0:
        raise ValueError('value_warmup and n_timesteps must be >= 0')
    if float(dcfg['bc_lr']) <= 0:
        raise ValueError('bc_lr must be > 0')
    if cfg['critic'] != 'local':
        raise ValueError('fleet_imitation trains the local-critic MlpPolicy only')
    if not isinstance(dcfg['consistent_rows'], bool):
        raise ValueError(f"consistent_rows must be true or false, got {dcfg['consistent_rows']!r}")
    if dcfg['consistent_rows'] and not cfg['sequential']:
        raise ValueError('consistent_rows needs sequential: true (rows see earlier decisions)')
    if getattr(TEACHERS[dcfg['teacher']], 'per_wave', False) and not cfg['sequential']:
        raise ValueError(f"teacher {dcfg['teacher']} needs sequential: true (it labels each "
                         'wave given the moves decided before it)')
    return cfg, dcfg


def beta_schedule(dcfg: Mapping[str, Any]) -> list[float]:
    """Return β per DAgger iteration: ``beta0 · beta_decay^i``."""
    return [float(dcfg['beta0']) * float(dcfg['beta_decay']) ** i
            for i in range(int(dcfg['iterations']))]


class PrioritizedTeacher:
    """The prioritized planner as a labeller: its action for the twin's *current* state.

    :class:`PrioritizedPlanner` keeps reserved space-time plans and follows them while
    every robot stands where its plan says; as soon as one robot is off its plan (here:
    the learner moved differently, or a move was refused), its :meth:`plan` replans
    every robot from the current cells (``_replan_all``), so the label is the planner's
    answer to this state, never the next step of a plan the robots did not follow. It
    must see every tick (:meth:`label` once per tick, before the tick), as the planner
    does in the benchmark.
    """

    name = 'prioritized'

    def __init__(self, **planner_kwargs: Any) -> None:
        self.planner = PrioritizedPlanner(**planner_kwargs)

    def reset(self, twin: FleetTwin, seed: int | None = None) -> None:
        """Forget every plan: a new twin (episode).

        ``seed`` is ignored: the planner's restarts keep the seed it was built with, as
        before the PIBT teacher existed.
        """
        self.planner.reset(twin)

    def label(self, twin: FleetTwin) -> np.ndarray:
        """Return the teacher's Direction per robot for the twin as it stands now."""
        return np.asarray(self.planner.plan(twin), dtype=np.int64)

    def planned(self, twin: FleetTwin) -> np.ndarray:
        """Return which robots the last :meth:`label` had a plan for.

        A robot with a task whose search failed (every priority order, then the
        backoff) holds only its own cell: its label WAIT is the planner giving up,
        not a decision. With a task a plan always holds at least one dwell tick more.
        """
        has_task = np.array([t is not None for t in twin.tasks])
        size = np.array([len(p) for p in self.planner.plans])
        return ~has_task | (size > 1)


class PrioritizedOrdersTeacher(PrioritizedTeacher):
    """:class:`PrioritizedOrders` as a labeller: prioritized planning over many priority orders.

    As :class:`PrioritizedTeacher` (the label is the planner's answer to the current state:
    a learner's deviation puts a robot off its plan, and the planner replans), with up to
    ``orders`` priority orders tried on every tick it plans. The learner leaves the plans
    often, so it plans on most ticks: the labels cost about ``orders`` full replans each.

    Its priority orders are seeded as the planner's default (seed 0, restarted with each
    episode), as :class:`PrioritizedTeacher` keeps prioritized's: every training seed sees
    the same stream of orders.

    Args:
        orders: priority orders per planning tick (:class:`PrioritizedOrders`'s ``orders``).
    """

    name = 'prioritized_orders'

    def __init__(self, orders: int = DEFAULT_ORDERS) -> None:
        self.planner = PrioritizedOrders(orders=orders)


class _OncePerTick:
    """A teacher that decides once per tick from per-twin state (``planner.plan(twin)``).

    The planner's state (priorities, draws) advances with each plan, so :meth:`label`
    plans once per tick of a twin and a second call in the same tick returns the first
    answer; ``_started()`` says whether :meth:`reset` has built the planner.
    """

    planner: Any
    _at: tuple[int, int] | None = None
    _last: np.ndarray

    def _started(self) -> bool:
        raise NotImplementedError

    def label(self, twin: FleetTwin) -> np.ndarray:
        """Return the teacher's Direction per robot for the twin as it stands now."""
        if not self._started():
            raise ValueError(f'{type(self).__name__}.label() before reset()')
        at = (id(twin), int(twin.tick_count))
        if at != self._at:
            self._last = np.asarray(self.planner.plan(twin), dtype=np.int64)
            self._at = at
        return self._last.copy()

    def planned(self, twin: FleetTwin) -> np.ndarray:
        """Every robot: the teacher always decides (one it cannot move stays, by its rule)."""
        return np.ones(twin.n, dtype=bool)


class PIBTTeacher(_OncePerTick):
    """PIBT as a labeller: its one-step decision for the twin's *current* state.

    :class:`PIBTPlanner` keeps no plan, only per-twin priorities (a goal's age since it
    was set, reset when the goal changes or is reached, random tie-breakers drawn at
    :meth:`reset`); each :meth:`PIBTPlanner.plan` ages them by one tick and decides every
    robot's next cell from the cells, goals and dwells as they stand, so a learner's
    deviation never makes a label stale. Two things keep the label the planner's for
    the current state: :meth:`reset` builds a fresh planner per twin (no priorities
    carried over from the last episode), and a second :meth:`label` call in the same
    tick returns the first answer instead of aging the priorities twice. Call it once
    per tick, before the tick, as the benchmark does.

    Args:
        seed: the planner's tie-breaker seed when :meth:`reset` gets none.
    """

    name = 'pibt'

    def __init__(self, seed: int = 0) -> None:
        self.seed = int(seed)
        self.planner: PIBTPlanner | None = None
        self._at: tuple[int, int] | None = None
        self._last = np.empty(0, dtype=np.int64)

    def reset(self, twin: FleetTwin, seed: int | None = None) -> None:
        """Start a fresh planner on a new twin (episode); ``seed`` its tie-breakers."""
        self.planner = PIBTPlanner(seed=self.seed if seed is None else int(seed))
        self.planner.reset(twin)
        self._at = None

    def _started(self) -> bool:
        return self.planner is not None


class CommittedTeacher:
    """The prioritized teacher, told the moves decided before each wave.

    For sequential envs (``sequential: true``) only. The joint plan of
    :class:`PrioritizedTeacher` assumes every robot follows it; once the learner drives,
    the robots decided before a robot often did not, and its row shows their real next
    cells (the commitment channel) beside a label that ignores them. This teacher plans
    around what the robot saw:

    * :meth:`label`, once per tick before the first wave: :class:`PrioritizedTeacher`'s
      labels (the planner's reserved plans, replanned when a robot is off them). They
      are the labels of the first wave.
    * :meth:`relabel`, before each later wave: when robots decided so far are free and
      did not take their labels, they are replanned from the cells they committed to
      (held at the next tick), then every robot with a task not decided yet, in the
      decision order (then in the planner's random restart orders while one fails)
      (:func:`~darkstore_sim.fleet_env.priority_key`); the wave's labels are the first
      steps of those plans. If one of these searches fails, the reservations go back
      to what they were and the labels stay the joint plan's (counted in
      :attr:`fallbacks`, and tried again before the next wave; :attr:`replanned` counts
      the waves that were relabelled and :attr:`changed` the free robots' labels that
      differ from the joint plan's). A robot decided before whose own search fails from
      its committed cell holds just that cell at the next tick (:attr:`held`), the
      robots after it plan around it, and the planner replans everyone at the next tick.
      Robots that dwell or have no task keep their reservations, as in the planner.

    The replanned paths stay the planner's plans, so a robot that then follows them is
    on plan at the next tick.
    """

    name = 'committed'
    per_wave = True

    def __init__(self, **planner_kwargs: Any) -> None:
        self.base = PrioritizedTeacher(**planner_kwargs)
        self.planner = self.base.planner
        self.replanned = self.fallbacks = self.held = self.changed = 0

    def reset(self, twin: FleetTwin, seed: int | None = None) -> None:
        """Forget every plan: a new twin (episode). ``seed`` is ignored, as for prioritized."""
        self.base.reset(twin, seed)
        self.replanned = self.fallbacks = self.held = self.changed = 0
        self._label = np.full(twin.n, WAIT, dtype=np.int64)
        self._seen = np.zeros(twin.n, dtype=bool)

    def label(self, twin: FleetTwin) -> np.ndarray:
        """Return the prioritized teacher's labels for the tick (the first wave's)."""
        self._label = self.base.label(twin)
        self._joint = self._label.copy()
        self._seen = np.zeros(twin.n, dtype=bool)
        self._frozen = twin.frozen()
        frozen = self._frozen
        key = priority_key(twin)
        self._order = sorted(range(twin.n), key=lambda i: (not frozen[i], -int(key[i])))
        held, ahead = human_view(twin)
        self._avoid = held | ahead
        return self._label.copy()

    def relabel(self, twin: FleetTwin, robots: np.ndarray, chosen: np.ndarray,
                decided: np.ndarray, nxt: np.ndarray) -> np.ndarray:
        """Return the labels of ``robots`` given the moves decided so far.

        ``chosen``: every robot's action (meaningful where ``decided``); ``nxt``: the
        cell each decided robot broadcasts (:meth:`FleetParallelEnv.next_cells`, its own
        cell when it cannot move). A deviation that could not be planned around (a
        fallback, or the planner's backoff) is tried again before the next wave.
        """
        p = self.planner
        now = int(twin.tick_count)
        robots = np.asarray(robots, dtype=np.int64)
        free = ~self._frozen
        new = decided & ~self._seen & free & (chosen != self._label)
        self._seen |= decided & ~new
        if new.any() and now >= p.wait_until:
            redo = [i for i in self._order if new[i]]
            # robots without a task or dwelling keep their cells reserved, as in the planner
            later = [i for i in self._order
                     if not decided[i] and free[i] and twin.goal[i] >= 0]
            table = p.table
            saved = table.snapshot(), [list(x) for x in p.plans], p.start.copy()
            for i in redo + later:
                table.release(i)
            ok, held = True, 0
            for i in redo:
                first = int(nxt[i])
                if first in self._avoid:      # a human is there: the twin will refuse the move
                    first = int(twin.pos[i])
                if not p._plan_robot(twin, i, now, self._avoid, first=first):
                    ok = self._hold(i, now, int(twin.pos[i]), first)
                    held += 1
                    if not ok:
                        break
            if ok and later:
                # the robots after them: the decision order, then the planner's random restarts
                committed = table.snapshot()
                orders = [later] + [list(p.rng.permutation(later)) for _ in range(p.restarts)]
                for k, order in enumerate(orders):
                    if k:
                        table.restore(committed)
                    ok = all([p._plan_robot(twin, i, now, self._avoid) for i in order])
                    if ok:
                        break
            if ok:
                self._seen |= new
                self.replanned += int(bool(later))
                self.held += held
                if held:
                    p.pending = True   # a held robot has no plan past t + 1: replan next tick
                for i in later:
                    plan = p.plans[i]
                    self._label[i] = int(p.graph._dir(plan[0], plan[1])) if len(plan) > 1 \
                        else WAIT
            else:
                self.fallbacks += 1
                table.restore(saved[0])
                p.plans, p.start = saved[1], saved[2]
        self.changed += int(((self._label[robots] != self._joint[robots]) & free[robots]).sum())
        return self._label[robots].copy()

    def _hold(self, i: int, now: int, cell: int, nxt: int) -> bool:
        """Reserve only what robot ``i`` committed to (its cell now, ``nxt`` next tick).

        The fallback when no plan goes on from ``nxt``: the robots after it still plan
        around the move it made (and the planner replans everyone at the next tick).
        False if even that clashes.
        """
        p = self.planner
        p.table.release(i)
        if not (p.table.free(now, cell, i) and p.table.move_free(now, cell, nxt, i)):
            return False
        p.table.reserve(i, now, cell)
        p.table.reserve(i, now + 1, nxt)
        p.plans[i], p.start[i] = [cell, nxt], now
        return True

    def planned(self, twin: FleetTwin) -> np.ndarray:
        """As :meth:`PrioritizedTeacher.planned`: which robots hold a plan."""
        return self.base.planned(twin)


def network_name(path: str | Path) -> str:
    """Return a network's name: its run folder's (``runs/x``, ``runs/x/model.zip``) or stem."""
    path = Path(path)
    if path.is_dir():
        return path.name
    return path.parent.name if path.name == 'model.zip' else path.stem


class LookaheadTeacher(_OncePerTick):
    """The look-ahead layer over a learned fleet policy as a labeller: expert iteration.

    :class:`~darkstore_picker.fleet_policy.FleetPolicyPlanner` with ``lookahead`` ticks and
    ``rollouts`` candidate draws over the network ``model`` (the fleet sim's default
    serving: each tick the best of the candidate draws through the PIBT shield, scored on
    forks of the twin). It is centralised (it reads every robot's task) and is used at
    training time only: the learner is trained on its moves, the policy improvement
    operator of expert iteration (Anthony, Tian & Barber 2017; Silver et al. 2017), and at
    run time acts on its own observation again. The label of a robot is the move the
    layer plays for it (after the shield). Like :class:`PIBTTeacher` it keeps per-twin
    state (the shield's priorities, its draws) and must see every tick, once, before the
    tick; a second :meth:`label` call in the same tick returns the first answer.

    Args:
        model: the base network, a run folder or its ``model.zip`` (with its card).
        lookahead, rollouts: the layer's ticks and candidate draws.
        seed: the draws' seed when :meth:`reset` gets none.
    """

    name = 'lookahead'
    shielded = True     # its moves come through the PIBT shield: collect() adds no second one

    def __init__(self, model: str | Path = '', lookahead: int = DEFAULT_LOOKAHEAD[0],
                 rollouts: int = DEFAULT_LOOKAHEAD[1], seed: int = 0) -> None:
        from darkstore_picker.fleet_policy import FleetPolicyPlanner
        from darkstore_picker.policy import PolicyError

        if not str(model):
            raise ValueError('the lookahead teacher needs a base network: dagger teacher_model '
                             '(or init), a run folder or its model.zip')
        if int(lookahead) < 1:
            raise ValueError(f'the lookahead teacher needs teacher_lookahead >= 1, '
                             f'got {lookahead}')
        self.model = model_zip(model)
        self.seed = int(seed)
        try:
            self.planner = FleetPolicyPlanner(self.model, lookahead=int(lookahead),
                                              rollouts=int(rollouts), seed=self.seed)
        except PolicyError as exc:
            raise ValueError(f'lookahead teacher: {exc}') from None
        self._at: tuple[int, int] | None = None
        self._last = np.empty(0, dtype=np.int64)

    @property
    def lookahead_overrides(self) -> int:
        """Decisions since :meth:`reset` where the layer changed the tick's own draw."""
        return int(self.planner.lookahead_overrides)

    @property
    def shield_overrides(self) -> int:
        """Decisions since :meth:`reset` where the shield changed the drawn move."""
        return int(self.planner.shield_overrides)

    def reset(self, twin: FleetTwin, seed: int | None = None) -> None:
        """Start the layer afresh on a new twin (episode); ``seed`` its draws."""
        self.planner.seed = self.seed if seed is None else int(seed)
        self.planner.reset(twin)
        self._at = None

    def _started(self) -> bool:
        return self.planner.env is not None

    def rows(self, twin: FleetTwin) -> np.ndarray:
        """Return the rows the layer's network decided the last :meth:`label`'s draw from.

        With a sequential network each robot's row as it saw it at its turn: the
        commitment channel shows the masked draws of the robots before it, as it does for a
        served network, not their moves after the shield and the look-ahead (the labels).
        :func:`collect` trains on these rows for this teacher.
        """
        if self._at != (id(twin), int(twin.tick_count)) or self.planner.rows is None:
            raise ValueError('LookaheadTeacher.rows() before label() of this tick')
        return np.array(self.planner.rows, dtype=np.float32)


TEACHER_COUNTS = {'relabelled_waves': 'replanned', 'changed_labels': 'changed',
                  'relabel_fallbacks': 'fallbacks', 'held_commitments': 'held',
                  'lookahead_overrides': 'lookahead_overrides',
                  'shield_overrides': 'shield_overrides'}
"""Per-episode counts of :class:`CommittedTeacher` and :class:`LookaheadTeacher` in
:func:`collect`'s result and the DAgger log (key → teacher attribute; 0 for a teacher
without it)."""

TEACHERS: dict[str, Any] = {'prioritized': PrioritizedTeacher, 'pibt': PIBTTeacher,
                             'committed': CommittedTeacher, 'lookahead': LookaheadTeacher,
                             'prioritized_orders': PrioritizedOrdersTeacher}
"""DAgger teachers by ``dagger: teacher:`` name (``'prioritized'`` by default)."""


def make_teacher(name: str, dcfg: Mapping[str, Any] | None = None
                 ) -> PrioritizedTeacher | PIBTTeacher | CommittedTeacher | LookaheadTeacher:
    """Return the teacher called ``name``; ``ValueError`` naming the choices otherwise.

    ``dcfg`` (a dagger config) gives the lookahead teacher its network and settings
    (``teacher_model``, else ``init``; ``teacher_lookahead``, ``teacher_rollouts``).
    """
    if name not in TEACHERS:
        raise ValueError(f"teacher must be one of {', '.join(TEACHERS)}, got {name!r}")
    d = {**DAGGER_DEFAULTS, **(dcfg or {})}
    if name == LookaheadTeacher.name:
        return LookaheadTeacher(d['teacher_model'] or d['init'], int(d['teacher_lookahead']),
                                int(d['teacher_rollouts']))
    if name == PrioritizedOrdersTeacher.name:
        orders = d['teacher_orders']
        if isinstance(orders, bool) or not isinstance(orders, int):
            raise ValueError(f'teacher_orders must be a whole number, got {orders!r}')
        return PrioritizedOrdersTeacher(orders=orders)
    return TEACHERS[name]()


def actor_parameters(policy: Any) -> list[Any]:
    """Return the parameters the shipped actor consists of (``policy_net`` + ``action_net``)."""
    return list(policy.mlp_extractor.policy_net.parameters()) \
        + list(policy.action_net.parameters())


def masked_cross_entropy(logits: Any, masks: Any, labels: Any) -> Any:
    """Mean cross-entropy of ``labels`` under ``softmax(logits)`` restricted to ``masks``."""
    import torch

    masked = torch.where(masks, logits, torch.full_like(logits, -1e8))
    return torch.nn.functional.cross_entropy(masked, labels)


def sample_masked(logits: np.ndarray, masks: np.ndarray, rng: np.random.Generator
                  ) -> np.ndarray:
    """Draw one action per row from ``softmax(logits)`` over the legal actions (Gumbel-max)."""
    noise = rng.gumbel(size=logits.shape)
    return np.argmax(np.where(masks, logits + noise, -np.inf), axis=1).astype(np.int64)


def collect(env: FleetParallelEnv,
            teacher: PrioritizedTeacher | PIBTTeacher | CommittedTeacher | LookaheadTeacher,
            policy: Any,
            beta: float,
            rng: np.random.Generator, seed: int, drop_unplanned: bool = False,
            shield: str = 'mask', consistent_rows: bool = False) -> dict[str, Any]:
    """Roll out one episode with the β-mixture; return the labelled free-robot samples.

    ``policy``: an SB3 policy (the learner) or ``None`` (β is then taken as 1). Returns
    ``obs (M, dim)``, ``masks (M, 5)``, ``labels (M,)`` (the teacher's actions) and the
    episode's figures: lists completed, ticks, share of executed teacher actions, how
    often the learner's own draw agreed with the label (``learner_agree``, over the
    free robots) and labels outside the mask (``illegal_labels``: should be 0; dropped).
    ``drop_unplanned``: also leave out the robots the teacher holds no plan for
    (:meth:`PrioritizedTeacher.planned`; counted in ``unplanned``; PIBT never gives
    up). ``shield``
    ``'pibt'``: the mixture's actions reach the twin through the PIBT shield, as in
    stage 2 and at run time (the labels stay the teacher's; a teacher whose moves passed a
    shield already, ``shielded``, drives without a second one). ``consistent_rows``
    (sequential envs): also leave out a robot whose row shows the next cell of a robot
    decided before it (in its window) that did not take the teacher's action: the label
    is the teacher's joint plan, which assumes that robot followed it (counted in
    ``inconsistent``). A teacher with ``rows`` (:class:`LookaheadTeacher`) in a sequential
    env drives alone (β 1) and its rows are the ones its own network saw
    (:meth:`LookaheadTeacher.rows`), not the env's rows showing the labels.
    """
    import torch

    if consistent_rows and not env.sequential:
        raise ValueError('consistent_rows needs a sequential env (rows see earlier decisions)')
    per_wave = bool(getattr(teacher, 'per_wave', False))
    if per_wave and not env.sequential:
        raise ValueError(f'the {teacher.name} teacher needs a sequential env (it labels each '
                         'wave given the moves decided before it)')
    obs_d, infos = env.reset(seed=seed)
    teacher.reset(env.twin, seed=seed)
    guard = None
    shielded = bool(getattr(teacher, 'shielded', False))   # its labels passed a shield already
    if shield == 'pibt':
        guard = PIBTPlanner(seed=seed)
        guard.reset(env.twin)
    agents = env.possible_agents
    xs, ms, ys = [], [], []
    agree = free_total = teacher_acts = illegal = unplanned = inconsistent = 0
    while env.agents:
        twin = env.twin
        obs = np.stack([obs_d[a] for a in agents])
        masks = np.stack([infos[a]['action_mask'] for a in agents]).astype(bool)
        label = teacher.label(twin)
        free = ~twin.frozen()
        act = label.copy()
        if env.sequential and hasattr(teacher, 'rows'):
            # the rows the teacher's network saw (the lookahead teacher drives: beta 1)
            if policy is not None and beta < 1:
                raise ValueError(f'the {teacher.name} teacher in a sequential env needs beta 1 '
                                 '(its rows show its own draws)')
            obs = teacher.rows(twin)
            if obs.shape != (env.n, env.observation_space(agents[0]).shape[0]):
                raise ValueError(f'the {teacher.name} teacher observes {obs.shape[1]} numbers, '
                                 f'the env {env.observation_space(agents[0]).shape[0]}')
        elif env.sequential:
            # robots decide in priority order; each row is what its robot saw at its turn
            # (the commitment channel holds the mixture's actions of the robots before it)
            learner = policy is not None and beta < 1
            use_teacher = rng.random(env.n) < beta if learner else np.ones(env.n, dtype=bool)
            mine = np.full(env.n, WAIT, dtype=np.int64)
            chosen = np.full(env.n, WAIT, dtype=np.int64)
            decided = np.zeros(env.n, dtype=bool)

            def choose(robots: np.ndarray, rows: np.ndarray, learner: bool = learner,
                       mine: np.ndarray = mine, masks: np.ndarray = masks,
                       use: np.ndarray = use_teacher, label: np.ndarray = label,
                       chosen: np.ndarray = chosen, decided: np.ndarray = decided
                       ) -> np.ndarray:
                if per_wave:   # the teacher's answer given the moves decided so far
                    label[robots] = teacher.relabel(env.twin, robots, chosen, decided,
                                                    env.next_cells(chosen))
                if learner:
                    with torch.no_grad():
                        lg = actor_logits(policy, torch.as_tensor(rows)).numpy()
                    mine[robots] = sample_masked(lg.astype(np.float64), masks[robots], rng)
                out = np.where(use[robots], label[robots], mine[robots])
                chosen[robots] = out
                decided[robots] = True
                return out

            act = decide_in_waves(env, obs, choose)
            if learner:
                agree += int((free & (mine == label)).sum())
        elif policy is not None and beta < 1:
            with torch.no_grad():
                lg = actor_logits(policy, torch.as_tensor(obs)).numpy().astype(np.float64)
            mine = sample_masked(lg, masks, rng)
            use_teacher = rng.random(env.n) < beta
            act = np.where(use_teacher, label, mine)
            agree += int((free & (mine == label)).sum())
        teacher_acts += int((free & (act == label)).sum())
        legal = masks[np.arange(env.n), label]
        keep = free & legal
        illegal += int((free & ~legal).sum())
        if consistent_rows:
            bad = free & _saw_a_deviation(env, act, label, free)
            inconsistent += int(bad.sum())
            keep &= ~bad
        if drop_unplanned:
            gap = free & ~teacher.planned(twin)
            unplanned += int(gap.sum())
            keep &= ~gap
        free_total += int(free.sum())
        xs.append(obs[keep])
        ms.append(masks[keep])
        ys.append(label[keep])
        if guard is not None and not (shielded and (policy is None or beta >= 1)):
            act = guard.plan(twin, first=act)   # (a shielded teacher's own moves need none)
        obs_d, _, _, _, infos = env.step(dict(zip(agents, act.tolist())))
    twin = env.twin
    return {'obs': np.concatenate(xs), 'masks': np.concatenate(ms), 'labels': np.concatenate(ys),
            'lists': int(sum(len(c.task_ids) for c in twin.completed)),
            'ticks': int(twin.tick_count), 'robots': env.n,
            'teacher_share': teacher_acts / max(free_total, 1),
            'learner_agree': (agree / free_total if policy is not None and beta < 1
                              and free_total else None),
            'illegal_labels': illegal, 'unplanned': unplanned, 'inconsistent': inconsistent,
            # the committed teacher's counts (0 for the others): waves relabelled, labels
            # changed from the joint plan's, failed replans (joint labels kept), held cells
            **{k: int(getattr(teacher, a, 0)) for k, a in TEACHER_COUNTS.items()},
            'collisions': int(twin.collisions.sum())}


def _saw_a_deviation(env: FleetParallelEnv, act: np.ndarray, label: np.ndarray,
                     free: np.ndarray) -> np.ndarray:
    """Return, per robot, whether it saw a robot decided before it leave the teacher's plan.

    Robot ``j`` was seen by robot ``i`` when it decided in an earlier wave
    (:meth:`~darkstore_sim.fleet_env.FleetParallelEnv.decision_waves`, the order
    :func:`~darkstore_sim.fleet_env.decide_in_waves` used) and its next cell lies in ``i``'s
    window; it left the plan when it was free to move and its action is not its label.
    """
    twin = env.twin
    wave = np.zeros(env.n, dtype=np.int64)
    for w, robots in enumerate(env.decision_waves()):
        wave[robots] = w
    nxt = np.where(free, env.next_cells(act), twin.pos)
    ri, ci = np.divmod(twin.pos, env.store.cols)
    rj, cj = np.divmod(nxt, env.store.cols)
    in_view = np.maximum(np.abs(ri[:, None] - rj[None, :]),
                         np.abs(ci[:, None] - cj[None, :])) <= env.r
    seen = in_view & (wave[None, :] < wave[:, None])
    off = free & (act != label)
    return (seen & off[None, :]).any(axis=1)


def train_bc(policy: Any, optimizer: Any, obs: np.ndarray, masks: np.ndarray,
             labels: np.ndarray, epochs: int, batch: int, rng: np.random.Generator
             ) -> list[float]:
    """Train the actor by masked cross-entropy on the dataset; return the mean loss per epoch."""
    import torch

    policy.set_training_mode(True)
    x = torch.as_tensor(obs, dtype=torch.float32)
    m = torch.as_tensor(masks, dtype=torch.bool)
    y = torch.as_tensor(labels, dtype=torch.int64)
    params = actor_parameters(policy)
    losses = []
    for _ in range(int(epochs)):
        perm = torch.as_tensor(rng.permutation(len(y)))
        total = 0.0
        for k in range(0, len(y), int(batch)):
            idx = perm[k:k + int(batch)]
            loss = masked_cross_entropy(actor_logits(policy, x[idx]), m[idx], y[idx])
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(params, 1.0)
            optimizer.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(y))
    policy.set_training_mode(False)
    return losses


def agreement(policy: Any, obs: np.ndarray, masks: np.ndarray, labels: np.ndarray) -> float:
    """Return the share of samples where the policy's most likely legal action is the label."""
    import torch

    with torch.no_grad():
        lg = actor_logits(policy, torch.as_tensor(obs, dtype=torch.float32)).numpy()
    return float(np.mean(np.argmax(np.where(masks, lg, -np.inf), axis=1) == labels))


def make_model(cfg: Mapping[str, Any], seed: int, venv: Any) -> Any:
    """Return the MaskablePPO model of the fleet config (its actor is what BC trains)."""
    from sb3_contrib import MaskablePPO
    import torch.nn as nn

    from training.fleet_rl import SequentialMaskablePPO

    acts = {'relu': nn.ReLU, 'tanh': nn.Tanh}
    if cfg['activation_fn'] not in acts:
        raise ValueError(f'activation_fn must be one of {sorted(acts)}')
    algo = SequentialMaskablePPO if cfg.get('sequential') else MaskablePPO
    return algo('MlpPolicy', venv, seed=seed, device='cpu', verbose=0,
                       policy_kwargs={'net_arch': list(cfg['net_arch']),
                                      'activation_fn': acts[cfg['activation_fn']]},
                       **{k: cfg[k] for k in PPO_KEYS if k in cfg})


def fresh_vec_env(cfg: Mapping[str, Any], seed: int) -> FleetVecEnv:
    """Return stage 2's PPO VecEnv: fleet_train's, fresh lists every episode, local critic."""
    return make_vec_env({**cfg, 'critic': 'local'}, seed + 7919)


def dagger(model: Any, cfg: Mapping[str, Any], dcfg: Mapping[str, Any], seed: int,
           log: Any = None, save: Callable[[list[dict[str, Any]]], None] | None = None
           ) -> dict[str, Any]:
    """Stage 1 on ``model.policy``; return the dataset size and one log row per iteration.

    ``save(rows)``, with ``checkpoint_iterations`` K > 0, is called after every K-th
    iteration with the log rows so far (a checkpoint run folder of the weights then).
    """
    import torch

    rng = np.random.default_rng(seed)
    pool = store_pool(cfg['stores'])
    policy = model.policy
    optimizer = torch.optim.Adam(actor_parameters(policy), lr=float(dcfg['bc_lr']))
    data: dict[str, list[np.ndarray]] = {'obs': [], 'masks': [], 'labels': []}
    rows = []
    teacher = make_teacher(str(dcfg['teacher']), dcfg)
    every = int(dcfg.get('checkpoint_iterations', 0))
    for it, beta in enumerate(beta_schedule(dcfg)):
        t0 = time.perf_counter()
        eps = []
        for n in cfg['fleets']:
            for _ in range(int(dcfg['episodes'])):
                store, slots = pool[int(rng.integers(len(pool)))]
                env = episode_env(cfg, store, slots, int(n), rng)
                eps.append(collect(env, teacher, policy, beta, rng, int(rng.integers(2**31)),
                                   bool(dcfg['drop_unplanned']), str(cfg['shield']),
                                   bool(dcfg['consistent_rows'])))
        new = {k: np.concatenate([e[k] for e in eps]) for k in data}
        held = agreement(policy, new['obs'], new['masks'], new['labels'])
        for k in data:
            data[k].append(new[k])
        allx = {k: np.concatenate(v) for k, v in data.items()}
        losses = train_bc(policy, optimizer, allx['obs'], allx['masks'], allx['labels'],
                          int(dcfg['epochs']), int(dcfg['bc_batch']), rng)
        per_n: dict[int, list[float]] = {}
        for e in eps:
            per_n.setdefault(e['robots'], []).append(1000 * e['lists'] / e['ticks'])
        row = {'iteration': it, 'beta': beta, 'samples': int(len(allx['labels'])),
               'new_samples': int(len(new['labels'])),
               'bc_loss_first': losses[0], 'bc_loss_last': losses[-1],
               'agree_before_training_on_new': held,
               'agree_after': agreement(policy, new['obs'], new['masks'], new['labels']),
               'learner_draw_agree': (float(np.mean([e['learner_agree'] for e in eps]))
                                      if beta < 1 else None),
               'rollout_lists_per_1000_ticks': {str(k): float(np.mean(v))
                                                for k, v in per_n.items()},
               'illegal_labels': int(sum(e['illegal_labels'] for e in eps)),
               'unplanned': int(sum(e['unplanned'] for e in eps)),
               'inconsistent': int(sum(e['inconsistent'] for e in eps)),
               **{k: int(sum(e[k] for e in eps)) for k in TEACHER_COUNTS},
               'collisions': int(sum(e['collisions'] for e in eps)),
               'wall_s': time.perf_counter() - t0}
        rows.append(row)
        if log is not None:
            print(json.dumps(row), file=log, flush=True)
        if save is not None and every and (it + 1) % every == 0:
            save(rows)
    return {'samples': rows[-1]['samples'] if rows else 0, 'iterations': rows}


def _checkpoint_callback(every: int, start: int,
                         save: Callable[[Any, int, float], None]) -> Any:
    """Return an SB3 callback calling ``save(model, ppo_steps, ppo_wall_s)`` at checkpoints.

    It calls at the first rollout start past each multiple of ``every`` PPO steps
    (``ppo_steps = num_timesteps - start``; ``ppo_wall_s``: seconds since PPO began). The
    weights at a rollout start are those after the last update, as a run saved at that
    step count has.
    """
    from stable_baselines3.common.callbacks import BaseCallback

    class _Saver(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.next = every
            self.t0 = time.perf_counter()

        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def _on_rollout_start(self) -> None:
            done = int(self.model.num_timesteps) - start
            if done >= self.next:
                save(self.model, done, time.perf_counter() - self.t0)
                while self.next <= done:
                    self.next += every

        def _on_step(self) -> bool:
            return True
    return _Saver()


def finetune(model: Any, steps: int, dcfg: Mapping[str, Any], log: Any = None,
             save: Callable[[Any, int, float], None] | None = None) -> dict[str, Any]:
    """Stage 2: PPO with the actor frozen for ``value_warmup`` steps, then ``steps`` of all.

    ``save(model, ppo_steps, ppo_wall_s)``, when given with ``checkpoint_every`` > 0, is
    called at the checkpoints (:func:`_checkpoint_callback`) and once more at the end.
    """
    out: dict[str, Any] = {'value_warmup': 0, 'ppo_timesteps': 0}
    params = actor_parameters(model.policy)
    warm, steps = int(dcfg['value_warmup']), int(steps)
    if warm:
        for p in params:
            p.requires_grad_(False)
        t0 = time.perf_counter()
        model.learn(total_timesteps=warm)
        for p in params:
            p.requires_grad_(True)
        out.update(value_warmup=int(model.num_timesteps), warmup_wall_s=time.perf_counter() - t0)
    if dcfg.get('lr_decay', 'constant') == 'linear' and steps:
        model.lr_schedule = linear_decay(float(model.learning_rate), model.num_timesteps, steps)
    every = int(dcfg.get('checkpoint_every', 0))
    callback = (_checkpoint_callback(every, int(model.num_timesteps), save)
                if save is not None and every > 0 else None)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps, reset_num_timesteps=not warm, callback=callback)
    out.update(ppo_timesteps=int(model.num_timesteps) - out['value_warmup'],
               ppo_wall_s=time.perf_counter() - t0)
    if callback is not None:
        save(model, out['ppo_timesteps'], out['ppo_wall_s'])
    if log is not None:
        print(json.dumps(out), file=log, flush=True)
    return out


def load_init(model: Any, path: str | Path) -> None:
    """Load a run's weights (its ``model.zip``'s ``policy.pth``, no unpickling) into ``model``.

    ``ValueError`` when they do not fit the config's network (another ``net_arch``,
    window or observation).
    """
    from darkstore_picker.checkpoint import CheckpointError, read_state_dict

    try:
        state = read_state_dict(model_zip(path))
    except CheckpointError as exc:
        raise ValueError(f'init: {exc}') from None
    try:
        model.policy.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise ValueError(f"init {path}: its weights do not fit the config's network: "
                         f'{str(exc).splitlines()[0][:300]}') from None


def train(cfg: Mapping[str, Any], dcfg: Mapping[str, Any], seed: int, out_root: Path) -> Path:
    """Train one seed (DAgger, then PPO when asked); return the run folder."""
    from stable_baselines3.common.vec_env import VecMonitor
    import torch

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    run = out_root / f'{cfg["name"]}_{seed}'
    run.mkdir(parents=True, exist_ok=True)
    full = {ENV_NAME: dict(cfg, seed=seed, dagger=dict(dcfg))}
    (run / 'config.yaml').write_text(yaml.safe_dump(full))
    venv = VecMonitor(fresh_vec_env(cfg, seed), filename=str(run / 'monitor.csv'))
    model = make_model(cfg, seed, venv)
    if dcfg['init']:
        load_init(model, dcfg['init'])
    teacher = str(dcfg['teacher'])
    if teacher == LookaheadTeacher.name:
        teacher += (f" {dcfg['teacher_lookahead']}x{dcfg['teacher_rollouts']} over "
                    f"{network_name(dcfg['teacher_model'] or dcfg['init'])}")
    if int(dcfg['iterations']):
        method = f'DAgger from {teacher}'
    else:
        method = 'PPO alone (no DAgger: the control)'
    if dcfg['init']:
        method += f", starting from {network_name(dcfg['init'])}"
    card = {'seed': seed, 'teacher': f'{teacher} (training only)',
            'agents_per_step': venv.num_envs,
            'obs_size': int(venv.unwrapped.actor_obs_size),
            'config': copy.deepcopy(full),
            'command': 'python -m training.fleet_imitation ' + ' '.join(sys.argv[1:])}
    if dcfg['init']:
        # the lineage: what the starting weights were trained with (its PPO steps among them)
        init_card = json.loads(model_zip(dcfg['init']).with_suffix('.json').read_text())
        card['init'] = str(dcfg['init'])
        card['init_of'] = {k: init_card[k] for k in ('method', 'timesteps', 'finetune', 'seed',
                                                     'checkpoint_of', 'sha256')
                           if k in init_card}

    def write(folder: Path, stage1: Mapping[str, Any], bc_wall: float,
              stage2: dict[str, Any] | None, wall: float) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        model.save(str(folder / 'model.zip'))
        more = {'method': method + (', then PPO' if stage2 and int(dcfg['iterations']) else ''),
                'timesteps': int(model.num_timesteps), 'train_wall_s': wall,
                'dagger_wall_s': bc_wall, 'dagger_samples': stage1['samples'],
                'dagger_iteration': len(stage1['iterations']),
                'dagger_iterations': stage1['iterations'], 'finetune': stage2}
        if folder != run:
            more['checkpoint_of'] = f'runs/{run.name}'
        write_model_card(folder / 'model.zip', 'maskable_ppo', 'fleet', int(cfg['max_items']),
                         'fleet', **card, **more)

    def save_iteration(rows: list[dict[str, Any]]) -> None:
        wall = time.perf_counter() - t0
        write(run / 'checkpoints' / f'{run.name}_d{len(rows)}',
              {'samples': rows[-1]['samples'], 'iterations': list(rows)}, wall, None, wall)

    t0 = time.perf_counter()
    with (run / 'dagger_log.jsonl').open('w') as log:
        stage1 = dagger(model, cfg, dcfg, seed, log, save_iteration)
        bc_wall = time.perf_counter() - t0

        def save(m: Any, ppo_steps: int, ppo_wall_s: float) -> None:
            write(run / 'checkpoints' / f'{run.name}_p{ppo_steps}', stage1, bc_wall,
                  {'value_warmup': int(m.num_timesteps) - int(ppo_steps),
                   'ppo_timesteps': int(ppo_steps), 'ppo_wall_s': ppo_wall_s},
                  time.perf_counter() - t0)

        steps = int(cfg['n_timesteps'])
        stage2 = finetune(model, steps, dcfg, log, save) if steps else None
    write(run, stage1, bc_wall, stage2, time.perf_counter() - t0)
    shown = json.loads((run / 'model.json').read_text())
    print(json.dumps({k: v for k, v in shown.items()
                      if k not in ('config', 'dagger_iterations')}), flush=True)
    return run


def main(argv: list[str] | None = None) -> int:
    """Parse the command line and train."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--config', type=Path,
                   default=ROOT / 'training/configs/mappo_fleet_dagger.yaml')
    p.add_argument('--seed', type=int, default=None)
    p.add_argument('--out', type=Path, default=ROOT / 'runs')
    p.add_argument('--timesteps', type=int, default=None,
                   help='override n_timesteps: PPO agent-steps of stage 2 (0: DAgger only)')
    p.add_argument('--name', default=None, help='override the run folder stem')
    p.add_argument('--init', default=None,
                   help="override dagger init: a run folder (or model.zip) to start from; "
                        "the lookahead teacher's base network too unless teacher_model is set")
    args = p.parse_args(argv)
    raw = yaml.safe_load(args.config.read_text())
    if args.init is not None:
        if not isinstance(raw, dict) or not isinstance(raw.get(ENV_NAME), dict):
            p.error(f'{args.config}: a fleet config has one top-level key {ENV_NAME!r}')
        raw[ENV_NAME]['dagger'] = {**(raw[ENV_NAME].get('dagger') or {}), 'init': args.init}
    try:
        cfg, dcfg = load_dagger_config(raw)
    except ValueError as exc:
        p.error(f'{args.config}: {exc}')
    if args.timesteps is not None:
        if args.timesteps < 0:
            p.error('--timesteps must be >= 0')
        cfg['n_timesteps'] = args.timesteps
    if args.name:
        cfg['name'] = args.name
    train(cfg, dcfg, cfg['seed'] if args.seed is None else args.seed, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
