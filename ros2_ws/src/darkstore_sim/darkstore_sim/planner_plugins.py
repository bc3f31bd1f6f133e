# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Fleet planners by name: the built-ins, entry-point plug-ins, their options and counters.

Like pluginlib, a package registers a planner class in the entry-point group
:data:`PLUGIN_GROUP` (``darkstore_picker`` registers ``mappo``, the learned
fleet policy), so the sim finds it without depending on that package.

Options are the same for built-ins and plug-ins: :func:`make_planner` takes
``options`` (:data:`PLANNER_OPTIONS`, the fleet sim's ``planner_*``
parameters) and passes each one the planner's constructor names as a keyword
argument; a planner ignores the options it has no use for. A planner with a
safety layer keeps ``decisions`` and ``overrides`` (:func:`planner_counters`),
which the fleet sim reports on ``/diagnostics``. ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
import inspect
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from darkstore_sim.fleet_planners import (
    DEFAULT_LOOKAHEAD,
    DEFAULT_ORDERS,
    DEFAULT_SHIELD,
    FleetPlanner,
    LOOKAHEAD_ROLLOUTS,
    LOOKAHEAD_TICKS,
    PLANNERS,
    PRIORITY_ORDERS,
    SHIELDS,
)

PLUGIN_GROUP = 'darkstore.fleet_planners'
"""Entry-point group of planner plug-ins (like pluginlib): ``name = module:Class``.

``darkstore_picker`` registers ``mappo`` (the learned fleet policy), so the
sim does not depend on the picker package at build time.
"""


def plugin_planners() -> dict[str, Any]:
    """Return the installed plug-in planners by name (entry points, not imported yet)."""
    from importlib.metadata import entry_points

    return {ep.name: ep for ep in entry_points(group=PLUGIN_GROUP) if ep.name not in PLANNERS}


def planner_names() -> list[str]:
    """Return every planner name ``make_planner`` accepts here, built-ins first."""
    return sorted(PLANNERS) + sorted(plugin_planners())


def parse_flag(name: str, text: str) -> bool:
    """Return a true/false launch or command-line text (``ValueError`` naming ``name``)."""
    low = text.strip().lower()
    if low in ('true', '1', 'yes', 'on'):
        return True
    if low in ('false', '0', 'no', 'off'):
        return False
    raise ValueError(f'{name} must be true or false, got {text!r}')


@dataclass(frozen=True)
class PlannerOption:
    """One option a planner may take; the fleet sim's parameter ``planner_<name>``.

    Attributes:
        name: the keyword argument of the planner's constructor.
        default: the value that changes nothing (its type is the option's type).
        description: what it does and which planners use it (the parameter's description).
        int_range: inclusive bounds of an integer option (the parameter's range).
        choices: the values a text option may take (``None``: any text).
        is_file: a text option naming a file that must exist (``''``: the default).
    """

    name: str
    default: str | int | bool
    description: str
    int_range: tuple[int, int] | None = None
    choices: tuple[str, ...] | None = None
    is_file: bool = False

    def check(self, value: str | int | bool) -> None:
        """Refuse a value this option can never take, whatever planner runs (``ValueError``).

        The fleet sim checks every option set, not only those of the running planner, so
        that a bad ``planner_shield`` is refused when it is set, not when ``mappo`` is
        chosen later. A file's contents (a model's digest and card) are checked when a
        planner that takes it is built.
        """
        self.parse(str(value).lower() if isinstance(value, bool) else str(value))
        if self.is_file and value and not Path(str(value)).is_file():
            raise ValueError(f'{self.parameter}: no such file: {value}')

    @property
    def parameter(self) -> str:
        """Return the fleet sim parameter that sets this option."""
        return f'planner_{self.name}'

    def parse(self, text: str) -> str | int | bool:
        """Return ``text`` (a launch argument, a command-line value) as the option's type."""
        kind = type(self.default)
        if kind is bool:
            return parse_flag(self.parameter, text)
        if kind is int:
            try:
                value = int(text)
            except ValueError:
                raise ValueError(f'{self.parameter} must be an integer, got {text!r}') from None
            lo, hi = self.int_range or (value, value)
            if not lo <= value <= hi:
                raise ValueError(f'{self.parameter} must be in {lo}..{hi}, got {value}')
            return value
        if self.choices is not None and text not in self.choices:
            raise ValueError(f'{self.parameter} must be one of {", ".join(self.choices)}, '
                             f'got {text!r}')
        return text


PLANNER_OPTIONS: tuple[PlannerOption, ...] = (
    PlannerOption('model_path', '', (
        "mappo: the fleet policy, .onnx (or a training run's .zip) with its model card "
        ".json beside it, checked as the picker's model_path (digest, a fleet card, an "
        "observation size that fits its window); '' = the shipped mappo_fleet.onnx; "
        'other planners ignore it'), is_file=True),
    PlannerOption('seed', 0, (
        "seeds the planner's random draws: mappo's sampled actions, pibt's tie-break "
        "priorities, prioritized's restart orders and prioritized_orders' orders; "
        'independent ignores it'),
        int_range=(0, 2**31 - 1)),
    PlannerOption('deterministic', False, (
        'mappo: the most likely action instead of a seeded sample; robots then repeat the '
        'same stand-offs and deliver far less (the figures of the shipped network: '
        'README, training/EXPERIMENTS.md); other planners ignore it')),
    PlannerOption('shield', DEFAULT_SHIELD, (
        "mappo's safety layer: 'pibt' (the action mask, then PIBT takes every robot's "
        'choice as its first preference and resolves the conflicts between robots: CS-PIBT; '
        "chosen on validation), 'pibt_ranked' (the same, with the policy's whole order of "
        "moves after its first choice instead of PIBT's) or 'mask' (the env's action mask "
        'alone: no move into a shelf, off the grid or while picking); the overrides are '
        'counted on /diagnostics; other planners ignore it'),
        choices=SHIELDS),
    PlannerOption('lookahead', DEFAULT_LOOKAHEAD[0], (
        'mappo: ticks of the look-ahead layer (16, chosen on validation in session 14; '
        '0 = off): each tick the fleet plays the best of '
        'planner_rollouts draws of the policy through its shield, each scored by the work '
        'the fleet gets done in that many ticks played on with the policy on a copy of the '
        'twin; a centralised planning layer over the policy, its changed decisions counted '
        'on /diagnostics; other planners ignore it'), int_range=LOOKAHEAD_TICKS),
    PlannerOption('rollouts', DEFAULT_LOOKAHEAD[1], (
        'mappo: candidate draws per tick of the look-ahead (with planner_lookahead > 0); '
        'other planners ignore it'), int_range=LOOKAHEAD_ROLLOUTS),
    PlannerOption('orders', DEFAULT_ORDERS, (
        'prioritized_orders: priority orders tried each time it plans (a new task, someone '
        'off plan), the cheapest joint plan kept; 64 matches the mean plan time of mappo '
        "with its look-ahead at N = 8 (runs/s16f/rule.txt); 1 = prioritized's own; other "
        'planners ignore it'), int_range=PRIORITY_ORDERS),
)
"""The options of :func:`make_planner` and the fleet sim's ``planner_*`` parameters."""


def planner_parameters(texts: Mapping[str, str]) -> dict[str, str | int | bool]:
    """Return fleet sim parameters from option texts; ``''`` or ``None`` means not given.

    ``texts`` maps option names (``'seed'``) to text (launch arguments, command-line
    values); the result maps parameter names (``'planner_seed'``) to typed values,
    only for the options given, so a parameter file's values stand otherwise.
    ``ValueError`` for an unknown option or a value of the wrong type.
    """
    known = {o.name: o for o in PLANNER_OPTIONS}
    out: dict[str, str | int | bool] = {}
    for name, text in texts.items():
        if name not in known:
            raise ValueError(f'unknown planner option {name!r}; known: {sorted(known)}')
        if text is not None and str(text) != '':
            out[known[name].parameter] = known[name].parse(str(text))
    return out


def _factory(name: str) -> Callable[..., FleetPlanner]:
    if name in PLANNERS:
        return PLANNERS[name]
    plugins = plugin_planners()
    if name not in plugins:
        raise ValueError(f'unknown fleet planner {name!r}; known: {planner_names()}')
    try:
        return plugins[name].load()
    except Exception as exc:  # noqa: BLE001 - any plug-in failure is a refusal with its reason
        raise ValueError(f'fleet planner {name!r} could not be loaded: {exc!r}') from None


def _accepted(factory: Callable[..., FleetPlanner], options: Mapping[str, Any]) -> dict[str, Any]:
    """Return the options ``factory`` names as keyword arguments (all of them for ``**kw``)."""
    try:
        params = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):   # no signature to read: pass nothing
        return {}
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params):
        return dict(options)
    named = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    names = {p.name for p in params if p.kind in named}
    return {k: v for k, v in options.items() if k in names}


def ignored_options(name: str, options: Mapping[str, Any]) -> list[str]:
    """Return the options given a non-default value that the planner ``name`` does not take."""
    defaults = {o.name: o.default for o in PLANNER_OPTIONS}
    taken = _accepted(_factory(name), options)
    return sorted(k for k, v in options.items() if k not in taken and v != defaults.get(k))


def make_planner(name: str, options: Mapping[str, Any] | None = None) -> FleetPlanner:
    """Return a new planner by name (a built-in or a plug-in); ``ValueError`` names the known ones.

    ``options`` (e.g. :data:`PLANNER_OPTIONS` by name): each one the planner's
    constructor names is passed to it as a keyword argument, the others are
    ignored, so one set of options serves every planner. A plug-in that fails
    to load or refuses its options (its model missing, tampered or of the wrong
    kind) raises ``ValueError`` with its reason.
    """
    factory = _factory(name)
    kwargs = _accepted(factory, options or {})
    try:
        return factory(**kwargs)
    except Exception as exc:  # noqa: BLE001 - any plug-in failure is a refusal with its reason
        raise ValueError(f'fleet planner {name!r} could not be loaded: {exc}') from None


def planner_counters(planner: Any) -> dict[str, int | float]:
    """Return a planner's counters, or ``{}`` if it keeps none.

    Two kinds, any plug-in may keep either (see :class:`FleetPlanner`):

    * a safety layer's integer ``decisions`` and ``overrides``: reported with
      ``override_share`` (overrides per decision, 0.0 before the first decision);
    * the integer attributes a planner names in its ``counters`` tuple (e.g.
      ``prioritized``: ``replans``, ``failures``, ``full_replans``), reported as they are.

    A value that is not an integer count is not reported.
    """
    def count(v: Any) -> bool:
        return isinstance(v, (int, np.integer)) and not isinstance(v, bool)

    out: dict[str, int | float] = {}
    decisions = getattr(planner, 'decisions', None)
    overrides = getattr(planner, 'overrides', None)
    if count(decisions) and count(overrides):
        decisions, overrides = int(decisions), int(overrides)
        out = {'decisions': decisions, 'overrides': overrides,
               'override_share': round(overrides / decisions, 4) if decisions else 0.0}
    names = getattr(planner, 'counters', ())
    for name in names if isinstance(names, tuple) else ():
        v = getattr(planner, name, None) if isinstance(name, str) else None
        if count(v) and name not in out:
            out[name] = int(v)
    return out
