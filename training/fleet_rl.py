# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Shared-parameter multi-agent PPO on the fleet: the VecEnv adapter and the policy as a planner.

Parameter sharing (Gupta et al. 2017; Terry et al. 2020): every robot acts on
its own observation with one network. :class:`FleetVecEnv` exposes each agent
of one or more :class:`~darkstore_sim.fleet_env.FleetParallelEnv` as one
sub-env of a Stable-Baselines3 ``VecEnv`` (sub-env order: env 0's
``robot_0 … robot_{N0-1}``, then env 1's robots, …), with the env's
``infos[agent]['action_mask']`` served through ``action_masks()`` for
MaskablePPO. All agents of a parallel env are truncated together; that env is
then reset and its agents' infos carry ``terminal_observation`` and
``TimeLimit.truncated``.

Reward: the env's own (+1 per item, +1 per drop-off, -0.01 per tick) plus an
optional *progress* term, ``progress`` × (walking distance to the goal before
the tick − after it, both to the goal held before the tick): map knowledge, no
planner. Moving away and back again nets zero, so it cannot be farmed. Optional
``blocked``: a penalty per move the twin refused because of another robot (a
blocked wait). Optional ``team``: each robot's reward becomes
``(1 - team) * own + team * mean over its fleet`` (cooperation: a robot that
yields gains when the fleet gains).

Critic: ``critic='local'`` (the default) is parameter-shared PPO, actor and
critic both on the robot's own observation. ``critic='central'`` is MAPPO
(Yu et al. 2022): each sub-env's observation is the robot's own observation
followed by a *critic state* (:func:`critic_state`: maps of the whole store
with every robot, every goal, the robots that cannot move, and this robot's
cell and goal), and :class:`CentralCriticPolicy` feeds the actor only the
first :attr:`FleetVecEnv.actor_obs_size` numbers (the robot's own view, as at
run time) and the critic all of them. The critic exists in training only; the
shipped actor and its ONNX file are the same shape either way.

:class:`PolicyPlanner` runs an in-memory SB3 model as a fleet planner with
the decisions of :class:`darkstore_picker.fleet_policy.FleetPolicyPlanner`
(which runs a saved run's weights or the shipped ONNX file): the same
observation from any :class:`~darkstore_sim.fleet.FleetTwin`, the env's action
mask as the named safety layer, and a count per decision of how often the mask
changed the action the bare policy would have taken with the same random draw.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from training import ensure_workspace_path

ensure_workspace_path()

from gymnasium.spaces import Box  # noqa: E402
from sb3_contrib import MaskablePPO  # noqa: E402
from sb3_contrib.common.maskable.policies import MaskableActorCriticPolicy  # noqa: E402
from sb3_contrib.common.maskable.utils import get_action_masks  # noqa: E402
from stable_baselines3.common.policies import BaseModel  # noqa: E402
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, FlattenExtractor  # noqa
from stable_baselines3.common.utils import obs_as_tensor  # noqa: E402
from stable_baselines3.common.vec_env import VecEnv  # noqa: E402
import torch  # noqa: E402
from torch import nn  # noqa: E402

from darkstore_picker.fleet_policy import FleetPolicyPlanner  # noqa: E402
from darkstore_picker.policy import PolicyError  # noqa: E402
from darkstore_sim.fleet import FleetTwin  # noqa: E402
from darkstore_sim.fleet_env import (  # noqa: E402
    decide_in_waves,
    fleet_observation_size,
    FleetParallelEnv,
    priority_key,
)
from darkstore_sim.fleet_planners import (  # noqa: E402
    graph_of,
    PIBTPlanner,
    SHIELDS,
    TRAINING_SHIELDS,
)


def actor_logits(policy: Any, obs: Any) -> Any:
    """Return the SB3 policy's raw action logits for a torch batch (differentiable).

    The actor alone (``pi_features_extractor``, ``policy_net``, ``action_net``), with a
    shared features extractor or not (:class:`CentralCriticPolicy`).
    """
    features = BaseModel.extract_features(policy, obs, policy.pi_features_extractor)
    return policy.action_net(policy.mlp_extractor.forward_actor(features))


class FleetVecEnv(VecEnv):
    """Every agent of some PettingZoo fleet envs as one sub-env of an SB3 ``VecEnv``.

    Args:
        envs: the parallel envs (stores and robot counts may differ; the
            observation size must not, i.e. the same ``window``).
        progress: weight of the progress reward (0 turns it off).
        blocked: penalty per blocked wait (a move refused because of another robot).
        in_way: penalty to a robot that stood (free to move) in the cell a robot of
            higher priority (:func:`~darkstore_sim.fleet_env.priority_key`) was refused.
        team: weight of the fleet's mean reward in each robot's reward, in ``[0, 1]``.
        remake: optional ``remake(e)``, called when env ``e``'s episode ends, returns the
            env of its next episode (e.g. the same robot count on another store); it
            must keep the robot count and the observation shape.
        critic: ``'local'`` or ``'central'`` (append :func:`critic_state` to every
            observation; every env must then be on a store of the same size).
        shield: ``'mask'`` (the agents' actions go to the twin as drawn, through the
            action mask) or ``'pibt'`` (each tick PIBT takes every robot's drawn action
            as its first choice and resolves the conflicts:
            :meth:`~darkstore_sim.fleet_planners.PIBTPlanner.plan`), the safety layer
            the policy is served with (:class:`~darkstore_picker.fleet_policy.FleetPolicyPlanner`).
            PPO learns from the action it drew; the twin executes the shielded one.
    """

    def __init__(self, envs: Sequence[FleetParallelEnv], progress: float = 0.0,
                 blocked: float = 0.0, team: float = 0.0, in_way: float = 0.0,
                 remake: Callable[[int], FleetParallelEnv] | None = None,
                 critic: str = 'local', shield: str = 'mask') -> None:
        if not envs:
            raise ValueError('FleetVecEnv needs at least one FleetParallelEnv')
        if shield not in TRAINING_SHIELDS:
            raise ValueError(f'shield must be one of {TRAINING_SHIELDS}, got {shield!r}')
        self.shield = shield
        self._shields: list[PIBTPlanner | None] = [None] * len(envs)
        spaces = {e.observation_space(e.possible_agents[0]).shape for e in envs}
        if len(spaces) != 1:
            raise ValueError(f'the envs must share one observation shape, got {sorted(spaces)}')
        if progress < 0 or blocked < 0 or in_way < 0:
            raise ValueError(f'progress, blocked and in_way must be >= 0, got {progress}, '
                             f'{blocked}, {in_way}')
        self.in_way = float(in_way)
        if not 0 <= team <= 1:
            raise ValueError(f'team must be in [0, 1], got {team}')
        self.blocked, self.team = float(blocked), float(team)
        self.remake = remake
        self.envs = list(envs)
        self.progress = float(progress)
        self.sizes = [e.n for e in self.envs]
        self.offsets = np.concatenate([[0], np.cumsum(self.sizes)]).astype(np.int64)
        first = self.envs[0]
        if critic not in CRITICS:
            raise ValueError(f'critic must be one of {CRITICS}, got {critic!r}')
        self.critic = critic
        local = first.observation_space(first.possible_agents[0])
        self.actor_obs_size = int(local.shape[0])
        space = local
        if critic == 'central':
            dims = {(e.store.rows, e.store.cols) for e in self.envs}
            if len(dims) != 1:
                raise ValueError(f'a central critic needs one store size, got {sorted(dims)}')
            self._store_dims = dims.pop()
            extra = critic_state_size(first.store)
            space = Box(-1.0, 1.0, (self.actor_obs_size + extra,), np.float32)
        act_space = first.action_space(first.possible_agents[0])
        super().__init__(int(self.offsets[-1]), space, act_space)
        self._obs = np.zeros((self.num_envs,) + self.observation_space.shape, dtype=np.float32)
        self._masks = np.ones((self.num_envs, 5), dtype=bool)
        self._actions = np.full(self.num_envs, 4, dtype=np.int64)
        #: ``decider(env, rows, masks)``: fills a ``sequential`` env's last observations in
        #: place (its commitment channel) before the env resets, so a time-limit bootstrap
        #: values the state as the robots would see it at their turn (SequentialMaskablePPO)
        self.terminal_decider: Callable[[FleetParallelEnv, np.ndarray, np.ndarray], None] | None \
            = None

    def agent_of(self, i: int) -> tuple[int, str]:
        """Return ``(env index, agent name)`` of sub-env ``i``."""
        if not 0 <= i < self.num_envs:
            raise ValueError(f'sub-env {i} does not exist (there are {self.num_envs})')
        e = int(np.searchsorted(self.offsets, i, side='right') - 1)
        return e, self.envs[e].possible_agents[i - int(self.offsets[e])]

    def _full(self, env: FleetParallelEnv, obs: dict) -> np.ndarray:
        """Return the sub-env observations ``(N, dim)`` of one parallel env."""
        local = np.stack([obs[a] for a in env.possible_agents])
        if self.critic == 'local':
            return local
        if (env.store.rows, env.store.cols) != self._store_dims:
            raise ValueError('a central critic needs one store size; remake() changed it')
        return np.concatenate([local, critic_state(env.twin)], axis=1)

    def _put(self, e: int, obs: dict, infos: dict) -> None:
        env, o = self.envs[e], int(self.offsets[e])
        self._obs[o:o + env.n] = self._full(env, obs)
        for k, a in enumerate(env.possible_agents):
            self._masks[o + k] = infos[a]['action_mask'].astype(bool)

    def reset(self) -> np.ndarray:
        """Reset every parallel env (seeded from :meth:`seed` when it was called)."""
        for e, env in enumerate(self.envs):
            seed = self._seeds[int(self.offsets[e])]
            obs, infos = env.reset(seed=seed)
            self._new_shield(e)
            self._put(e, obs, infos)
        self._reset_seeds()
        return self._obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        """Store one action per sub-env (agent)."""
        actions = np.asarray(actions, dtype=np.int64).reshape(-1)
        if actions.shape != (self.num_envs,):
            raise ValueError(f'need {self.num_envs} actions, got shape {actions.shape}')
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
        """Tick every parallel env once with its agents' actions; auto-reset ended ones."""
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict] = [{} for _ in range(self.num_envs)]
        for e, env in enumerate(self.envs):
            o, n = int(self.offsets[e]), env.n
            act = self._actions[o:o + n]
            if self.progress:
                twin = env.twin
                g = graph_of(env.store)
                goal, pos0 = twin.goal.copy(), twin.pos.copy()
            if self.in_way:
                twin = env.twin
                pos0 = twin.pos.copy()
                free0 = ~twin.frozen()
                key0 = priority_key(twin)
            if self.shield == 'pibt':
                act = self._shields[e].plan(env.twin, first=act)
            obs, rew, _, truncs, inf = env.step(dict(zip(env.possible_agents, act.tolist())))
            r = np.array([rew[a] for a in env.possible_agents], dtype=np.float64)
            if self.progress:
                has = goal >= 0
                gw = g.widx[np.where(has, goal, pos0)]
                before = g.dist[g.widx[pos0], gw]
                after = g.dist[g.widx[twin.pos], gw]
                r += self.progress * np.where(has, before - after, 0)
            r -= self.blocked * env.twin.last_blocked
            if self.in_way:
                r -= self.in_way * self._in_way(env, pos0, act, key0, free0)
            if self.team:
                r = (1 - self.team) * r + self.team * r.mean()
            rewards[o:o + n] = r
            done = any(truncs.values())
            if done:
                last = self._full(env, obs)
                if self.terminal_decider is not None and env.sequential:
                    self.terminal_decider(env, last, np.stack(
                        [inf[a]['action_mask'] for a in env.possible_agents]).astype(bool))
                for k in range(n):
                    infos[o + k] = {'terminal_observation': last[k].copy(),
                                    'TimeLimit.truncated': True}
                if self.remake is not None:
                    env = self.envs[e] = self._remade(e)
                obs, inf = env.reset()
                self._new_shield(e)
                dones[o:o + n] = True
            self._put(e, obs, inf)
        return self._obs.copy(), rewards, dones, infos

    def _new_shield(self, e: int) -> None:
        """Give env ``e``'s new episode a fresh PIBT shield (priorities start over)."""
        if self.shield == 'pibt':
            env = self.envs[e]
            shield = self._shields[e] = PIBTPlanner(seed=int(env.np_random.integers(2**31)))
            shield.reset(env.twin)

    @staticmethod
    def _in_way(env: FleetParallelEnv, pos0: np.ndarray, act: np.ndarray, key0: np.ndarray,
                free0: np.ndarray) -> np.ndarray:
        """Return 1 for each robot that blocked a robot of higher priority this tick."""
        twin = env.twin
        out = np.zeros(env.n, dtype=np.float64)
        refused = np.flatnonzero(twin.last_blocked)
        if refused.size:
            tgt = twin.steps_table[pos0[refused], act[refused]]
            j = twin.occ[np.maximum(tgt, 0)]
            hit = (tgt >= 0) & (j >= 0) & (j != refused)
            j, i = j[hit], refused[hit]
            guilty = free0[j] & (key0[i] > key0[j]) & (twin.pos[j] == pos0[j])
            np.add.at(out, j[guilty], 1.0)
        return out

    def _remade(self, e: int) -> FleetParallelEnv:
        old, new = self.envs[e], self.remake(e)
        shape = new.observation_space('robot_0').shape   # the env's own (actor) view
        if new.n != old.n or shape != old.observation_space('robot_0').shape:
            raise ValueError(f'remake({e}) changed the robot count or the observation shape')
        new.np_random = old.np_random    # the episode stream goes on
        return new

    def decide_in_waves(self, obs: np.ndarray,
                        choose: Callable[[np.ndarray, np.ndarray], np.ndarray]
                        ) -> tuple[np.ndarray, np.ndarray]:
        """Decide every agent in priority order within its env (``sequential`` envs).

        As :func:`~darkstore_sim.fleet_env.decide_in_waves`, batched over the parallel
        envs: wave ``w`` of every env goes through one ``choose(rows, obs_rows)`` call,
        which returns the actions of those sub-envs. Returns the observations with each
        agent's commitment channel as it saw it at its turn (a copy) and the actions.
        """
        if not all(e.sequential for e in self.envs):
            raise ValueError('decide_in_waves() needs envs built with sequential=True')
        obs = np.array(obs, dtype=np.float32, copy=True)
        state = []
        for env in self.envs:
            state.append((env.decision_waves(), env.twin.pos.copy(),
                          np.zeros(env.n, dtype=bool), env.twin.frozen()))
        actions = np.full(self.num_envs, 4, dtype=np.int64)
        for w in range(max(len(st[0]) for st in state)):
            rows = []
            for e, env in enumerate(self.envs):
                waves, nxt, decided, _ = state[e]
                if w < len(waves):
                    o = int(self.offsets[e])
                    env.fill_commitments(obs[o:o + env.n], waves[w], nxt, decided)
                    rows.append(o + waves[w])
            idx = np.concatenate(rows)
            actions[idx] = choose(idx, obs[idx])
            for e, env in enumerate(self.envs):
                waves, nxt, decided, frozen = state[e]
                if w < len(waves):
                    o, robots = int(self.offsets[e]), waves[w]
                    nxt[robots] = np.where(frozen[robots], env.twin.pos[robots],
                                           env.next_cells(actions[o:o + env.n])[robots])
                    decided[robots] = True
        return obs, actions

    def action_masks(self) -> np.ndarray:
        """Legal actions of every sub-env, shape ``(num_envs, 5)``."""
        return self._masks.copy()

    def close(self) -> None:
        """Close the parallel envs."""
        for env in self.envs:
            env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """Return an attribute per sub-env: of the agent's parallel env (or ``action_masks``)."""
        idx = self._get_indices(indices)
        if attr_name == 'action_masks':
            return [lambda i=i: self._masks[i].copy() for i in idx]
        return [getattr(self.envs[self.agent_of(i)[0]], attr_name) for i in idx]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set an attribute on the parallel envs of the given sub-envs."""
        for i in self._get_indices(indices):
            setattr(self.envs[self.agent_of(i)[0]], attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        """Call ``action_masks`` per sub-env (MaskablePPO's hook); nothing else is per agent."""
        idx = self._get_indices(indices)
        if method_name == 'action_masks':
            return [self._masks[i].copy() for i in idx]
        raise AttributeError(f'FleetVecEnv sub-envs are agents; {method_name!r} is not per agent')

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        """No sub-env is wrapped by a Gymnasium wrapper."""
        return [False for _ in self._get_indices(indices)]


CRITICS = ('local', 'central')
#: maps of the critic state, in order (each rows x cols)
CRITIC_MAPS = ('robot', 'goal of some robot (1/2 each, capped at 1)', 'robot that cannot move',
               'this robot', "this robot's goal")


def critic_state_size(store: Any) -> int:
    """Return the length of :func:`critic_state` for a store."""
    return len(CRITIC_MAPS) * store.rows * store.cols


def critic_state(twin: FleetTwin) -> np.ndarray:
    """Return each robot's critic state ``(N, len(CRITIC_MAPS) * cells)`` (training only).

    The whole store as the central critic sees it (:data:`CRITIC_MAPS`): where
    every robot stands, which cells are goals, which robots cannot move, and
    this robot's own cell and goal. The actor never sees it.
    """
    n, size = twin.n, twin.store.rows * twin.store.cols
    shared = np.zeros((3, size), dtype=np.float32)
    shared[0, twin.pos] = 1.0
    has = twin.goal >= 0
    np.add.at(shared[1], twin.goal[has], 0.5)
    np.minimum(shared[1], 1.0, out=shared[1])
    shared[2, twin.pos[twin.frozen()]] = 1.0
    own = np.zeros((n, 2, size), dtype=np.float32)
    own[np.arange(n), 0, twin.pos] = 1.0
    own[np.flatnonzero(has), 1, twin.goal[has]] = 1.0
    return np.concatenate([np.broadcast_to(shared.ravel(), (n, 3 * size)),
                           own.reshape(n, 2 * size)], axis=1)


class ActorSlice(BaseFeaturesExtractor):
    """The actor's features: the first ``stop`` numbers of the observation (its own view)."""

    def __init__(self, observation_space: Box, stop: int) -> None:
        super().__init__(observation_space, features_dim=int(stop))
        self.stop = int(stop)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """Return the actor's part of a batch of observations."""
        return obs[:, :self.stop]


class _SplitMlp(nn.Module):
    """``policy_net`` on the actor's features, ``value_net`` on the critic's (SB3's layout)."""

    def __init__(self, pi_dim: int, vf_dim: int, pi_arch: Sequence[int], vf_arch: Sequence[int],
                 activation_fn: type[nn.Module]) -> None:
        super().__init__()

        def stack(dim: int, arch: Sequence[int]) -> nn.Sequential:
            layers: list[nn.Module] = []
            for h in arch:
                layers += [nn.Linear(dim, int(h)), activation_fn()]
                dim = int(h)
            return nn.Sequential(*layers)

        self.policy_net, self.value_net = stack(pi_dim, pi_arch), stack(vf_dim, vf_arch)
        self.latent_dim_pi = int(pi_arch[-1]) if pi_arch else pi_dim
        self.latent_dim_vf = int(vf_arch[-1]) if vf_arch else vf_dim

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Not used: the features are not shared."""
        raise TypeError('the central-critic policy has separate actor and critic features')

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        """Return the actor's latent."""
        return self.policy_net(features)

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        """Return the critic's latent."""
        return self.value_net(features)


class CentralCriticPolicy(MaskableActorCriticPolicy):
    """MaskablePPO's policy with the actor on the robot's view and the critic on everything.

    Args:
        actor_obs: how many leading observation numbers the actor sees
            (:attr:`FleetVecEnv.actor_obs_size`).
        critic_arch: hidden layers of the critic.
        Everything else as ``MaskableActorCriticPolicy`` (``net_arch``: the actor's layers).
    """

    def __init__(self, *args: Any, actor_obs: int, critic_arch: Sequence[int] = (256, 256),
                 **kwargs: Any) -> None:
        self.actor_obs = int(actor_obs)
        self.critic_arch = [int(h) for h in critic_arch]
        kwargs.update(share_features_extractor=False, features_extractor_class=ActorSlice,
                      features_extractor_kwargs={'stop': self.actor_obs})
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        self.vf_features_extractor = FlattenExtractor(self.observation_space)
        arch = self.net_arch['pi'] if isinstance(self.net_arch, dict) else self.net_arch
        self.mlp_extractor = _SplitMlp(self.actor_obs, int(self.observation_space.shape[0]),
                                       arch, self.critic_arch, self.activation_fn)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        for k in ('share_features_extractor', 'features_extractor_class',
                  'features_extractor_kwargs'):
            data.pop(k, None)
        data.update(actor_obs=self.actor_obs, critic_arch=self.critic_arch)
        return data


def observe(twin: FleetTwin, env: FleetParallelEnv) -> tuple[np.ndarray, np.ndarray]:
    """Return every robot's observation and action mask for a twin (the env's own code)."""
    return env.observe_twin(twin)


class PolicyPlanner(FleetPolicyPlanner):
    """An in-memory SB3 policy (e.g. during training) as a fleet planner.

    The same decisions, mask and override count as the shipped planner
    (:class:`darkstore_picker.fleet_policy.FleetPolicyPlanner`, which this
    subclasses); only the logits come from ``model.policy`` in torch.

    Args:
        model: a MaskablePPO model (or anything with ``policy.get_distribution`` and
            ``observation_space``).
        deterministic, masked, seed: as :class:`FleetPolicyPlanner`.
        shield: as :class:`FleetPolicyPlanner`, but ``'mask'`` by default: at training
            time the network's own conflicts are what is measured, not PIBT's answer.
        window, sight, intent, dwell_wants, sequential: the observation's view radius,
            line of sight, intent steps, dwell wants and sequential decisions used in
            training.
    """

    def __init__(self, model: Any, deterministic: bool = False, masked: bool = True,
                 seed: int = 0, window: int = 2, shield: str = 'mask', sight: int = 0,
                 intent: int = 0, dwell_wants: bool = False, sequential: bool = False) -> None:
        if shield not in SHIELDS:
            raise PolicyError(f'shield must be one of {", ".join(SHIELDS)}, got {shield!r}')
        self.shield = shield
        self.model = model
        self.window, self.sight, self.intent = int(window), int(sight), int(intent)
        self.dwell_wants = bool(dwell_wants)
        self.sequential = bool(sequential)
        self.obs_size = int(getattr(model.policy, 'actor_obs', model.observation_space.shape[0]))
        expected = fleet_observation_size(self.window, self.sight, self.intent, self.sequential)
        if self.obs_size != expected:
            raise PolicyError(f'the model observes {self.obs_size} features; the fleet '
                              f'observation with window {self.window}, sight '
                              f'{self.sight} and intent {self.intent} has {expected}')
        self.deterministic, self.masked, self.seed = bool(deterministic), bool(masked), int(seed)
        self.temperature = 1.0     # as trained
        self.lookahead, self.rollouts = 0, 2   # no look-ahead: what the network does is measured
        self.lookahead_overrides = self.lookahead_ticks = 0
        self.env = None
        self.decisions = 0
        self.overrides = 0
        self.mask_overrides = 0
        self.shield_overrides = 0
        self.idle_waits = 0

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """Return the policy's action logits ``(N, 5)`` for observations ``(N, dim)``."""
        with torch.no_grad():
            t = torch.as_tensor(obs, dtype=torch.float32)
            full = int(self.model.observation_space.shape[0])
            if full > t.shape[1]:     # a central critic's state: the actor never reads it
                t = torch.nn.functional.pad(t, (0, full - t.shape[1]))
            dist = self.model.policy.get_distribution(t)
            return dist.distribution.logits.numpy().astype(np.float64)


class SequentialMaskablePPO(MaskablePPO):
    """MaskablePPO whose rollouts decide the robots in priority order (``sequential`` envs).

    :meth:`FleetVecEnv.decide_in_waves` replaces the rollout's one policy pass: within
    each env, robots decide wave by wave and each sees the next cells of those before
    it; the buffer stores each robot's observation as it saw it at its turn, so PPO's
    update recomputes the same log-probabilities. The time-limit bootstrap values an
    ending episode's last state with its commitment channel filled the same way
    (:attr:`FleetVecEnv.terminal_decider`). Everything else is MaskablePPO's
    ``collect_rollouts`` (sb3-contrib 2.x).
    """

    def _draws_rng(self) -> np.random.Generator:
        if getattr(self, '_draws', None) is None:
            self._draws = np.random.default_rng(self.seed)
        return self._draws

    def _draw(self, rows: np.ndarray, masks: np.ndarray) -> np.ndarray:
        """Sample actions for observation rows: Gumbel-max over the actor's masked logits."""
        with torch.no_grad():
            lg = actor_logits(self.policy, obs_as_tensor(rows, self.device)).cpu().numpy()
        z = np.where(masks, lg + self._draws_rng().gumbel(size=lg.shape), -np.inf)
        return np.argmax(z, axis=1)

    def _decide_terminal(self, env: FleetParallelEnv, rows: np.ndarray, masks: np.ndarray
                         ) -> None:
        decide_in_waves(env, rows, lambda robots, r: self._draw(r, masks[robots]))

    def _decide(self, venv: FleetVecEnv, obs: np.ndarray, masks: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, Any, Any]:
        """Return the filled observations, the actions, their values and log-probabilities.

        Each wave needs only the actor: its masked logits and a Gumbel-max draw (an exact
        sample of the masked softmax, from a generator seeded by the model's seed). One
        ``evaluate_actions`` pass over the filled observations then gives the buffer its
        values and log-probabilities.
        """
        filled, actions = venv.decide_in_waves(
            obs, lambda idx, rows: self._draw(rows, masks[idx]))
        with torch.no_grad():
            values, log_probs, _ = self.policy.evaluate_actions(
                obs_as_tensor(filled, self.device), torch.as_tensor(actions),
                action_masks=masks)
        return filled, actions, values, log_probs

    def collect_rollouts(self, env: Any, callback: Any, rollout_buffer: Any,
                         n_rollout_steps: int, use_masking: bool = True) -> bool:
        """Fill ``rollout_buffer`` as MaskablePPO does, the robots deciding in waves."""
        assert self._last_obs is not None, 'No previous observation was provided'
        venv = env.unwrapped
        if not isinstance(venv, FleetVecEnv):
            raise TypeError('sequential rollouts need a FleetVecEnv')
        venv.terminal_decider = self._decide_terminal
        self.policy.set_training_mode(False)
        n_steps = 0
        rollout_buffer.reset()
        callback.on_rollout_start()
        while n_steps < n_rollout_steps:
            action_masks = get_action_masks(env)
            filled, actions, values, log_probs = self._decide(venv, self._last_obs,
                                                              action_masks)
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
            self._update_info_buffer(infos, dones)
            n_steps += 1
            actions = actions.reshape(-1, 1)
            for idx, done in enumerate(dones):
                if (done and infos[idx].get('terminal_observation') is not None
                        and infos[idx].get('TimeLimit.truncated', False)):
                    terminal_obs = self.policy.obs_to_tensor(
                        infos[idx]['terminal_observation'])[0]
                    with torch.no_grad():
                        terminal_value = self.policy.predict_values(terminal_obs)[0]
                    rewards[idx] += self.gamma * terminal_value
            rollout_buffer.add(filled, actions, rewards, self._last_episode_starts, values,
                               log_probs, action_masks=action_masks)
            self._last_obs = new_obs
            self._last_episode_starts = dones
        # the last value as the robots see the state at their turn (the draws are
        # discarded; the env does not step)
        _, _, values, _ = self._decide(venv, new_obs, get_action_masks(env))
        rollout_buffer.compute_returns_and_advantage(last_values=values, dones=dones)
        callback.on_rollout_end()
        return True
