"""The Stable-Baselines3 adapter (spark_rover.sb3), where stable-baselines3 is installed (it
needs torch; CI does not install it: docs/python.md)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")

import spark_rover.gym  # noqa: E402,F401  (registers the ids)
from spark_rover.sb3 import SparkSB3VecEnv, make_sb3_vec_env  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402


def test_same_numbers_as_dummy_vec_env():
    """SB3's DummyVecEnv over gymnasium.make envs, seeded alike: the same observations,
    rewards, dones, terminal observations and TimeLimit.truncated flags."""
    n = 4
    a = make_sb3_vec_env("SparkRover/Spark-v0", num_envs=n, max_steps=60)
    b = DummyVecEnv([lambda: gym.make("SparkRover/Spark-v0", max_steps=60)] * n)
    a.seed(5)
    b.seed(5)
    assert np.array_equal(a.reset(), b.reset())
    space = gym.spaces.Box(0, 1, (n, 3), np.float32)
    space.seed(5)
    dones = 0
    for t in range(600):
        act = space.sample()
        oa, ra, da, ia = a.step(act)
        ob, rb, db, ib = b.step(act)
        assert np.array_equal(oa, ob), f"step {t}"
        assert ra.dtype == rb.dtype and np.array_equal(ra, rb), f"step {t}"
        assert np.array_equal(da, db), f"step {t}"
        for i in range(n):
            for key in ("in_contact", "target_reached", "TimeLimit.truncated"):
                assert ia[i][key] == ib[i][key], f"step {t} env {i} {key}"
            assert np.float32(ia[i]["turn_rad"]) == np.float32(ib[i]["turn_rad"])
            if da[i]:
                assert np.array_equal(ia[i]["terminal_observation"],
                                      ib[i]["terminal_observation"])
        dones += int(da.sum())
    assert dones >= n * 9


def test_ppo_learns_a_few_steps_on_16_envs():
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    venv = make_sb3_vec_env("SparkRover/Spark-v0", num_envs=16)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=128, n_epochs=2, seed=1,
                device="cpu")
    model.learn(total_timesteps=1024)
    assert model.num_timesteps == 1024
    obs = venv.reset()
    act, _ = model.predict(obs, deterministic=True)
    assert act.shape == (16, 3)


def test_adapter_needs_same_step_autoreset():
    venv = gym.make_vec("SparkRover/Spark-v0", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ValueError, match="SAME_STEP"):
        SparkSB3VecEnv(venv)
