"""The Gymnasium environments: check_env, determinism, the CLI's trace, long runs, errors."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import spark_rover
import spark_rover.gym  # noqa: F401  (registers the ids)
from conftest import basic_trace, follow_trace

IDS = ["SparkRover/Spark-v0", "SparkRover/SparkTurn-v0"]
UNIFORM = np.full(3, 1.0 / 3.0, dtype=np.float32)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_spaces(env_id):
    env = gym.make(env_id)
    assert env.observation_space == gym.spaces.Box(-1, 1, (4,), np.float32)
    n = 3 if env_id.endswith("Spark-v0") else 1
    assert env.action_space.shape == (n,)
    assert env.action_space.dtype == np.float32


def rollout(env_id: str, seed: int, steps: int):
    """Observations, rewards and flags of `steps` steps from reset(seed), random actions from
    the action space seeded with `seed`, continuing episodes with reset()."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    rewards, ends = [], 0
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            ends += 1
            obs, _ = env.reset()
            out.append(obs)
    return np.array(out), np.array(rewards), ends


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_observations(env_id):
    a = rollout(env_id, 7, 3000)
    b = rollout(env_id, 7, 3000)
    assert np.array_equal(a[0], b[0])
    assert np.array_equal(a[1], b[1])
    assert a[2] >= 1, "no episode ended in 3000 random steps"
    c = rollout(env_id, 8, 3000)
    assert not (a[0].shape == c[0].shape and np.array_equal(a[0], c[0])), (
        "seeds 7 and 8 gave the same run"
    )


def test_reset_seed_restarts_the_world():
    env = gym.make("SparkRover/Spark-v0")
    first, _ = env.reset(seed=3)
    for _ in range(50):
        env.step(UNIFORM)
    again, _ = env.reset(seed=3)
    assert np.array_equal(first, again)
    assert env.unwrapped.state()["tick"] == 0


def test_uniform_modulation_is_the_cli_basic_controller(cli, tmp_path):
    """Same seed -> the same observations, turns and contacts as
    `spark-rover run --controller basic --trace`, across target findings."""
    seed, ticks = 5, 4000
    lines = basic_trace(cli, tmp_path / "t.jsonl", seed, ticks)
    found = follow_trace(gym.make("SparkRover/Spark-v0"), seed, lines, UNIFORM)
    assert found >= 2, f"only {found} targets in {ticks} ticks"


def test_reward_is_rf_of_the_new_observation():
    env = gym.make("SparkRover/Spark-v0")
    env.reset(seed=1)
    for _ in range(300):
        obs, r, term, trunc, info = env.step(np.array([0.1, 0.6, 0.3], np.float32))
        want = spark_rover.reward_rf(info["turn_rad"], *map(float, obs))
        assert r == pytest.approx(want, rel=1e-6, abs=1e-9)
        assert r <= 0.0
        if term or trunc:
            env.reset()


def test_modulation_is_projected_onto_the_simplex():
    """Any action is projected: (3, 3, 3) acts as the uniform modulation."""
    a, b = gym.make("SparkRover/Spark-v0"), gym.make("SparkRover/Spark-v0")
    a.reset(seed=2)
    b.reset(seed=2)
    for _ in range(200):
        oa = a.step(UNIFORM)
        ob = b.step(np.full(3, 3.0, np.float32))
        assert np.array_equal(oa[0], ob[0]) and oa[1] == ob[1]


def test_ten_thousand_steps():
    env = gym.make("SparkRover/Spark-v0")
    obs, _ = env.reset(seed=11)
    env.action_space.seed(11)
    terminated = truncated = 0
    for _ in range(10_000):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert np.isfinite(r)
        terminated += term
        truncated += trunc
        if term or trunc:
            obs, _ = env.reset()
    assert terminated >= 1
    assert env.unwrapped.state()["tick"] <= 10_000


def test_truncated_at_the_cap():
    env = gym.make("SparkRover/Spark-v0", max_steps=5)
    env.reset(seed=0)
    flags = [env.step(np.array([1.0, 0.0, 0.0], np.float32))[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]


def test_render_rgb_array():
    env = gym.make("SparkRover/Spark-v0", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    before = img.copy()
    for _ in range(20):
        env.step(UNIFORM)
    assert not np.array_equal(before, env.render()), "the rover did not move in the image"


def test_bad_input_raises_python_exceptions():
    with pytest.raises(ValueError, match="arena"):
        gym.make("SparkRover/Spark-v0", arena="no/such/arena.ron")
    with pytest.raises(ValueError, match="unknown key"):
        gym.make("SparkRover/Spark-v0", world_params={"no_such": 1})
    with pytest.raises(ValueError):
        gym.make("SparkRover/Spark-v0", action="fly")
    with pytest.raises(ValueError):
        gym.make("SparkRover/Spark-v0", max_steps=0)
    env = gym.make("SparkRover/Spark-v0")
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped._core.step(UNIFORM)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="components"):
        env.step(np.zeros(2, np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 1], np.float32))
    with pytest.raises(ValueError):
        env.step("abc")


def test_skip_target_in_the_testing_arena():
    env = gym.make("SparkRover/Spark-v0", arena=spark_rover.gym.TESTING_ARENA, max_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        obs, _, _, trunc, _ = env.step(UNIFORM)
    assert trunc
    assert env.unwrapped.skip_target()
    nxt, _ = env.reset()
    assert np.array_equal(nxt[:3], obs[:3]), "the rover did not stay where it was"
    assert nxt[3] != obs[3], "the phase should point at the next target"
    learning = gym.make("SparkRover/Spark-v0")
    learning.reset(seed=0)
    assert not learning.unwrapped.skip_target()


def test_sync_vector_env_batches_the_info():
    """SyncVectorEnv batches each info key into one array typed by the first env's value: with
    `target_reached` None in some envs and a number in others it raised TypeError (seed 1,
    4 envs, uniform modulation: at step 391). It is an int, -1 when no target was reached."""
    env = gym.make_vec("SparkRover/Spark-v0", num_envs=4, vectorization_mode="sync")
    env.reset(seed=1)
    actions = np.tile(UNIFORM, (4, 1))
    reached = 0
    for _ in range(1000):
        _, _, term, _, info = env.step(actions)
        if "target_reached" not in info:  # every env on its autoreset step (reset info: {})
            assert not term.any()
            continue
        assert info["target_reached"].dtype == np.int64
        seen = info["_target_reached"]  # False on an env's autoreset step
        assert np.all((info["target_reached"][seen] >= 0) == term[seen])
        assert not term[~seen].any()
        reached += int(term.sum())
    assert reached >= 8, f"only {reached} targets in 4 x 1000 steps"
