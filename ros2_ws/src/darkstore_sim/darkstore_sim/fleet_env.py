# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A PettingZoo ``ParallelEnv`` over the fleet twin: one agent per robot.

Multi-agent RL code expects PettingZoo; this is the fleet twin
(:class:`~darkstore_sim.fleet.FleetTwin`) behind that API, with the same conflict
rule, dwell and drop-off as the sim node and the planners. N = 1 is the same twin.

Agents
    ``robot_0`` … ``robot_{N-1}``; all act every tick; nobody leaves before the
    episode ends (truncation after ``max_ticks``; no terminal state: pick-lists
    keep coming).
Actions
    ``Discrete(5)``: :class:`~darkstore_sim.store.Direction` (UP, RIGHT, DOWN, LEFT,
    WAIT). WAIT on the goal cell picks (or drops off). ``infos[agent]['action_mask']``
    marks legal actions: moves off the grid or into a shelf are illegal (they would
    be collisions), and a robot that is picking or dropping may only WAIT. A move
    into another robot's cell is legal: the twin refuses it as a blocked wait.
Observations
    ``Box`` float32 per agent, built for all robots at once in numpy. Scalars
    (:data:`N_SCALARS`): own cell (row/rows, col/cols); goal offset (drow/rows,
    dcol/cols) and a has-goal flag; phase flags (picking items, bound for the
    station) and a dwelling flag; per move direction the change of walking
    distance to the goal (-1, 0, +1; 0 when illegal or without a goal); whether
    the last move was refused; the goal's age (ticks since it was set, capped
    at :data:`AGE_CAP`, scaled to 0..1: a PIBT-style priority); per move direction
    whether the robot there wants to come into this robot's cell. Then a
    ``(2r+1)²`` window around the robot in the :data:`CHANNELS`: wall or shelf,
    another robot, one that cannot move (picking, dropping, paused), one of
    higher priority (older goal, ties by lower index), how many other robots
    want to enter the cell (0, ½, 1 for two or more), a human. "Wants" is map
    knowledge: the moves that shorten a robot's walking distance to its goal;
    robots broadcast their cell, goal age and goal, no planner's answer. With
    ``intent`` = K > 0, one more window channel after those (:data:`INTENT_CHANNEL`):
    each other robot with a goal that is not dwelling or paused follows its
    shortest path to the goal (the store graph's ``next_hop`` from its cell, the
    same map knowledge) for at most K steps; the cell it enters at step t (1..K)
    gets ``1 - (t - 1) / K`` (1 for the next step, 1/K for the K-th), a window cell
    the highest value over the other robots, 0 if no path enters it. The robot's
    own path is left out; a robot without a goal, or dwelling, adds nothing (its
    cell is in the robot channels already); a path stops at the goal. With
    ``sight`` > 0, last, per move direction (:data:`SIGHT_FEATURES` each): along
    the straight line of free cells that way (an aisle), up to ``sight`` cells,
    the first robot's closeness (1/distance; 0 for none), whether it wants to
    come this way (towards this robot) and whether it has priority over this one.
    With ``dwell_wants``, a robot that is picking or dropping (it may only WAIT)
    "wants" the moves that shorten its way to the stop after this one (its next
    pick face, or its station after the last pick) instead of none: what the
    "wants" channels and the line of sight show of it, so that a robot deep in an
    aisle shows which way it will leave before it moves (its broadcast task, map
    knowledge). Its own scalars are unchanged.
    With ``sequential``, one more window channel after those (:data:`COMMIT_CHANNEL`):
    robots decide one after another in priority order (:meth:`FleetParallelEnv.decision_waves`),
    and each sees the cells that the robots decided before it will stand on next tick
    (the cell its chosen move leads to, its own cell for a wait; a robot that cannot move
    is decided first, on its own cell). ``reset`` and ``step`` return the channel empty
    (nobody has decided); a decision loop fills it (:meth:`FleetParallelEnv.fill_commitments`,
    :func:`decide_in_waves`). What a robot sees is the moves its neighbours broadcast
    before it chose, no planner's answer.
Rewards
    +1 per item picked and +1 per pick-list dropped off, -0.01 per tick; each robot
    gets its own.
Pick-lists
    An idle robot gets a new pick-list at once: ``n_items`` slots drawn from
    ``self.np_random`` (or from ``pick_lists`` when given, in order, cycling).
"""

from __future__ import annotations

from typing import Callable, Sequence

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv

from darkstore_sim.compiled import njit_cached
from darkstore_sim.fleet import FleetTwin, WAIT
from darkstore_sim.fleet_planners import graph_of
from darkstore_sim.store import Store

#: per-robot scalars before the window channels (see the module docstring)
N_SCALARS = 18
#: where the scalars hold, per move direction (UP, RIGHT, DOWN, LEFT), the change of walking
#: distance to the goal (-1, 0, +1): the one-line rule's input
DISTANCE_CHANGE = slice(8, 12)
#: the window's channels, in order
CHANNELS = ('wall or shelf', 'robot', 'robot that cannot move', 'robot of higher priority',
            'cell another robot wants to enter', 'human')
#: ticks after which a goal's age (the priority) stops growing in the observation
AGE_CAP = 50
OPPOSITE = np.array([2, 3, 0, 1], dtype=np.int64)   # DOWN, LEFT, UP, RIGHT
_PICK_AND_STATION = np.array([1, 2])                 # the phases shown as flags 5 and 6
_DC0 = DISTANCE_CHANGE.start
#: the window channel added after :data:`CHANNELS` with ``intent`` = K > 0
INTENT_CHANNEL = "cell another robot's shortest path enters within K steps (1 - (t-1)/K at step t)"
#: the window channel added after the others with ``sequential``
COMMIT_CHANNEL = 'cell a robot decided before this one will stand on next tick'
#: per move direction with ``sight`` > 0: closeness, coming this way, has priority
SIGHT_FEATURES = ('closeness of the first robot in line', 'it wants to come this way',
                  'it has priority')


def fleet_observation_size(window: int, sight: int = 0, intent: int = 0,
                           sequential: bool = False) -> int:
    """Return the length of one robot's observation for a view of radius ``window``.

    :data:`N_SCALARS` plus one ``(2r+1)²`` window per channel (:data:`CHANNELS`, and
    :data:`INTENT_CHANNEL` with ``intent`` > 0 steps, :data:`COMMIT_CHANNEL` with
    ``sequential``), plus ``4 × len(SIGHT_FEATURES)``
    with a line of sight (``sight`` > 0 cells); it does not depend on the store or
    the number of robots.
    """
    if int(window) < 0 or int(sight) < 0 or int(intent) < 0:
        raise ValueError(f'window, sight and intent must be >= 0, got {window}, {sight}, '
                         f'{intent}')
    channels = len(CHANNELS) + (1 if int(intent) else 0) + (1 if sequential else 0)
    return (N_SCALARS + channels * (2 * int(window) + 1) ** 2
            + (4 * len(SIGHT_FEATURES) if int(sight) else 0))


def priority_key(twin: FleetTwin) -> np.ndarray:
    """Return each robot's PIBT-style goal-age priority (higher goes first).

    The longer a robot has had its current goal, the higher; a robot without a
    goal is lowest; ties go to the lower index. (PIBT itself resets the age at
    the goal and breaks ties at random; this key is what the policy observes.)
    """
    out = np.empty(twin.n, dtype=np.int64)
    _priority_fill(twin.goal, twin.tick_count, twin.goal_since, out)
    return out


@njit_cached
def _priority(has: bool, age: int, i: int, n: int) -> int:  # pragma: no cover (compiled)
    """Return robot ``i``'s key of :func:`priority_key` (``n`` robots).

    Its goal age (-1 without a goal) times ``n + 1``, plus ``n - i``: the lower index
    first among equals.
    """
    return (age if has else -1) * (n + 1) + (n - i)


@njit_cached
def _priority_fill(goal, tick_count, goal_since, out):  # pragma: no cover (compiled)
    """Write :func:`priority_key` of every robot into ``out``."""
    n = goal.shape[0]
    for i in range(n):
        out[i] = _priority(goal[i] >= 0, tick_count - goal_since[i], i, n)


@njit_cached
def _observe_core(pos, goal, dwell, paused, tick_count, goal_since, phase, last_blocked, occ,
                  nxt, humans, rc, widx, delta, nb, win, wall_win, pad_of, step_in_window,
                  mask_of, robot_at, want_map, obs, masks, wants,
                  key):  # pragma: no cover (compiled)
    """Fill ``obs[:, :N_SCALARS + 6k]``, ``masks``, ``wants`` and ``key`` (module docstring).

    The scalars, the :data:`CHANNELS` windows and the action masks of every robot,
    as numpy would compute them value for value (``runs/s17/obs_golden.py`` hashes
    them). ``nxt``: per robot the stop after the one it dwells at (``-1``: none, or
    no ``dwell_wants``); ``humans``: their flat cells. ``robot_at`` (-1) and
    ``want_map`` (0) are scratch maps over the padded grid, left as found.
    """
    n = pos.shape[0]
    k = win.shape[1]
    centre = k // 2
    c0 = N_SCALARS
    for i in range(n):
        p = pos[i]
        has = goal[i] >= 0
        g = goal[i] if has else p
        frozen = dwell[i] > 0 or paused[i]
        age = tick_count - goal_since[i]
        key[i] = _priority(has, age, i, n)
        obs[i, 0] = rc[p, 0]
        obs[i, 1] = rc[p, 1]
        obs[i, 2] = rc[g, 0] - rc[p, 0]
        obs[i, 3] = rc[g, 1] - rc[p, 1]
        obs[i, 4] = 1.0 if has else 0.0
        obs[i, 5] = 1.0 if phase[i] == _PICK_AND_STATION[0] else 0.0
        obs[i, 6] = 1.0 if phase[i] == _PICK_AND_STATION[1] else 0.0
        obs[i, 7] = 1.0 if frozen else 0.0
        hf = np.float32(1.0) if has else np.float32(0.0)
        for d in range(4):
            v = delta[widx[p], widx[g], d] * hf                   # -0.0 as numpy gives it
            obs[i, _DC0 + d] = v
            wants[i, d] = v < 0 and not frozen
        if nxt[i] >= 0:
            for d in range(4):
                wants[i, d] = delta[widx[p], widx[nxt[i]], d] < 0
        obs[i, 12] = 1.0 if last_blocked[i] else 0.0
        a = age if has else 0
        obs[i, 13] = min(a, AGE_CAP) / AGE_CAP
        for d in range(4):
            obs[i, 14 + d] = 0.0
        for c in range(k):
            obs[i, c0 + c] = wall_win[p, c]
        for m in range(5):
            masks[i, m] = 0 if frozen and m < 4 else mask_of[p, m]
    for i in range(n):
        robot_at[pad_of[pos[i]]] = i
    for i in range(n):                     # the robot there wants to come into my cell
        for d in range(4):
            if wants[i, d]:
                t = nb[pos[i], d]
                want_map[pad_of[t]] += 1
                j = occ[t]
                if j >= 0:
                    obs[j, 14 + OPPOSITE[d]] = 1.0
    for i in range(n):
        for c in range(k):
            cell = win[pos[i], c]
            j = robot_at[cell] if c != centre else -1              # not oneself
            some = j >= 0
            obs[i, c0 + k + c] = 1.0 if some else 0.0
            obs[i, c0 + 2 * k + c] = 1.0 if some and (dwell[j] > 0 or paused[j]) else 0.0
            obs[i, c0 + 3 * k + c] = 1.0 if some and key[j] > key[i] else 0.0
            w = want_map[cell]
            obs[i, c0 + 5 * k + c] = 0.0
            if k > 1:                                              # own wishes out
                for d in range(4):
                    if wants[i, d] and step_in_window[d] == c:
                        w -= 1
            obs[i, c0 + 4 * k + c] = min(w, 2) / 2.0
    for h in range(humans.shape[0]):
        hc = pad_of[humans[h]]
        for i in range(n):
            for c in range(k):
                if win[pos[i], c] == hc:
                    obs[i, c0 + 5 * k + c] = 1.0
    for i in range(n):
        robot_at[pad_of[pos[i]]] = -1
        for d in range(4):
            if wants[i, d]:
                want_map[pad_of[nb[pos[i], d]]] = 0


class FleetParallelEnv(ParallelEnv):
    """The fleet twin as a PettingZoo parallel environment (see the module docstring).

    Args:
        store: the geometry (``Store.standard()`` by default).
        n_robots: agents.
        n_items: items per generated pick-list.
        max_ticks: ticks per episode (truncation).
        window: radius ``r`` of the local view.
        humans: human pickers sharing the floor.
        pick_lists: optional pick-lists (slot indices) served in order, cycling.
        pick_ticks, drop_ticks: as :class:`FleetTwin`.
        sight: cells of the line of sight per move direction (0: none; see the
            module docstring).
        intent: steps K of the other robots' shortest paths shown in the intent
            channel (0: no such channel; see the module docstring).
        dwell_wants: a robot that is picking or dropping "wants" the moves towards
            the stop after this one (see the module docstring), not none.
        sequential: robots decide in priority order and see the next cells of those
            decided before them (the :data:`COMMIT_CHANNEL`; see the module docstring).
    """

    metadata = {'name': 'darkstore_fleet_v0', 'render_modes': ['ansi'], 'is_parallelizable': True}

    def __init__(self, store: Store | None = None, n_robots: int = 4, n_items: int = 3,
                 max_ticks: int = 500, window: int = 2, humans: int = 0,
                 pick_lists: Sequence[Sequence[int]] | None = None, pick_ticks: int = 1,
                 drop_ticks: int = 1, render_mode: str | None = None, sight: int = 0,
                 intent: int = 0, dwell_wants: bool = False, sequential: bool = False) -> None:
        self.store = store or Store.standard()
        if render_mode not in (None, 'ansi'):
            raise ValueError(f'render_mode must be None or "ansi", got {render_mode!r}')
        if int(n_items) < 1 or int(n_items) > len(self.store.slots):
            raise ValueError(f'n_items must be in 1..{len(self.store.slots)}, got {n_items}')
        if int(max_ticks) < 1 or int(window) < 0 or int(sight) < 0 or int(intent) < 0:
            raise ValueError('max_ticks must be >= 1, window, sight and intent >= 0')
        self.sight = int(sight)
        self.intent = int(intent)
        self.dwell_wants = bool(dwell_wants)
        self.sequential = bool(sequential)
        self.render_mode = render_mode
        self.n = int(n_robots)
        self.n_items, self.max_ticks, self.r = int(n_items), int(max_ticks), int(window)
        self.humans, self.pick_ticks, self.drop_ticks = int(humans), pick_ticks, drop_ticks
        self.pick_lists = [list(p) for p in pick_lists] if pick_lists else None
        # validates the robot count (and everything else) once, up front
        twin = self._make_twin(0)
        self.possible_agents = [f'robot_{k}' for k in range(self.n)]
        self.agents: list[str] = []
        self._tables()
        # compiles the observation kernel (or loads it from numba's cache) here, once per
        # process, not inside a first step or a node's first tick; reset() replaces the twin
        self.twin = twin
        self._observe()
        priority_key(twin)
        self._obs_space = gymnasium.spaces.Box(-1.0, 1.0, (self._obs_dim,), np.float32)
        self._act_space = gymnasium.spaces.Discrete(5)

    def _tables(self) -> None:
        """Per-cell features computed once, so an observation is a few lookups."""
        store = self.store
        rows, cols, r = store.rows, store.cols, self.r
        size = rows * cols
        g = graph_of(store)
        self._widx = g.widx
        self._next_hop = g.next_hop
        nb = np.full((size, 4), -1, dtype=np.int64)
        for f, lst in g.nbrs.items():
            for c, d in lst:
                nb[f, d] = c
        legal = nb >= 0
        # delta[cell, goal, d]: change of walking distance to goal after move d (0 if illegal)
        w = len(store.walkable_cells)
        cells = np.array([rr * cols + cc for rr, cc in store.walkable_cells], dtype=np.int64)
        nbw = np.where(legal[cells], g.widx[np.where(legal[cells], nb[cells], cells[:, None])],
                       np.arange(w)[:, None])                             # (w, 4)
        dist = g.dist.astype(np.int16)
        delta = np.sign(dist[nbw].transpose(0, 2, 1) - dist[:, :, None]).astype(np.float32)
        delta *= legal[cells][:, None, :]
        self._delta = delta                                              # (w, w, 4)
        rc = np.stack(np.divmod(np.arange(size), cols), axis=1).astype(np.float32)
        self._rc = rc / np.array([rows, cols], dtype=np.float32)
        pad_cols = cols + 2 * r
        self._pad_size = (rows + 2 * r) * pad_cols
        self._pad_of = ((np.arange(size) // cols + r) * pad_cols + np.arange(size) % cols + r)
        dr, dc = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1), indexing='ij')
        offsets = (dr * pad_cols + dc).ravel()
        self._win = self._pad_of[:, None] + offsets[None, :]                # (size, k)
        wall = np.ones(self._pad_size, dtype=np.float32)
        wall[self._pad_of] = (~store.walkable.ravel()).astype(np.float32)
        self._wall_win = wall[self._win]                                   # (size, k)
        self._k = offsets.size
        self._nb = nb
        # the action mask of a robot that can move, per cell (WAIT always legal)
        self._mask_of = np.ones((size, 5), dtype=np.int8)
        self._mask_of[:, :4] = legal
        # which robot stands on each padded cell (-1: none), kept all -1 between calls
        self._robot_at = np.full(self._pad_size, -1, dtype=np.int64)
        # scratch of _observe_core: targets wanted per padded cell (all 0 between calls),
        # each robot's wanted moves and priority key (read by the line of sight)
        self._want_map = np.zeros(self._pad_size, dtype=np.int64)
        self._wants = np.zeros((self.n, 4), dtype=bool)
        self._key = np.zeros(self.n, dtype=np.int64)
        self._no_next = np.full(self.n, -1, dtype=np.int64)
        self._no_humans = np.zeros(0, dtype=np.int64)
        side = 2 * r + 1
        self._step_in_window = (side * side // 2
                                + np.array([-side, 1, side, -1], dtype=np.int64))  # UP..LEFT
        self._obs_dim = fleet_observation_size(r, self.sight, self.intent, self.sequential)
        # where the commitment channel starts (after CHANNELS and the intent channel)
        self._commit_at = N_SCALARS + (len(CHANNELS) + (1 if self.intent else 0)) * self._k
        # ray[cell, d, k]: the k+1-th cell from cell in direction d along free cells, -1 past
        # a wall or shelf (the line of sight)
        ray = np.full((size, 4, max(self.sight, 1)), -1, dtype=np.int64)
        cur = np.tile(np.arange(size)[:, None], (1, 4))
        for k in range(self.sight):
            nxt = np.where(cur >= 0, nb[np.maximum(cur, 0), np.arange(4)[None, :]], -1)
            ray[:, :, k] = nxt
            cur = nxt
        self._ray = ray

    def _make_twin(self, seed: int) -> FleetTwin:
        return FleetTwin(self.store, self.n, pick_ticks=self.pick_ticks,
                         drop_ticks=self.drop_ticks, humans=self.humans, seed=seed)

    def observation_space(self, agent: str) -> gymnasium.spaces.Box:
        """Return the same ``Box`` object for every agent."""
        return self._obs_space

    def action_space(self, agent: str) -> gymnasium.spaces.Discrete:
        """Return the same ``Discrete(5)`` object for every agent."""
        return self._act_space

    # ------------------------------------------------------------------- API
    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Start an episode: robots at their start cells, each with a pick-list."""
        if seed is not None or not hasattr(self, 'np_random'):
            self.np_random = np.random.default_rng(seed)
        self.twin = self._make_twin(int(self.np_random.integers(2**31)))
        self._next_list = 0
        self.agents = list(self.possible_agents)
        self._feed()
        obs, masks = self._observe()
        return obs, {a: {'action_mask': masks[k]} for k, a in enumerate(self.agents)}

    def step(self, actions: dict[str, int]) -> tuple[dict, dict, dict, dict, dict]:
        """Apply every agent's action in one synchronous tick of the twin."""
        if not self.agents:
            raise ValueError('step() after the episode ended: call reset()')
        twin = self.twin
        want = np.fromiter((actions.get(a, WAIT) for a in self.agents), dtype=np.int64,
                           count=self.n)
        picks0 = twin.picks.copy()
        out = twin.tick(want)
        reward = (twin.picks - picks0).astype(np.float64) - 0.01
        for c in out['completed']:
            reward[c.robot] += 1.0
        self._feed()
        obs, masks = self._observe()
        trunc = twin.tick_count >= self.max_ticks
        agents = self.agents
        rewards = dict(zip(agents, reward.tolist()))
        terms = dict.fromkeys(agents, False)
        truncs = dict.fromkeys(agents, trunc)
        infos = {a: {'action_mask': masks[k]} for k, a in enumerate(agents)}
        if trunc:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def action_masks(self) -> np.ndarray:
        """Legal actions of every robot, shape ``(N, 5)`` (see the module docstring)."""
        return self._observe()[1]

    def observe_twin(self, twin: FleetTwin) -> tuple[np.ndarray, np.ndarray]:
        """Return every robot's observation ``(N, dim)`` and action mask ``(N, 5)`` for a twin.

        The twin must be on this env's store with this env's robot count (a planner
        builds the env once per store); the env then observes that twin from now on.
        """
        if twin.store is not self.store or twin.n != self.n:
            raise ValueError("observe_twin() needs an env built for the twin's store and "
                             'robot count')
        self.twin = twin
        obs, masks = self._observe()
        return np.stack([obs[a] for a in self.possible_agents]), masks.astype(bool)

    def render(self) -> str | None:
        """Return the store as text: robots as digits (mod 10), humans as ``H``."""
        if self.render_mode is None:
            return None
        rows = [list(r) for r in self.store.grid_rows()]
        for h in self.twin.human_cells.tolist():
            rows[h // self.store.cols][h % self.store.cols] = 'H'
        for k, (r, c) in enumerate(self.twin.cells()):
            rows[r][c] = str(k % 10)
        return '\n'.join(''.join(r) for r in rows)

    def close(self) -> None:
        """Nothing to release."""

    # ------------------------------------------------------------- internals
    def _feed(self) -> None:
        twin = self.twin
        for i in twin.idle():
            if self.pick_lists:
                slots = self.pick_lists[self._next_list % len(self.pick_lists)]
                self._next_list += 1
            else:
                slots = self.np_random.choice(len(self.store.slots), size=self.n_items,
                                              replace=False)
            twin.assign(i, [f'list_{self._next_list}'], slots)

    def _observe(self) -> tuple[dict[str, np.ndarray], np.ndarray]:
        twin = self.twin
        pos, goal, n = twin.pos, twin.goal, self.n
        obs = np.empty((n, self._obs_dim), dtype=np.float32)
        masks = np.empty((n, 5), dtype=np.int8)
        wants, key = self._wants, self._key
        nxt = self._after_dwell(twin) if self.dwell_wants else self._no_next
        humans = twin.human_cells if twin.humans else self._no_humans
        # one compiled call for the scalars, the six CHANNELS and the masks (numpy, call by
        # call, spent most of a step on the calls' fixed cost: bench/bench_fleet.py)
        _observe_core(pos, goal, twin.dwell, twin.paused, twin.tick_count, twin.goal_since,
                      twin.phase, twin.last_blocked, twin.occ, nxt, humans, self._rc,
                      self._widx, self._delta, self._nb, self._win, self._wall_win,
                      self._pad_of, self._step_in_window, self._mask_of, self._robot_at,
                      self._want_map, obs, masks, wants, key)
        if self.intent or self.sight:
            frozen = (twin.dwell > 0) | twin.paused
            if self.intent:
                c0 = N_SCALARS + len(CHANNELS) * self._k
                obs[:, c0:c0 + self._k] = self._intent_window(pos, goal, frozen,
                                                              self._win[pos])
            if self.sight:
                obs[:, self._obs_dim - 4 * len(SIGHT_FEATURES):] = self._line_of_sight(
                    pos, wants, key)
        if self.sequential:
            obs[:, self._commit_at:self._commit_at + self._k] = 0.0      # nobody has decided
        out = dict(zip(self.agents or self.possible_agents, obs))
        return out, masks

    # ---------------------------------------------------- sequential decisions
    def decision_waves(self) -> list[np.ndarray]:
        """Return the robots that decide, wave by wave, for the twin as it stands.

        The order is the priority (:func:`priority_key`, highest first), robots that
        cannot move (picking, dropping, paused) ahead of all (they wait). A robot's wave
        is one more than the latest wave of a robot decided before it whose next cell can
        fall in its window (cells within ``window + 1`` of its own, Chebyshev), else 0:
        the robots of one wave see nothing of each other's decisions, so deciding a wave
        at once equals deciding its robots one by one in that order.
        """
        twin = self.twin
        n, cols = self.n, self.store.cols
        frozen = twin.frozen()
        key = priority_key(twin)
        order = sorted(range(n), key=lambda i: (not frozen[i], -int(key[i])))
        rr, cc = np.divmod(twin.pos, cols)
        near = np.maximum(np.abs(rr[:, None] - rr[None, :]),
                          np.abs(cc[:, None] - cc[None, :])) <= self.r + 1
        wave = np.full(n, -1, dtype=np.int64)
        for i in order:
            before = wave[near[i]]
            wave[i] = int(before.max()) + 1 if (before >= 0).any() else 0
        return [np.flatnonzero(wave == w) for w in range(int(wave.max()) + 1)] if n else []

    def next_cells(self, actions: np.ndarray) -> np.ndarray:
        """Return the cell each robot's action leads to: what a decided robot broadcasts.

        Its own cell for a wait or a move off the grid or into a shelf.
        """
        pos = self.twin.pos
        a = np.asarray(actions, dtype=np.int64)
        tgt = np.where(a < 4, self._nb[pos, np.minimum(a, 3)], -1)
        return np.where(tgt >= 0, tgt, pos)

    def fill_commitments(self, obs: np.ndarray, robots: np.ndarray, nxt: np.ndarray,
                         decided: np.ndarray) -> None:
        """Write the :data:`COMMIT_CHANNEL` of ``robots`` into ``obs`` (``(N, dim)``, in place).

        ``nxt``: every robot's next cell (:meth:`next_cells`); ``decided``: which robots
        have decided (``robots`` must not be among them).
        """
        if not self.sequential:
            raise ValueError('fill_commitments() needs an env built with sequential=True')
        robots = np.asarray(robots, dtype=np.int64)
        if robots.size == 0:
            return
        cmap = np.zeros(self._pad_size, dtype=np.float32)
        cmap[self._pad_of[nxt[decided]]] = 1.0
        at = self._commit_at
        obs[robots, at:at + self._k] = cmap[self._win[self.twin.pos[robots]]]

    @staticmethod
    def _after_dwell(twin: FleetTwin) -> np.ndarray:
        """Return, per robot, the cell of the stop after the one it dwells at (-1: none).

        Only a robot that is picking or dropping (not paused) and has a stop after this
        one (the next pick face, or its station after the last pick) gets a cell.
        """
        out = np.full(twin.n, -1, dtype=np.int64)
        for i in np.flatnonzero((twin.dwell > 0) & ~twin.paused).tolist():
            stops = twin.waypoints(i)
            if len(stops) > 1:
                out[i] = stops[1][0]
        return out

    def _intent_window(self, pos: np.ndarray, goal: np.ndarray, frozen: np.ndarray,
                       win: np.ndarray) -> np.ndarray:
        """Return the :data:`INTENT_CHANNEL` window of every robot, ``(n, k)``."""
        n, steps = pos.size, self.intent
        paths = np.zeros((n, self._pad_size), dtype=np.float32)    # per robot: step values
        cur = pos.copy()
        gw = self._widx[np.where(goal >= 0, goal, pos)]
        going = (goal >= 0) & ~frozen
        for t in range(1, steps + 1):
            hop = self._next_hop[self._widx[cur], gw].astype(np.int64)
            going &= hop != WAIT                                   # at the goal: the path ends
            if not going.any():
                break
            who = np.flatnonzero(going)
            cur[who] = self._nb[cur[who], hop[who]]
            paths[who, self._pad_of[cur[who]]] = 1.0 - (t - 1) / steps
        seen = paths[:, win]                                       # (other robot, robot, k)
        seen[np.arange(n), np.arange(n)] = 0.0                     # not one's own path
        return seen.max(axis=0)

    def _line_of_sight(self, pos: np.ndarray, wants: np.ndarray, key: np.ndarray
                       ) -> np.ndarray:
        """Return the :data:`SIGHT_FEATURES` per move direction, ``(n, 4 × 3)``."""
        n = pos.size
        ray = self._ray[pos]                                       # (n, 4, L)
        who = np.where(ray >= 0, self.twin.occ[np.maximum(ray, 0)], -1)
        seen = who >= 0
        first = np.argmax(seen, axis=2)                            # (n, 4)
        any_ = seen.any(axis=2)
        j = np.where(any_, np.take_along_axis(who, first[:, :, None], 2)[:, :, 0], 0)
        out = np.zeros((n, 4, len(SIGHT_FEATURES)), dtype=np.float32)
        out[:, :, 0] = np.where(any_, 1.0 / (first + 1), 0.0)
        out[:, :, 1] = any_ & wants[j, OPPOSITE[None, :]]
        out[:, :, 2] = any_ & (key[j] > key[:, None])
        return out.reshape(n, -1)



def decide_in_waves(env: FleetParallelEnv, obs: np.ndarray,
                    choose: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> np.ndarray:
    """Return every robot's action, decided in priority order (``env.sequential``).

    ``obs``: the robots' observations ``(N, dim)`` from the env (their
    :data:`COMMIT_CHANNEL` empty); filled in place, so on return each row is what
    that robot saw when it chose. ``choose(robots, rows)`` returns the actions of
    the robots in one wave (:meth:`FleetParallelEnv.decision_waves`) from their
    observations; a robot that cannot move is asked too (ahead of the others) and
    broadcasts its own cell whatever it answers.
    """
    n = env.n
    acts = np.full(n, WAIT, dtype=np.int64)
    nxt = env.twin.pos.copy()
    decided = np.zeros(n, dtype=bool)
    frozen = env.twin.frozen()
    for robots in env.decision_waves():
        env.fill_commitments(obs, robots, nxt, decided)
        acts[robots] = choose(robots, obs[robots])
        nxt[robots] = np.where(frozen[robots], env.twin.pos[robots],
                               env.next_cells(acts)[robots])
        decided[robots] = True
    return acts
