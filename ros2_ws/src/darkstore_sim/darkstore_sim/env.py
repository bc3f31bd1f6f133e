# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The Gymnasium environment of one picking robot in the dark store.

Importing this module registers ``darkstore/DarkStore-v0`` (see
:func:`register_envs`), so ``gymnasium.make('darkstore/DarkStore-v0')`` works
once ``darkstore_sim.env`` has been imported.
"""

from __future__ import annotations

from typing import Any, Sequence

import gymnasium
from gymnasium import spaces
import numpy as np

from darkstore_sim.layout import Layout, SkuInfo
from darkstore_sim.observation import build_observation, observation_space, OBSERVATIONS
from darkstore_sim.routers import DistanceToGo, MAX_EXACT_ITEMS, optimal_length
from darkstore_sim.store import Cell, CellType, Direction, MOVE_DIRECTIONS, Store
from darkstore_sim.twin import Twin

ENV_ID = 'darkstore/DarkStore-v0'
"""Registered id of :class:`DarkStoreEnv`."""

MODES = ('no_depot', 'return')
REWARDS = ('shaped', 'paper', 'sparse')


def default_layout() -> Layout:
    """Return ``Store.standard()`` with SKUs ``1..88`` stored in slot order."""
    store = Store.standard()
    assignment = {s.index: SkuInfo(sku=s.index + 1, name=f'sku-{s.index + 1}')
                  for s in store.slots}
    return Layout(store, assignment, method='sequential')


class DarkStoreEnv(gymnasium.Env):
    """A robot walks the aisles of a dark store and picks the items of one order.

    ## Description

    The store is a grid of shelves and aisles (:class:`~darkstore_sim.store.Store`;
    by default the paper's 13 x 13 store with 88 slots and the depot at
    ``(0, 6)``). Each episode gives the robot a pick-list of SKUs; an item is
    picked as soon as the robot stands on one of the pick faces (walkable
    4-neighbours) of the item's slot. The robot's cell, steps, collisions and
    picks are kept by a :class:`~darkstore_sim.twin.Twin`, the same authority
    the ROS sim node uses, so both apply one collision and pick rule. A SKU
    with several facings (several slots) is targeted at one of them, chosen
    when the episode starts for the shortest route from the start cell
    (:meth:`~darkstore_sim.layout.Layout.pick_slots`, as the sim node does);
    without facings that is the SKU's one slot.

    ## Action Space

    ``Discrete(4)``: ``0`` UP, ``1`` RIGHT, ``2`` DOWN, ``3`` LEFT (the values
    of :class:`~darkstore_sim.store.Direction`; rows grow downwards). A move
    into a shelf or off the grid leaves the robot in place and counts as a
    collision. :meth:`action_masks` gives the moves that do not collide
    (for ``sb3_contrib.MaskablePPO``).

    ## Observation Space

    A ``Box`` of ``float32`` built by :mod:`darkstore_sim.observation` (the
    picker node builds the same vector):

    * ``observation='distance'`` (default): blocked flags of the four moves,
      the walking distance to each item's nearest face from the cell each move
      leads to, present/picked flags, item-item and item-depot distances and
      the distances to the depot, normalised to ``[0, 1]``;
      ``4 + 8 * max_items + max_items * (max_items - 1) / 2 + 6`` entries.
    * ``observation='paper'``: robot ``row, col``, target cells (padded to
      ``max_items`` with ``-1``) and picked flags, in ``[-1, 1]``;
      ``2 + 3 * max_items`` entries.

    ## Starting State

    The robot stands on the depot (or on ``options['start']``). The
    pick-list is ``options['pick_list']`` if given; otherwise, with
    ``orders``, a basket drawn uniformly from the baskets holding at least one
    stored SKU, of which up to ``n_items`` stored SKUs are kept (drawn
    uniformly when it holds more); otherwise ``n_items`` distinct stored SKUs
    drawn uniformly. All randomness comes from ``self.np_random``.

    ## Rewards

    * ``'shaped'`` (default): ``-1`` per step, ``-1`` more on a collision, plus
      the potential-based shaping term ``gamma * phi(s') - phi(s)`` with
      ``phi(s) = -(exact walking distance still to go)``: the optimal route
      length from the robot's cell over the unpicked items (and back to the
      depot in ``'return'`` mode), ``phi = 0`` when the episode terminates.
      Potential-based shaping (Ng, Harada and Russell 1999) leaves the optimal
      policies unchanged when ``shaping_gamma`` equals the learner's discount;
      the optimal policies of the base reward walk a shortest route.
    * ``'paper'``: the reference paper's scheme: step penalty, collision
      penalty, reward per picked item and a completion bonus
      (:attr:`PAPER_REWARD`: ``-1`` per step, ``-5`` more per collision, ``+10`` per
      picked item, ``+50`` on termination). The terms follow the paper; these
      magnitudes are this package's choice (override :attr:`PAPER_REWARD` in a
      subclass to use others).
    * ``'sparse'``: ``1`` when the episode ends successfully, else ``0``.

    ## Episode End

    Termination: every item is picked (``mode='no_depot'``), or every item is
    picked and the robot is back on the depot (``mode='return'``).
    Truncation: ``max_steps`` moves without termination.

    ## Information

    ``info`` holds ``steps``, ``collisions``, ``picks`` (number picked),
    ``picked`` (SKUs in pick order), ``pick_list`` (SKUs), ``optimal_length``
    (exact optimal route length for the pick-list from the start cell, with
    the return in ``'return'`` mode, by :func:`~darkstore_sim.routers.optimal_length`),
    ``distance_to_go`` (the same for the current state), ``cell`` and
    ``is_success``.

    ## Arguments

    * ``layout``: the store and its SKUs (default :func:`default_layout`).
    * ``n_items``: pick-list length, ``1..max_items`` (default 3).
    * ``max_items``: padding size of the observation, at most
      :data:`~darkstore_sim.routers.MAX_EXACT_ITEMS` (default 10).
    * ``mode``: ``'no_depot'`` or ``'return'`` (default ``'no_depot'``).
    * ``max_steps``: truncation limit (default 100).
    * ``reward``: ``'shaped'``, ``'paper'`` or ``'sparse'``.
    * ``observation``: a mode of :data:`~darkstore_sim.observation.OBSERVATIONS`
      (``'distance'``, ``'paper'``, ``'ranked'``, ``'ranked_prev'``: also the previous
      move of this episode, ``'ranked_prev2'``: the last two moves).
    * ``orders``: order history, a sequence of baskets of SKUs, or ``None``.
    * ``render_mode``: ``'rgb_array'``, ``'ansi'`` or ``None``.
    * ``shaping_gamma``: discount of the shaping term (default 0.99).

    ``reset(options=...)`` accepts ``pick_list`` (SKUs, this episode only),
    ``start`` (a walkable cell, this episode only) and ``layout`` (a
    :class:`~darkstore_sim.layout.Layout` used from this episode on).

    ## Version History

    * v0: first version.
    """

    metadata = {'render_modes': ['rgb_array', 'ansi'], 'render_fps': 4}

    PAPER_REWARD = {'step': -1.0, 'collision': -5.0, 'pick': 10.0, 'complete': 50.0}
    """Reward terms of ``reward='paper'``: per step, per collision (on top of the
    step), per picked item, on termination."""

    SHAPED_COLLISION = -1.0
    """Extra reward of a collision under ``reward='shaped'``."""

    ROBOT = 'robot'

    def __init__(self, layout: Layout | None = None, n_items: int = 3, max_items: int = 10,
                 mode: str = 'no_depot', max_steps: int = 100, reward: str = 'shaped',
                 observation: str = 'distance',
                 orders: Sequence[Sequence[int]] | None = None,
                 render_mode: str | None = None, shaping_gamma: float = 0.99) -> None:
        if mode not in MODES:
            raise ValueError(f'mode must be one of {MODES}, got {mode!r}')
        if reward not in REWARDS:
            raise ValueError(f'reward must be one of {REWARDS}, got {reward!r}')
        if observation not in OBSERVATIONS:
            raise ValueError(f'observation must be one of {sorted(OBSERVATIONS)}, '
                             f'got {observation!r}')
        if render_mode is not None and render_mode not in self.metadata['render_modes']:
            raise ValueError(f'render_mode must be one of {self.metadata["render_modes"]} '
                             f'or None, got {render_mode!r}')
        if not 1 <= int(max_items) <= MAX_EXACT_ITEMS:
            raise ValueError(f'max_items must be in 1..{MAX_EXACT_ITEMS}, got {max_items}')
        if not 1 <= int(n_items) <= int(max_items):
            raise ValueError(f'n_items must be in 1..max_items={max_items}, got {n_items}')
        if int(max_steps) < 1:
            raise ValueError(f'max_steps must be >= 1, got {max_steps}')
        if not 0.0 < float(shaping_gamma) <= 1.0:
            raise ValueError(f'shaping_gamma must be in (0, 1], got {shaping_gamma}')
        self.n_items = int(n_items)
        self.max_items = int(max_items)
        self.mode = mode
        self.max_steps = int(max_steps)
        self.reward_mode = reward
        self.observation_mode = observation
        self.render_mode = render_mode
        self.shaping_gamma = float(shaping_gamma)
        self.orders: tuple[tuple[int, ...], ...] | None = None
        if orders is not None:
            try:
                self.orders = tuple(tuple(int(s) for s in basket) for basket in orders)
            except (TypeError, ValueError):
                raise ValueError('orders must be a sequence of baskets of integer SKUs') from None
        self.action_space = spaces.Discrete(len(MOVE_DIRECTIONS))
        self.observation_space = observation_space(observation, self.max_items)
        self._set_layout(default_layout() if layout is None else layout)
        self._twin: Twin | None = None
        self._targets: list[int] = []
        self._pick_list: list[int] = []
        self._to_go: DistanceToGo | None = None
        self._optimal = 0
        self._to_go_now: int | None = None
        self._last_move: int | None = None
        self._move_before: int | None = None  # the move before _last_move ('ranked_prev2')
        self._episode = 0

    # ------------------------------------------------------------- set-up
    def _set_layout(self, layout: Layout) -> None:
        if not isinstance(layout, Layout):
            raise ValueError(f'layout must be a darkstore_sim.layout.Layout, '
                             f'got {type(layout).__name__}')
        stored = layout.skus
        if len(stored) < self.n_items:
            raise ValueError(f'the layout stores {len(stored)} SKUs; n_items={self.n_items} '
                             'needs at least that many')
        usable = None
        if self.orders is not None:
            stored_set = layout.sku_slots
            usable = [tuple(dict.fromkeys(s for s in basket if s in stored_set))
                      for basket in self.orders]
            usable = [b for b in usable if b]
            if not usable:
                raise ValueError('no basket in orders holds a SKU stored in the layout')
        self.layout = layout
        self.store = layout.store
        self._stored = np.array(stored, dtype=np.int64)
        self._usable_orders = usable
        self._slot_sku = {idx: info.sku for idx, info in layout.assignment.items()}

    def _sample_pick_list(self) -> list[int]:
        rng = self.np_random
        if self._usable_orders is not None:
            basket = self._usable_orders[int(rng.integers(len(self._usable_orders)))]
            if len(basket) <= self.n_items:
                return list(basket)
            keep = np.sort(rng.choice(len(basket), size=self.n_items, replace=False))
            return [basket[int(k)] for k in keep]
        picks = rng.choice(len(self._stored), size=self.n_items, replace=False)
        return [int(self._stored[int(k)]) for k in picks]

    def _check_pick_list(self, pick_list: Sequence[int]) -> list[int]:
        skus = [int(s) for s in pick_list]
        if not 1 <= len(skus) <= self.max_items:
            raise ValueError(f'pick_list must hold 1..max_items={self.max_items} SKUs, '
                             f'got {len(skus)}')
        if len(set(skus)) != len(skus):
            raise ValueError(f'pick_list holds a SKU twice: {skus}')
        missing = [s for s in skus if s not in self.layout.sku_slots]
        if missing:
            raise ValueError(f'pick_list SKUs {missing} are not stored in the layout')
        return skus

    # ------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; see the class docstring for ``options``."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {'pick_list', 'layout', 'start'}
        if unknown:
            raise ValueError(f'unknown reset options {sorted(unknown)}; '
                             "expected 'pick_list', 'layout', 'start'")
        if options.get('layout') is not None:
            self._set_layout(options['layout'])
        if options.get('pick_list') is not None:
            self._pick_list = self._check_pick_list(options['pick_list'])
        else:
            self._pick_list = self._sample_pick_list()
        start = options.get('start')
        start = self.store.depot if start is None else (int(start[0]), int(start[1]))
        if not self.store.is_walkable(start):
            raise ValueError(f'start {start} is not a walkable cell')
        home = self.store.depot if self.mode == 'return' else None
        # one slot per SKU, resolved once from the start (the nearest facing's, with facings)
        self._targets = self.layout.pick_slots(self._pick_list, start, home)
        self._twin = Twin(self.store)
        self._twin.add_robot(self.ROBOT, start)
        self._episode += 1
        self._twin.start_task(self.ROBOT, f'episode-{self._episode}', self._targets)
        items = [self.store.slots[t].faces for t in self._targets]
        self._to_go = DistanceToGo(self.store, items, home)
        self._optimal = optimal_length(self.store, items, start, home)
        self._to_go_now = None
        self._last_move = None
        self._move_before = None
        self._potential = -float(self._distance_to_go())
        return self._observation(), self._info()

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply one move; returns ``(observation, reward, terminated, truncated, info)``."""
        if self._twin is None:
            raise RuntimeError('call reset() before step()')
        try:
            a = int(action)
        except (TypeError, ValueError):
            raise ValueError(f'action must be an integer in 0..3, got {action!r}') from None
        if not 0 <= a < len(MOVE_DIRECTIONS):
            raise ValueError(f'action must be an integer in 0..3, got {action!r}')
        result = self._twin.move(self.ROBOT, Direction(a))
        self._move_before, self._last_move = self._last_move, a
        self._to_go_now = None
        terminated = self._terminated()
        robot = self._twin.robots[self.ROBOT]
        truncated = not terminated and robot.steps >= self.max_steps
        reward = self._reward(result.collided, len(result.newly_picked), terminated)
        return self._observation(), reward, terminated, truncated, self._info()

    def _terminated(self) -> bool:
        robot = self._twin.robots[self.ROBOT]
        return robot.done and (self.mode == 'no_depot' or robot.cell == self.store.depot)

    def _distance_to_go(self) -> int:
        if self._to_go_now is None:
            robot = self._twin.robots[self.ROBOT]
            picked = set(robot.picked)
            self._to_go_now = self._to_go.to_go(robot.cell,
                                                [t not in picked for t in self._targets])
        return self._to_go_now

    def _reward(self, collided: bool, new_picks: int, terminated: bool) -> float:
        if self.reward_mode == 'sparse':
            return 1.0 if terminated else 0.0
        if self.reward_mode == 'paper':
            r = self.PAPER_REWARD
            return float(r['step'] + r['collision'] * collided + r['pick'] * new_picks
                         + r['complete'] * terminated)
        potential = 0.0 if terminated else -float(self._distance_to_go())
        shaping = self.shaping_gamma * potential - self._potential
        self._potential = potential
        return float(-1.0 + self.SHAPED_COLLISION * collided + shaping)

    def _picked_flags(self) -> list[bool]:
        picked = set(self._twin.robots[self.ROBOT].picked)
        return [t in picked for t in self._targets]

    def _observation(self) -> np.ndarray:
        robot = self._twin.robots[self.ROBOT]
        return build_observation(self.observation_mode, self.store, robot.cell, self._targets,
                                 self._picked_flags(), self.max_items,
                                 return_to_depot=self.mode == 'return',
                                 last_move=self._last_move, move_before=self._move_before)

    def _info(self) -> dict[str, Any]:
        robot = self._twin.robots[self.ROBOT]
        return {
            'steps': robot.steps,
            'collisions': robot.collisions,
            'picks': len(robot.picked),
            'picked': [self._slot_sku[t] for t in robot.picked],
            'pick_list': list(self._pick_list),
            'optimal_length': self._optimal,
            'distance_to_go': self._distance_to_go(),
            'cell': robot.cell,
            'is_success': self._terminated(),
        }

    @property
    def targets(self) -> list[int]:
        """The slot each SKU of this episode's pick-list is picked from (pick-list order)."""
        return list(self._targets)

    def action_masks(self) -> np.ndarray:
        """Return ``bool[4]``: True where the move (UP, RIGHT, DOWN, LEFT) does not collide."""
        if self._twin is None:
            raise RuntimeError('call reset() before action_masks()')
        cell = self._twin.robots[self.ROBOT].cell
        return np.array([not self.store.step(cell, d)[1] for d in MOVE_DIRECTIONS], dtype=bool)

    # ------------------------------------------------------------- render
    def render(self) -> np.ndarray | str | None:
        """Render the current state: an RGB array or a text grid, per ``render_mode``."""
        if self.render_mode is None:
            gymnasium.logger.warn('render() called without a render_mode; pass render_mode='
                                  "'rgb_array' or 'ansi' to the constructor")
            return None
        if self._twin is None:
            raise RuntimeError('call reset() before render()')
        robot = self._twin.robots[self.ROBOT]
        if self.render_mode == 'rgb_array':
            from darkstore_sim.render import grid_rgb

            return grid_rgb(self.store, robot.cell, self._targets, self._picked_flags(),
                            trail=robot.trail)
        return self._ansi(robot.cell)

    def _ansi(self, cell: Cell) -> str:
        chars = {CellType(k): ch for k, ch in enumerate('.#DS')}  # as store.CELL_CHARS
        grid = [[chars[CellType(v)] for v in row] for row in self.store.grid]
        for t, done in zip(self._targets, self._picked_flags()):
            r, c = self.store.slots[t].cell
            grid[r][c] = 'v' if done else 'T'
        grid[cell[0]][cell[1]] = 'R'
        robot = self._twin.robots[self.ROBOT]
        status = (f'step {robot.steps}/{self.max_steps}  picked {len(robot.picked)}/'
                  f'{len(self._targets)}  collisions {robot.collisions}')
        return '\n'.join(''.join(row) for row in grid) + '\n' + status + '\n'


def register_envs() -> None:
    """Register ``darkstore/DarkStore-v0`` with Gymnasium (does nothing if already there)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point='darkstore_sim.env:DarkStoreEnv')


register_envs()
