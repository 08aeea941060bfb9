"""SPARK against PPO on the same task, the same budget of learning steps, the same test.

Task: find targets in the SPARK learning arena (SparkRover/Spark-v0: observation the scaled
front/left/right distances and target phase, action the modulation (k_o, k_a, k_p) of the
SPARK basic behaviours, reward RF 7.17 per step). Both learners get BUDGET actions in the
learning arena (targets reappear at random free places; episodes continue from where the
last target was found). Then both are frozen and tested as Table 7.3 tests: 10 targets of
`arenas/spark-testing.ron` in their numbered order, each capped at 1000 actions (a capped
target counts 1000 actions and the test moves on). Printed: actions and collisions per
target (collision = an action in contact, as Table 7.3 counts), capped targets.

- SPARK: `spark_rover.experiment_spark(seed=S, max_actions=BUDGET, test_every=BUDGET, ...)`,
  the chapter's protocol (Rust), whose report also gives the fixed (1/3 each) and random
  modulation on the same test.
- PPO: stable-baselines3 PPO (MlpPolicy, its defaults but n_steps) on SparkRover/Spark-v0
  for BUDGET steps, seed S, on NUM_ENVS (16) envs of the native vector env through
  spark_rover.sb3 (env i seeded S + i); n_steps = 2048 // NUM_ENVS, so that each update sees
  2048 steps as with PPO's default on one env. Tested deterministically on the testing arena.

    pip install -r examples/python/requirements.txt
    python examples/python/spark_vs_ppo.py --budget 100000 --seeds 1 2 3
    python examples/python/spark_vs_ppo.py --num-envs 1    # PPO on one env
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import spark_rover
import spark_rover.gym  # noqa: F401  (registers the ids)
from spark_rover.gym import TESTING_ARENA

TEST_TARGETS = 10
TARGET_CAP = 1000


def test_policy(act, env_id: str, seed: int) -> dict:
    """Table 7.3's test with `act(obs) -> action`: 10 numbered targets, 1000 actions each."""
    env = gym.make(env_id, arena=TESTING_ARENA, max_steps=TARGET_CAP)
    obs, _ = env.reset(seed=seed)
    actions, collisions, capped = [], [], 0
    for _ in range(TEST_TARGETS):
        n = c = 0
        while True:
            obs, _, term, trunc, info = env.step(act(obs))
            n += 1
            c += bool(info["in_contact"])
            if term or trunc:
                break
        actions.append(n)
        collisions.append(c)
        if trunc:
            capped += 1
            env.unwrapped.skip_target()
        obs, _ = env.reset()
    return {
        "actions": float(np.mean(actions)),
        "collisions": float(np.mean(collisions)),
        "failures": capped,
    }


def run_ppo(env_id: str, budget: int, seed: int, num_envs: int) -> tuple[dict, float]:
    import torch
    from stable_baselines3 import PPO

    from spark_rover.sb3 import make_sb3_vec_env

    # One thread: on a small shared machine torch's default (one per core) oversubscribes
    # and PPO runs several times slower (measured: 2048 steps in 5.0 s with 2, 2.0 s with 1).
    torch.set_num_threads(1)
    venv = make_sb3_vec_env(env_id, num_envs=num_envs)
    n_steps = max(1, 2048 // num_envs)
    model = PPO("MlpPolicy", venv, n_steps=n_steps, seed=seed, verbose=0, device="cpu")
    t0 = time.perf_counter()
    model.learn(total_timesteps=budget)
    learn_s = time.perf_counter() - t0

    def act(obs):
        a, _ = model.predict(obs, deterministic=True)
        return a

    return test_policy(act, env_id, seed), learn_s


def run_spark(budget: int, seed: int) -> tuple[dict, float]:
    t0 = time.perf_counter()
    r = spark_rover.experiment_spark(
        seed=seed, max_actions=budget, test_every=budget, max_targets=10**9
    )
    learn_s = time.perf_counter() - t0
    out = {}
    for name in ("fixed", "random", "learned"):
        t = r["per_seed"][0][name]
        out[name] = {
            "actions": t["actions_per_target"],
            "collisions": t["collisions_per_target"],
            "failures": t["failures"],
        }
    return out, learn_s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=100_000, help="learning steps per learner")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--env", default="SparkRover/Spark-v0", help="the PPO agent's env id")
    ap.add_argument("--num-envs", type=int, default=16,
                    help="PPO's parallel envs (the native vector env)")
    a = ap.parse_args()
    if a.num_envs < 1 or a.num_envs > 2048:
        ap.error("--num-envs must be 1 to 2048")

    rows: dict[str, list[dict]] = {}
    for seed in a.seeds:
        spark, spark_s = run_spark(a.budget, seed)
        ppo, ppo_s = run_ppo(a.env, a.budget, seed, a.num_envs)
        results = {
            "fixed (1/3 each)": spark["fixed"],
            "random modulation": spark["random"],
            f"SPARK ({a.budget} actions)": spark["learned"],
            f"PPO on {a.env} ({a.budget} steps, {a.num_envs} envs)": ppo,
        }
        print(f"seed {seed}: SPARK learned in {spark_s:.1f} s (with its tests), "
              f"PPO in {ppo_s:.1f} s")
        for name, r in results.items():
            print(f"  {name:52s} actions/target {r['actions']:7.1f}  "
                  f"collisions/target {r['collisions']:7.2f}  capped {r['failures']}")
            rows.setdefault(name, []).append(r)

    print()
    print(f"| controller | actions per target | collisions per target | capped targets "
          f"(of {TEST_TARGETS} per seed) |")
    print("|---|---|---|---|")
    for name, rs in rows.items():
        def fmt(key):
            xs = [r[key] for r in rs]
            if len(xs) == 1:
                return f"{xs[0]:.1f}"
            return f"{statistics.mean(xs):.1f} (sd {statistics.stdev(xs):.1f})"
        capped = sum(r["failures"] for r in rs)
        print(f"| {name} | {fmt('actions')} | {fmt('collisions')} | {capped} |")
    print(f"\nseeds {a.seeds}, budget {a.budget} learning steps each, test: "
          f"{TEST_TARGETS} numbered targets of {TESTING_ARENA}, {TARGET_CAP}-action cap")


if __name__ == "__main__":
    main()
