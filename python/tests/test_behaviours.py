"""The environments' behaviour set (`behaviours=[...]`): the default is the chapter's three, a
set of N gives an N-wide modulation, a weight on one behaviour is that behaviour in any set,
`wander` is seeded by the episode's seed, the vector env takes the same set, bad sets raise."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import spark_rover.gym  # noqa: F401  (registers the ids)
from conftest import basic_trace, follow_trace

CHAPTER = ["optomotor", "avoidance", "phonotaxis"]
FOUR = CHAPTER + ["anti-phonotaxis"]
KNOWN = "known: optomotor, avoidance, phonotaxis, wander, anti-phonotaxis"


def run(env, seed, actions):
    """Observations, rewards, flags and info of stepping `env` from reset(seed) with each
    action in turn, continuing the world with reset() when an episode ends."""
    obs, _ = env.reset(seed=seed)
    out = [(obs, 0.0, False, False, {})]
    for a in actions:
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            out.append((env.reset()[0], 0.0, False, False, {}))
    return out


def assert_same_run(a, b):
    assert len(a) == len(b)
    for t, (x, y) in enumerate(zip(a, b)):
        assert np.array_equal(x[0], y[0]), f"step {t}: obs {x[0]} != {y[0]}"
        assert x[1:4] == y[1:4], f"step {t}"
        assert x[4] == y[4], f"step {t}: info"


def test_the_default_is_the_chapters_three():
    """No `behaviours`, the chapter's list and its comma-separated string are one env, number
    for number."""
    default = gym.make("SparkRover/Spark-v0")
    assert default.unwrapped.behaviours == CHAPTER
    assert default.action_space == gym.spaces.Box(0, 1, (3,), np.float32)
    default.action_space.seed(4)
    actions = [default.action_space.sample() for _ in range(1500)]
    want = run(default, 4, actions)
    for given in (CHAPTER, "optomotor, avoidance,phonotaxis", tuple(CHAPTER)):
        env = gym.make("SparkRover/Spark-v0", behaviours=given)
        assert env.unwrapped.behaviours == CHAPTER
        assert_same_run(run(env, 4, actions), want)


def test_four_behaviours_give_a_four_wide_action():
    env = gym.make("SparkRover/Spark-v0", behaviours=FOUR, render_mode="rgb_array")
    assert env.unwrapped.behaviours == FOUR
    assert env.action_space == gym.spaces.Box(0, 1, (4,), np.float32)
    assert env.observation_space == gym.spaces.Box(-1, 1, (4,), np.float32)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="4"):
        env.step(np.full(3, 1 / 3, np.float32))
    obs, r, term, trunc, info = env.step(np.full(4, 0.25, np.float32))
    assert env.observation_space.contains(obs) and r <= 0.0
    assert set(info) == {"in_contact", "turn_rad", "target_reached"}


@pytest.mark.parametrize(
    "mix, steps", [((0.0, 0.0, 1.0), 200), ((0.25, 0.5, 0.25), 2500)],
)
def test_a_zero_weight_behaviour_changes_nothing(mix, steps):
    """(0, 0, 1, 0) in the four-behaviour set (pure phonotaxis) is the default env's
    (0, 0, 1): the same world, the same trajectory; so is a mix of the three with 0 on
    anti-phonotaxis, across target findings."""
    a = run(gym.make("SparkRover/Spark-v0"), 9, [np.array(mix, np.float32)] * steps)
    b = run(
        gym.make("SparkRover/Spark-v0", behaviours=FOUR), 9,
        [np.array(mix + (0.0,), np.float32)] * steps,
    )
    assert_same_run(a, b)
    if steps > 1000:
        assert sum(s[2] for s in a) >= 2, f"the mix found fewer than 2 targets in {steps} steps"


def test_anti_phonotaxis_turns_away():
    """All weight on anti-phonotaxis: the first turn is phonotaxis's, negated, and the run
    is another."""
    steps = 200
    toward = run(gym.make("SparkRover/Spark-v0"), 9, [np.array([0, 0, 1], np.float32)] * steps)
    away = run(
        gym.make("SparkRover/Spark-v0", behaviours=FOUR), 9,
        [np.array([0, 0, 0, 1], np.float32)] * steps,
    )
    assert np.array_equal(toward[0][0], away[0][0])
    assert toward[1][4]["turn_rad"] != 0.0
    assert away[1][4]["turn_rad"] == -toward[1][4]["turn_rad"]
    assert not all(np.array_equal(x[0], y[0]) for x, y in zip(toward, away))


def test_wander_is_seeded_by_the_episode_seed():
    env = gym.make("SparkRover/Spark-v0", behaviours=["wander"])
    assert env.action_space.shape == (1,)
    one = np.ones(1, np.float32)
    a = run(env, 3, [one] * 300)
    b = run(gym.make("SparkRover/Spark-v0", behaviours="wander"), 3, [one] * 300)
    assert_same_run(a, b)
    c = run(env, 4, [one] * 300)
    turns = [s[4]["turn_rad"] for s in a if s[4]]
    assert turns != [s[4]["turn_rad"] for s in c if s[4]], "seeds 3 and 4 wandered alike"
    limit = env.unwrapped._core.max_turn_rad
    assert len(set(turns)) > 100 and all(abs(t) <= limit for t in turns)


def test_a_set_with_wander_is_the_cli_basic_controller(cli, tmp_path):
    """The uniform mix of a four-behaviour set with wander is `spark-rover run --controller
    basic --behaviours ... --seed s`: the same observations, turns and contacts."""
    seed, ticks, names = 5, 2000, "optomotor,avoidance,phonotaxis,wander"
    lines = basic_trace(cli, tmp_path / "t.jsonl", seed, ticks, "--behaviours", names)
    env = gym.make("SparkRover/Spark-v0", behaviours=names)
    follow_trace(env, seed, lines, np.full(4, 0.25, np.float32))


@pytest.mark.parametrize(
    "bad, says",
    [
        (["optomotor", "homing"], 'unknown behaviour "homing"'),
        (["wander", "wander"], "twice"),
        ([], "at least one"),
        ("", "behaviour name"),
        ("phonotaxis,,wander", "behaviour name"),
        (3, "a list of names"),
        ([1, 2], "a list of names"),
    ],
)
def test_a_bad_set_raises_naming_the_known_behaviours(bad, says):
    for make in (
        lambda: gym.make("SparkRover/Spark-v0", behaviours=bad),
        lambda: gym.make_vec("SparkRover/Spark-v0", num_envs=2, behaviours=bad),
    ):
        with pytest.raises(ValueError, match=says) as e:
            make()
        assert KNOWN in str(e.value)


def test_the_turn_action_takes_no_set():
    for make in (
        lambda b: gym.make("SparkRover/SparkTurn-v0", behaviours=b),
        lambda b: gym.make_vec("SparkRover/SparkTurn-v0", num_envs=2, behaviours=b),
    ):
        with pytest.raises(ValueError, match="only apply to the modulation action"):
            make(["wander"])
        with pytest.raises(ValueError, match="only apply to the modulation action"):
            make(CHAPTER)
        env = make(None)
        assert env.unwrapped.behaviours is None
    turn = gym.make("SparkRover/SparkTurn-v0")
    assert turn.action_space.shape == (1,)


@pytest.mark.parametrize("threads", [1, 2])
def test_each_vector_env_is_the_single_env_with_the_set(threads):
    """Every env of the native vector env weighs the set: env i is the single env with the
    set reset with seed 11 + i (its wander drawn from that seed), stepped with env i's
    actions; Gymnasium's SyncVectorEnv over the single envs gives the same numbers."""
    n, names = 6, ["wander", "phonotaxis", "avoidance", "anti-phonotaxis"]
    env = gym.make_vec(
        "SparkRover/Spark-v0", num_envs=n, vectorization_mode="vector_entry_point",
        behaviours=names, max_steps=40, num_threads=threads,
    )
    assert env.unwrapped.behaviours == names
    assert env.single_action_space == gym.spaces.Box(0, 1, (4,), np.float32)
    assert env.action_space.shape == (n, 4)
    ref = gym.make_vec(
        "SparkRover/Spark-v0", num_envs=n, vectorization_mode="sync",
        behaviours=names, max_steps=40,
    )
    obs, _ = env.reset(seed=11)
    assert np.array_equal(obs, ref.reset(seed=11)[0])
    singles = [
        gym.make("SparkRover/Spark-v0", behaviours=names, max_steps=40).unwrapped
        for _ in range(n)
    ]
    for i, s in enumerate(singles):
        assert np.array_equal(obs[i], s.reset(seed=11 + i)[0])
    with pytest.raises(ValueError):
        env.step(np.full((n, 3), 1 / 3, np.float32))
    env.action_space.seed(11)
    ended = [False] * n
    for t in range(300):
        act = env.action_space.sample()
        obs, rew, term, trunc, info = env.step(act)
        r_obs, r_rew, r_term, r_trunc, _ = ref.step(act)
        assert np.array_equal(obs, r_obs) and np.array_equal(rew, r_rew), f"step {t}"
        assert np.array_equal(term, r_term) and np.array_equal(trunc, r_trunc), f"step {t}"
        for i, s in enumerate(singles):
            where = f"step {t} env {i}"
            if ended[i]:
                assert np.array_equal(obs[i], s.reset()[0]), where
                ended[i] = False
                continue
            o, r, te, tr, inf = s.step(act[i])
            assert np.array_equal(obs[i], o) and rew[i] == r, where
            assert info["turn_rad"][i] == np.float32(inf["turn_rad"]), where
            ended[i] = te or tr
