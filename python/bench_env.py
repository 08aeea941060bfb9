"""Steps per second of SparkRover/Spark-v0 from Python with a no-op policy.

The policy is a constant action (the uniform modulation, or turn 0 for SparkTurn-v0), so the
figure is the environment's own cost: the gymnasium.make wrappers (order enforcing, the
passive env checker), the Python env, the Rust step (the SPARK behaviours, the Rapier world,
the sensors, RF 7.17). Episodes that end are continued with reset().

    python python/bench_env.py                 # 7 rounds of 20 000 steps, Spark-v0
    python python/bench_env.py --env SparkRover/SparkTurn-v0 --rounds 5 --steps 50000
    python python/bench_env.py --raw           # the Rust core alone, no gymnasium wrappers
    python python/bench_env.py --vector        # vector envs: native vs SyncVectorEnv, N = 1..64

Prints each round's steps/s and the median.

``--vector`` measures aggregate env-steps/s (N x vector steps per second) of the native vector
env (``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``) and of
``SyncVectorEnv`` over N ``gymnasium.make`` envs (``vectorization_mode="sync"``), for each N of
``--num-envs`` (1 4 16 64), the constant action, NEXT_STEP autoreset; the two alternate within
each round so that both see the same machine load. Then the ceiling: ``spark-rover run
--controller basic`` (the same behaviours, world and sensors, no Python) in ticks/s on one
core, timed as a whole process. Prints a markdown table of medians and the load average.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path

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


def vector_round(env, action, steps: int) -> float:
    """Aggregate env-steps/s of `steps` vector steps (episodes autoreset)."""
    step = env.step
    t0 = time.perf_counter()
    for _ in range(steps):
        step(action)
    return env.num_envs * steps / (time.perf_counter() - t0)


def ceiling(ticks: int, rounds: int) -> float | None:
    """Median ticks/s of `spark-rover run --controller basic` (the whole process)."""
    repo = Path(__file__).resolve().parents[1]
    exe = Path(os.environ.get("SPARK_ROVER_BIN", repo / "target" / "release" / "spark-rover"))
    if not exe.exists():
        print(f"(no {exe}: `cargo build --release` for the ceiling)")
        return None
    cmd = [str(exe), "run", "--arena", "arenas/spark-learning.ron", "--controller", "basic",
           "--seed", "1", "--ticks", str(ticks)]
    rates = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=repo, check=True, capture_output=True)
        rates.append(ticks / (time.perf_counter() - t0))
    return statistics.median(rates)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.machine()


def main_vector(a) -> None:
    load0 = os.getloadavg()
    sizes = a.num_envs
    envs = {}
    for n in sizes:
        for mode in ("vector_entry_point", "sync"):
            env = gym.make_vec(a.env, num_envs=n, vectorization_mode=mode)
            env.reset(seed=1)
            dim = env.single_action_space.shape[0]
            action = np.full((n, dim), 1.0 / 3.0 if dim == 3 else 0.0, dtype=np.float32)
            vector_round(env, action, max(1, 2000 // n))  # warm-up
            envs[n, mode] = (env, action)
    rates: dict[tuple[int, str], list[float]] = {k: [] for k in envs}
    for r in range(a.rounds):
        for (n, mode), (env, action) in envs.items():
            rates[n, mode].append(vector_round(env, action, max(1, a.env_steps // n)))
        print(f"round {r + 1}: " + ", ".join(
            f"N={n} {'native' if m != 'sync' else 'sync'} {rates[n, m][-1]:,.0f}"
            for (n, m) in envs))
    ceil = ceiling(a.ceiling_ticks, 3) if a.ceiling_ticks > 0 else None
    load1 = os.getloadavg()
    print()
    print(f"{a.env}, {a.rounds} rounds of {a.env_steps} env-steps per N, median "
          f"env-steps/s; {os.cpu_count()} CPUs ({cpu_model()}), "
          f"load average {load0[0]:.2f} at start, {load1[0]:.2f} at end")
    print()
    print("| N | native vector env | SyncVectorEnv | native / sync |")
    print("|---|---|---|---|")
    for n in sizes:
        nat = statistics.median(rates[n, "vector_entry_point"])
        syn = statistics.median(rates[n, "sync"])
        print(f"| {n} | {nat:,.0f} | {syn:,.0f} | {nat / syn:.2f}x |")
    if ceil is not None:
        print(f"\nceiling: `spark-rover run --controller basic --ticks {a.ceiling_ticks}` "
              f"{ceil:,.0f} ticks/s (one core, median of 3)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="SparkRover/Spark-v0")
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--raw", action="store_true", help="step the Rust core, no wrappers")
    ap.add_argument("--vector", action="store_true",
                    help="native vector env vs SyncVectorEnv, aggregate env-steps/s")
    ap.add_argument("--num-envs", type=int, nargs="+", default=[1, 4, 16, 64],
                    help="with --vector: the batch sizes")
    ap.add_argument("--env-steps", type=int, default=32_768,
                    help="with --vector: env-steps per measurement (vector steps x N)")
    ap.add_argument("--ceiling-ticks", type=int, default=300_000,
                    help="with --vector: ticks of the `spark-rover run` ceiling (0: skip)")
    a = ap.parse_args()
    if a.vector:
        if a.rounds < 1 or a.env_steps < 1 or min(a.num_envs) < 1:
            ap.error("--rounds, --env-steps and --num-envs must be >= 1")
        main_vector(a)
        return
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
