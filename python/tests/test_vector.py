"""The native vector env: make_vec, SyncVectorEnv's numbers, the autoreset modes, seeding,
thread counts, render, Gymnasium's vector wrappers, errors.

Gymnasium 1.x ships no checker for vector envs (utils.env_checker.check_env takes a single
Env), so the reference here is Gymnasium's own SyncVectorEnv over the single envs: same seeds
and actions must give the same observations, rewards, flags and info, step for step."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, AsyncVectorEnv, SyncVectorEnv

import spark_rover.gym  # noqa: F401  (registers the ids)
from spark_rover.vector import SparkVectorEnv

IDS = ["SparkRover/Spark-v0", "SparkRover/SparkTurn-v0"]
MODES = [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP]


def native(env_id="SparkRover/Spark-v0", n=4, **kw):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)


def sync(env_id="SparkRover/Spark-v0", n=4, mode=AutoresetMode.NEXT_STEP, **kw):
    return gym.make_vec(
        env_id, num_envs=n, vectorization_mode="sync",
        vector_kwargs={"autoreset_mode": mode}, **kw,
    )


def random_actions(env, seed, steps):
    env.action_space.seed(seed)
    return [env.action_space.sample() for _ in range(steps)]


def same_info(a: dict, b: dict, where: str):
    """Every key b reports (mask True) a reports with the same value; a key b lacks is one
    whose mask is all False in a (SyncVectorEnv omits a key no env reported)."""
    for key in a:
        if not key.startswith("_") and key not in b:
            assert not a[f"_{key}"].any(), f"{where}: {key} reported, SyncVectorEnv has none"
    for key, value in b.items():
        if key.startswith("_"):
            continue
        mask = b[f"_{key}"]
        assert np.array_equal(a[f"_{key}"], mask), f"{where}: mask _{key}"
        if key == "final_obs":
            for i in np.flatnonzero(mask):
                assert np.array_equal(a[key][i], value[i]), f"{where}: final_obs[{i}]"
        elif key == "final_info":
            same_info(a[key], value, f"{where} final_info")
        else:
            assert np.array_equal(np.asarray(a[key])[mask], np.asarray(value)[mask]), (
                f"{where}: {key}"
            )


@pytest.mark.parametrize("env_id", IDS)
def test_make_vec_gives_the_native_vector_env(env_id):
    for env in (native(env_id, 16), gym.make_vec(env_id, num_envs=16)):
        assert isinstance(env, SparkVectorEnv)
        assert not isinstance(env, (SyncVectorEnv, AsyncVectorEnv))
        assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        assert env.num_envs == 16
        assert env.single_observation_space == gym.spaces.Box(-1, 1, (4,), np.float32)
        assert env.single_action_space == gym.make(env_id).action_space
        assert env.observation_space.shape == (16, 4)
        assert env.action_space.shape == (16, env.single_action_space.shape[0])
    assert isinstance(sync(env_id), SyncVectorEnv)


def test_two_resets_with_seed_11_give_identical_batches():
    a, b = native(n=16), native(n=16)
    oa, ia = a.reset(seed=11)
    ob, ib = b.reset(seed=11)
    assert np.array_equal(oa, ob) and ia == ib == {}
    again, _ = a.reset(seed=11)
    assert np.array_equal(oa, again)
    for act in random_actions(a, 11, 500):
        ra, rb = a.step(act), b.step(act)
        for x, y in zip(ra[:4], rb[:4]):
            assert np.array_equal(x, y)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("env_id", IDS)
def test_same_numbers_as_sync_vector_env(env_id, mode):
    """Random actions, 5 envs, 2000 steps: obs, reward, flags and info equal SyncVectorEnv's
    over gymnasium.make, across many autoresets (targets reached, 150-step truncations)."""
    n = 5
    a = native(env_id, n, autoreset_mode=mode, max_steps=150)
    b = sync(env_id, n, mode, max_steps=150)
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    assert np.array_equal(oa, ob)
    ends = 0
    for t, act in enumerate(random_actions(a, 3, 2000)):
        ra, rb = a.step(act), b.step(act)
        for name, x, y in zip(("obs", "reward", "terminated", "truncated"), ra, rb):
            assert x.shape == y.shape and np.array_equal(x, y), f"step {t}: {name}"
        assert ra[0].dtype == np.float32 and ra[1].dtype == np.float64
        same_info(ra[4], rb[4], f"step {t}")
        ends += int((ra[2] | ra[3]).sum())
    assert ends >= 5 * 10, f"only {ends} episodes ended"


def test_next_step_autoreset():
    """max_steps=5: step 5 truncates; step 6 ignores the action, does not step the world and
    returns the reset observation, reward 0, flags False, no info; step 7 steps again."""
    env = native(n=3, max_steps=5)
    env.reset(seed=0)
    act = np.full((3, 3), 1 / 3, np.float32)
    for _ in range(4):
        _, _, term, trunc, _ = env.step(act)
        assert not (term.any() or trunc.any())
    obs5, _, term, trunc, info = env.step(act)
    assert trunc.all() and not term.any() and info["_in_contact"].all()
    ticks = [env.state(i)["tick"] for i in range(3)]
    assert ticks == [5, 5, 5]
    single = gym.make("SparkRover/Spark-v0", max_steps=5)
    single.reset(seed=1)
    for _ in range(5):
        single.step(act[1])
    want, _ = single.reset()  # the single env's reset(): the same world continued
    obs6, rew, term, trunc, info = env.step(np.full((3, 3), np.float32(0.9)))
    assert np.array_equal(obs6[1], want)
    assert np.array_equal(rew, np.zeros(3)) and not term.any() and not trunc.any()
    assert not info["_in_contact"].any() and not info["_turn_rad"].any()
    assert [env.state(i)["tick"] for i in range(3)] == ticks
    assert [env.state(i)["steps"] for i in range(3)] == [0, 0, 0]
    _, _, _, _, info = env.step(act)
    assert [env.state(i)["tick"] for i in range(3)] == [6, 6, 6]
    assert info["_in_contact"].all()


def test_same_step_autoreset():
    env = native(n=3, max_steps=5, autoreset_mode="SameStep")
    assert env.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    env.reset(seed=0)
    act = np.full((3, 3), 1 / 3, np.float32)
    for _ in range(4):
        _, _, _, _, info = env.step(act)
        assert "final_obs" not in info
    obs, _, term, trunc, info = env.step(act)
    assert trunc.all()
    assert info["_final_obs"].all() and info["_final_info"].all()
    assert not info["_in_contact"].any()  # the step's info is in final_info
    assert info["final_info"]["_in_contact"].all()
    assert [env.state(i)["steps"] for i in range(3)] == [0, 0, 0]
    single = gym.make("SparkRover/Spark-v0", max_steps=5)
    single.reset(seed=2)
    for _ in range(5):
        last = single.step(act[2])[0]
    assert np.array_equal(info["final_obs"][2], last)
    assert np.array_equal(obs[2], single.reset()[0])
    env.step(act)
    assert [env.state(i)["tick"] for i in range(3)] == [6, 6, 6]


def test_disabled_autoreset_and_reset_mask():
    env = native(n=3, max_steps=3, autoreset_mode=AutoresetMode.DISABLED)
    env.reset(seed=0)
    act = np.full((3, 3), 1 / 3, np.float32)
    for _ in range(3):
        _, _, _, trunc, _ = env.step(act)
    assert trunc.all()
    with pytest.raises(RuntimeError, match="reset_mask"):
        env.step(act)
    env.reset(options={"reset_mask": np.array([True, False, True])})
    with pytest.raises(RuntimeError, match="env 1"):
        env.step(act)
    before = env.state(1)["tick"]
    obs, _ = env.reset(seed=[7, None, 9], options={"reset_mask": np.ones(3, bool)})
    assert env.state(0)["tick"] == 0 and env.state(2)["tick"] == 0
    assert env.state(1)["tick"] == before  # no seed: the same world, continued
    first = gym.make("SparkRover/Spark-v0").reset(seed=9)[0]
    assert np.array_equal(obs[2], first)
    env.step(act)
    for bad in ([True, False, True], np.array([1, 0, 1]), np.zeros(3, bool), np.ones(2, bool)):
        with pytest.raises(ValueError, match="reset_mask"):
            env.reset(options={"reset_mask": bad})


def test_seeding_rule():
    """reset(seed=s): env i is the single env reset with seed s + i; a list seeds each env."""
    n = 4
    env = native(n=n)
    obs, _ = env.reset(seed=100)
    acts = random_actions(env, 5, 300)
    got = [env.step(a)[0] for a in acts]
    for i in range(n):
        single = gym.make("SparkRover/Spark-v0")
        o, _ = single.reset(seed=100 + i)
        assert np.array_equal(obs[i], o)
        for t, a in enumerate(acts[:150]):
            o, _, term, trunc, _ = single.step(a[i])
            assert np.array_equal(got[t][i], o), f"env {i} step {t}"
            if term or trunc:
                break
    listed, _ = native(n=n).reset(seed=[100, 101, 102, 103])
    assert np.array_equal(listed, obs)
    # No seed: a fresh world the first time, then the same world continued.
    env = native(n=2)
    env.reset()
    for _ in range(10):
        env.step(np.full((2, 3), 1 / 3, np.float32))
    env.reset()
    assert [env.state(i)["tick"] for i in range(2)] == [10, 10]
    env.reset(options={"new_world": True})
    assert [env.state(i)["tick"] for i in range(2)] == [0, 0]


def test_same_numbers_at_any_thread_count():
    runs = []
    for threads in (1, 2, 3):
        env = native(n=7, num_threads=threads, max_steps=50)
        env.reset(seed=21)
        out = [env.step(a) for a in random_actions(env, 21, 600)]
        runs.append(out)
    default = native(n=7, max_steps=50)
    default.reset(seed=21)
    runs.append([default.step(a) for a in random_actions(default, 21, 600)])
    for other in runs[1:]:
        for t, (x, y) in enumerate(zip(runs[0], other)):
            for k in range(4):
                assert np.array_equal(x[k], y[k]), f"step {t}"


def test_render_gives_the_n_frames():
    env = native(n=3, render_mode="rgb_array")
    env.reset(seed=4)
    frames = env.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    for i, f in enumerate(frames):
        single = gym.make("SparkRover/Spark-v0", render_mode="rgb_array")
        single.reset(seed=4 + i)
        assert f.dtype == np.uint8 and np.array_equal(f, single.render())
    assert native(n=2).render() is None


def test_gymnasium_vector_wrappers():
    """Gymnasium's vector wrappers read the info and the autoreset mode."""
    env = gym.wrappers.vector.RecordEpisodeStatistics(native(n=4, max_steps=40))
    env.reset(seed=0)
    episodes = 0
    for act in random_actions(env, 0, 400):
        _, _, term, trunc, info = env.step(act)
        if "episode" in info:
            done = info["_episode"]
            assert np.array_equal(done, term | trunc)
            assert np.all(info["episode"]["l"][done] <= 40)
            episodes += int(done.sum())
    assert episodes >= 4 * 9
    lists = gym.wrappers.vector.DictInfoToList(native(n=2))
    lists.reset(seed=0)
    _, _, _, _, infos = lists.step(np.full((2, 3), 1 / 3, np.float32))
    assert len(infos) == 2 and set(infos[0]) == {"in_contact", "turn_rad", "target_reached"}


def test_bad_input_raises_python_exceptions():
    with pytest.raises(ValueError, match="arena"):
        native(arena="no/such/arena.ron")
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="num_envs"):
            SparkVectorEnv(num_envs=bad)
    with pytest.raises(ValueError, match="autoreset_mode"):
        native(autoreset_mode="sometimes")
    with pytest.raises(ValueError, match="num_threads"):
        native(num_threads=0)
    with pytest.raises(ValueError):
        native(action="fly")
    with pytest.raises(ValueError, match="unknown key"):
        native(world_params={"no_such": 1})
    env = native(n=3)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((3, 3), np.float32))
    for seed in (-1, 2**64, [1, 2], "x", [1, 2, -3]):
        with pytest.raises(ValueError, match="seed"):
            env.reset(seed=seed)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 2), np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((2, 3), np.float32))
    bad = np.full((3, 3), 0.5, np.float32)
    bad[2, 1] = np.inf
    with pytest.raises(ValueError, match="env 2.*not finite"):
        env.step(bad)
    with pytest.raises(ValueError):
        env.step("abc")
    with pytest.raises(IndexError):
        env.state(3)
    # A rejected batch steps no env.
    assert [env.state(i)["tick"] for i in range(3)] == [0, 0, 0]
    turn = native("SparkRover/SparkTurn-v0", n=2)
    turn.reset(seed=0)
    turn.step(np.zeros(2, np.float64))  # (N,) for a 1-component action is accepted


def test_skip_target_per_env():
    env = native(n=2, arena=spark_rover.gym.TESTING_ARENA, max_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        obs, _, _, trunc, _ = env.step(np.full((2, 3), 1 / 3, np.float32))
    assert trunc.all()
    assert env.skip_target(0)
    nxt, _, _, _, _ = env.step(np.full((2, 3), 1 / 3, np.float32))  # the autoreset step
    assert nxt[0][3] != obs[0][3] and nxt[1][3] == obs[1][3]


@pytest.mark.parametrize("threads", [1, 2, 5])
def test_each_env_is_the_single_env_with_its_seed(threads):
    """16 envs (several chunks per thread), every other step through step_async/step_wait:
    env i's observations, rewards, flags and info are the single env's reset with seed
    11 + i and stepped with env i's actions, its NEXT_STEP autoreset the single env's
    reset() (the same world continued)."""
    n = 16
    env = native(n=n, max_steps=40, num_threads=threads)
    obs, _ = env.reset(seed=11)
    singles = [gym.make("SparkRover/Spark-v0", max_steps=40).unwrapped for _ in range(n)]
    for i, s in enumerate(singles):
        assert np.array_equal(obs[i], s.reset(seed=11 + i)[0])
    ended = [False] * n
    resets = 0
    for t, act in enumerate(random_actions(env, 11, 300)):
        if t % 2:
            env.step_async(act)
            obs, rew, term, trunc, info = env.step_wait()
        else:
            obs, rew, term, trunc, info = env.step(act)
        for i, s in enumerate(singles):
            where = f"step {t} env {i}"
            if ended[i]:
                assert np.array_equal(obs[i], s.reset()[0]), where
                assert rew[i] == 0 and not term[i] and not trunc[i], where
                assert not info["_in_contact"][i], where
                ended[i] = False
                resets += 1
                continue
            o, r, te, tr, inf = s.step(act[i])
            assert np.array_equal(obs[i], o) and rew[i] == r, where
            assert (term[i], trunc[i]) == (te, tr), where
            assert info["_in_contact"][i] and info["in_contact"][i] == inf["in_contact"], where
            assert info["turn_rad"][i] == np.float32(inf["turn_rad"]), where
            assert info["target_reached"][i] == inf["target_reached"], where
            ended[i] = te or tr
    assert resets >= n * 5


def test_step_async_and_step_wait():
    env = native(n=4)
    env.reset(seed=2)
    act = np.full((4, 3), 1 / 3, np.float32)
    with pytest.raises(RuntimeError, match="step_async"):
        env.step_wait()
    bad = act.copy()
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match="env 1"):
        env.step_async(bad)  # rejected: starts nothing
    with pytest.raises(RuntimeError, match="step_async"):
        env.step_wait()
    env.step_async(act)
    for call in (lambda: env.step(act), lambda: env.step_async(act), lambda: env.state(0),
                 lambda: env.reset(seed=1), lambda: env.skip_target(0)):
        with pytest.raises(RuntimeError, match="pending"):
            call()
    a = env.step_wait()
    b = native(n=4)
    b.reset(seed=2)
    for x, y in zip(a[:4], b.step(act)[:4]):
        assert np.array_equal(x, y)
    assert [env.state(i)["tick"] for i in range(4)] == [1, 1, 1, 1]


def test_each_step_returns_new_arrays():
    """A step's arrays are its own: the next step does not overwrite them (a learner keeps
    the last observations while it steps, as Stable-Baselines3's rollout does)."""
    env = native(n=3)
    env.reset(seed=5)
    act = np.full((3, 3), 1 / 3, np.float32)
    first = env.step(act)
    kept = [x.copy() for x in first[:4]]
    for _ in range(5):
        nxt = env.step(act)
    for x, y, z in zip(first[:4], kept, nxt[:4]):
        assert np.array_equal(x, y) and x is not z
    assert not np.array_equal(first[0], nxt[0])
