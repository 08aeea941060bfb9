"""reset(options={"arena": "generated", ...}): the arena `spark-rover arena generate` writes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import spark_rover.gym  # noqa: F401  (registers the ids)

UNIFORM = np.full(3, 1.0 / 3.0, dtype=np.float32)


def steps(env, n: int) -> list[np.ndarray]:
    out = []
    for _ in range(n):
        obs, _, term, trunc, _ = env.step(UNIFORM)
        out.append(obs)
        if term or trunc:
            obs, _ = env.reset()
    return out


def test_generated_arena_is_the_cli_s(cli, tmp_path):
    """The option's arena is the file `arena generate` writes: the same observations."""
    path = tmp_path / "a.ron"
    cli("arena", "generate", "--seed", "5", "--out", str(path))
    from_file = gym.make("SparkRover/Spark-v0", arena=str(path))
    obs_file, _ = from_file.reset(seed=3)
    generated = gym.make("SparkRover/Spark-v0")
    obs_gen, _ = generated.reset(seed=3, options={"arena": "generated", "arena_seed": 5})
    assert np.array_equal(obs_file, obs_gen)
    for a, b in zip(steps(from_file, 300), steps(generated, 300)):
        assert np.array_equal(a, b)


def test_arena_seed_changes_the_arena_and_is_deterministic():
    env = gym.make("SparkRover/Spark-v0")
    runs = []
    for arena_seed in (5, 5, 6):
        env.reset(seed=1, options={"arena": "generated", "arena_seed": arena_seed})
        runs.append(np.array(steps(env, 200)))
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])
    default = gym.make("SparkRover/Spark-v0")
    default.reset(seed=1)
    assert not np.array_equal(runs[0], np.array(steps(default, 200)))


def test_generated_options_and_their_errors():
    env = gym.make("SparkRover/Spark-v0")
    env.reset(seed=2, options={"arena": "generated", "size": (400, 250), "obstacles": 4,
                               "kind": "representation"})
    assert len(steps(env, 100)) == 100
    with pytest.raises(ValueError, match="kind"):
        env.reset(seed=2, options={"arena": "generated", "kind": "maze"})
    with pytest.raises(ValueError):
        env.reset(seed=2, options={"arena": "generated", "size": (10, 10)})
    with pytest.raises(ValueError, match="known"):
        env.reset(seed=2, options={"arena": "somewhere.ron"})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(seed=2, options={"arena": "generated", "obstacle": 3})
