# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The ``ranked_prev`` observation: the ranked one plus the previous move, env and picker alike."""

from gymnasium.utils.env_checker import check_env
import numpy as np
import pytest

from darkstore_sim.env import DarkStoreEnv
from darkstore_sim.observation import build_observation, observation_size
from darkstore_sim.store import Direction, Store


def test_ranked_prev_is_ranked_plus_a_one_hot_previous_move():
    store = Store.standard()
    slots = [3, 40, 70]
    base = build_observation('ranked', store, store.depot, slots, [False] * 3, 10)
    first = build_observation('ranked_prev', store, store.depot, slots, [False] * 3, 10)
    assert len(first) == observation_size('ranked_prev', 10) == len(base) + 4
    assert np.array_equal(first[:-4], base) and not first[-4:].any()
    after = build_observation('ranked_prev', store, store.depot, slots, [False] * 3, 10,
                              last_move=Direction.LEFT)
    assert after[-4:].tolist() == [0, 0, 0, 1]
    with pytest.raises(ValueError, match='last_move'):
        build_observation('ranked_prev', store, store.depot, slots, [False] * 3, 10,
                          last_move=Direction.WAIT)


def test_the_env_shows_the_previous_move_and_forgets_it_on_reset():
    env = DarkStoreEnv(observation='ranked_prev', n_items=3)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert not obs[-4:].any()
    obs, *_ = env.step(int(Direction.RIGHT))
    assert obs[-4:].tolist() == [0, 1, 0, 0]
    obs, *_ = env.step(int(Direction.UP))  # a collision still is the move commanded
    assert obs[-4:].tolist() == [1, 0, 0, 0]
    obs, _ = env.reset()
    assert not obs[-4:].any()
