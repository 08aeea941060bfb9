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


def vec_steps(venv, n: int) -> np.ndarray:
    a = np.tile(UNIFORM, (venv.num_envs, 1))
    return np.array([venv.step(a)[0] for _ in range(n)])


def test_vector_env_generated_arenas_are_the_single_envs():
    """Env i of the native vector env with arena_seed k is the single env with arena_seed
    k + i and seed s + i (the vector's seeding rule): the same observations, autoreset
    (NEXT_STEP) or not."""
    n = 3
    venv = gym.make_vec("SparkRover/Spark-v0", num_envs=n, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(seed=4, options={"arena": "generated", "arena_seed": 10})
    batch = vec_steps(venv, 300)
    for i in range(n):
        env = gym.make("SparkRover/Spark-v0")
        o, _ = env.reset(seed=4 + i, options={"arena": "generated", "arena_seed": 10 + i})
        assert np.array_equal(obs[i], o)
        single = []
        ended = False
        for _ in range(300):
            if ended:
                o, _ = env.reset()  # NEXT_STEP: the step after the end is the reset
                ended = False
            else:
                o, _, term, trunc, _ = env.step(UNIFORM)
                ended = term or trunc
            single.append(o)
        assert np.array_equal(batch[:, i], np.array(single)), f"env {i}"


def test_vector_env_generated_arena_defaults_lists_masks_and_errors():
    n = 2
    make = lambda: gym.make_vec("SparkRover/Spark-v0", num_envs=n,  # noqa: E731
                                vectorization_mode="vector_entry_point")
    # Without arena_seed, env i's arena seed is its episode seed s + i.
    a, b = make(), make()
    a.reset(seed=7, options={"arena": "generated"})
    b.reset(seed=7, options={"arena": "generated", "arena_seed": [7, 8]})
    assert np.array_equal(vec_steps(a, 150), vec_steps(b, 150))
    # The arena stays with the env: a plain reset(seed) keeps it, and differs from the default.
    b.reset(seed=7)
    default = make()
    default.reset(seed=7)
    kept = vec_steps(b, 150)
    assert not np.array_equal(kept, vec_steps(default, 150))
    # A masked reset gives a new arena to the masked env only.
    c = make()
    c.reset(seed=7, options={"arena": "generated"})
    c.reset(seed=[None, 8], options={"arena": "generated", "arena_seed": [0, 99],
                                     "reset_mask": np.array([False, True])})
    d = make()
    d.reset(seed=[7, 8], options={"arena": "generated", "arena_seed": [7, 99]})
    # env 0 of c continues its world, d's env 0 starts it: compare env 1 only.
    assert np.array_equal(vec_steps(c, 100)[:, 1], vec_steps(d, 100)[:, 1])
    # The render draws the generated arena (its walls differ from the default's).
    r = gym.make_vec("SparkRover/Spark-v0", num_envs=1, vectorization_mode="vector_entry_point",
                     render_mode="rgb_array")
    r.reset(seed=1)
    plain = r.render()[0]
    r.reset(seed=1, options={"arena": "generated", "size": (200, 200)})
    assert r.render()[0].shape != plain.shape or not np.array_equal(r.render()[0], plain)
    with pytest.raises(ValueError, match="kind"):
        make().reset(seed=1, options={"arena": "generated", "kind": "maze"})
    with pytest.raises(ValueError, match="arena seed for env 1"):
        make().reset(seed=1, options={"arena": "generated", "arena_seed": [1, -1]})
    with pytest.raises(ValueError, match="arena seeds"):
        make().reset(seed=1, options={"arena": "generated", "arena_seed": [1, 2, 3]})
    with pytest.raises(ValueError, match="known"):
        make().reset(seed=1, options={"arena": "x.ron"})
    with pytest.raises(ValueError, match="unknown reset options"):
        make().reset(seed=1, options={"arena": "generated", "obstacle": 3})
    with pytest.raises(ValueError):
        make().reset(seed=1, options={"arena": "generated", "size": (10, 10)})


def test_a_failed_generated_reset_changes_no_generator():
    """A reset refused for a bad option leaves the envs as they were: the next unseeded
    fresh worlds are those of an env that never saw it (single and vector env)."""
    bad = [{"arena": "generated", "size": (10, 10)}, {"arena": "generated", "kind": "maze"},
           {"arena": "generated", "size": None}, {"arena": "generated", "size": (300,)}]
    a, b = gym.make("SparkRover/Spark-v0"), gym.make("SparkRover/Spark-v0")
    a.reset(seed=1)
    b.reset(seed=1)
    for options in bad:
        with pytest.raises(ValueError):
            a.reset(options=options)
    oa, _ = a.reset(options={"new_world": True})
    ob, _ = b.reset(options={"new_world": True})
    assert np.array_equal(oa, ob)
    make = lambda: gym.make_vec("SparkRover/Spark-v0", num_envs=2,  # noqa: E731
                                vectorization_mode="vector_entry_point")
    va, vb = make(), make()
    va.reset(seed=1)
    vb.reset(seed=1)
    for options in bad:
        with pytest.raises(ValueError):
            va.reset(options=options)
    assert np.array_equal(va.reset(options={"new_world": True})[0],
                          vb.reset(options={"new_world": True})[0])
    assert np.array_equal(vec_steps(va, 50), vec_steps(vb, 50))


def test_vector_render_of_a_generated_arena_is_built_once():
    """The raster of a generated arena's world is built at its first render, not each frame:
    two renders of one state are equal, and a new arena gives a new picture."""
    r = gym.make_vec("SparkRover/Spark-v0", num_envs=1, vectorization_mode="vector_entry_point",
                     render_mode="rgb_array")
    r.reset(seed=1, options={"arena": "generated", "arena_seed": 3})
    first = r.render()[0]
    assert np.array_equal(first, r.render()[0])
    r.reset(seed=1, options={"arena": "generated", "arena_seed": 4})
    assert not np.array_equal(first, r.render()[0])
