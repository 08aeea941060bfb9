"""Steps per second of SparkRover/Spark-v0 from Python with a no-op policy.

The policy is a constant action (the uniform modulation, or turn 0 for SparkTurn-v0), so the
figure is the environment's own cost: the gymnasium.make wrappers (order enforcing, the
passive env checker), the Python env, the Rust step (the SPARK behaviours, the Rapier world,
the sensors, RF 7.17). Episodes that end are continued with reset().

    python python/bench_env.py                 # 7 rounds of 20 000 steps, Spark-v0
    python python/bench_env.py --env SparkRover/SparkTurn-v0 --rounds 5 --steps 50000
    python python/bench_env.py --raw           # the Rust core alone, no gymnasium wrappers

Prints each round's steps/s and the median.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import spark_rover.gym  # noqa: F401  (registers the ids)


def one_round(env, action, steps: int, seed: int) -> float:
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = step(action)
        if term or trunc:
            reset()
    return steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="SparkRover/Spark-v0")
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--raw", action="store_true", help="step the Rust core, no wrappers")
    a = ap.parse_args()
    env = gym.make(a.env)
    n = env.action_space.shape[0]
    action = np.full(n, 1.0 / 3.0 if n == 3 else 0.0, dtype=np.float32)
    if a.raw:
        env = env.unwrapped._core
        core = env

        class Raw:
            def reset(self, seed=None):
                return core.reset(seed) if seed is not None else core.resume()

            step = staticmethod(core.step)

        env = Raw()
    one_round(env, action, 2000, 0)  # warm-up
    rates = [one_round(env, action, a.steps, seed) for seed in range(1, a.rounds + 1)]
    for k, r in enumerate(rates, 1):
        print(f"round {k}: {r:,.0f} steps/s")
    print(f"{a.env}{' (raw core)' if a.raw else ''}: median {statistics.median(rates):,.0f} "
          f"steps/s over {a.rounds} rounds of {a.steps} steps")


if __name__ == "__main__":
    main()
