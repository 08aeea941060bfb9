"""Steps per second of SparkRover/Spark-v0 from Python with a no-op policy.

The policy is a constant action (the uniform modulation, or turn 0 for SparkTurn-v0), so the
figure is the environment's own cost: the gymnasium.make wrappers (order enforcing, the
passive env checker), the Python env, the Rust step (the SPARK behaviours, the Rapier world,
the sensors, RF 7.17). Episodes that end are continued with reset().

    python python/bench_env.py                 # 7 rounds of 20 000 steps, Spark-v0
    python python/bench_env.py --env SparkRover/SparkTurn-v0 --rounds 5 --steps 50000
    python python/bench_env.py --raw           # the Rust core alone, no gymnasium wrappers
    python python/bench_env.py --vector        # the native vector env, N = 1, 2, 16, 64

Prints each round's steps/s and the median.

``--vector`` measures, in one process, the single env's steps/s (``gym.make(id).unwrapped``,
one core, episodes continued with ``reset()``) and the aggregate env-steps/s (N x vector steps
per second) of the native vector env (``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")``, NEXT_STEP autoreset) for each N of ``--num-envs``
(1 2 16 64), the constant action; all of them alternate within each round, so that they see
the same machine load. Prints a markdown table of medians with each one's ratio to the single
env and the process's CPU time over wall time (the cores it got: on a shared machine, what the
other sessions left), the ratios N = 16 / single and N = 1 / single, and the load average.
``--sync`` adds Gymnasium's ``SyncVectorEnv`` over the same N envs; ``--learner-us T`` adds
N = 16 with T us of Python work after each step, ``step()`` against ``step_async()`` /
``step_wait()`` (the worlds step while the Python works); ``--ceiling-ticks K`` times
``spark-rover run --controller basic --ticks K`` (the same behaviours, world and sensors, no
Python) as one core's ceiling.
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


def vector_round(env, action, steps: int, seed: int | None = None) -> tuple[float, float]:
    """Aggregate env-steps/s of `steps` vector steps (episodes autoreset) after a reset with
    `seed` (env i: seed + i, so N = 1 runs the single env's episode of that seed), and the
    process's CPU time over the wall time meanwhile (≈ the cores it got)."""
    if seed is not None:
        env.reset(seed=seed)
    step = env.step
    c0, t0 = time.process_time(), time.perf_counter()
    for _ in range(steps):
        step(action)
    wall = time.perf_counter() - t0
    return env.num_envs * steps / wall, (time.process_time() - c0) / wall


def python_work(work_us: float) -> int:
    """A loop count of `busy` that takes about `work_us` here (the fastest of 5 timings), so
    that both ways of stepping below do the same work whatever the load."""
    def timed(k: int) -> float:
        t0 = time.perf_counter()
        busy(k)
        return time.perf_counter() - t0
    per = min(timed(10_000) for _ in range(5)) / 10_000
    return max(1, round(work_us * 1e-6 / per))


def busy(k: int) -> int:
    x = 0
    for i in range(k):
        x += i
    return x


def async_round(env, action, steps: int, work: int, overlap: bool) -> float:
    """Aggregate env-steps/s when each step comes with `busy(work)` of Python work (a stand-in
    for a learner's forward pass): with `overlap`, `step_async` before the work and
    `step_wait` after it; else `step` then the work."""
    t0 = time.perf_counter()
    if overlap:
        for _ in range(steps):
            env.step_async(action)
            busy(work)
            env.step_wait()
    else:
        for _ in range(steps):
            env.step(action)
            busy(work)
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
    single = gym.make(a.env).unwrapped
    dim = single.action_space.shape[0]
    value = 1.0 / 3.0 if dim == 3 else 0.0
    one_round(single, np.full(dim, value, np.float32), 2000, 0)  # warm-up
    envs = {}
    for n in a.num_envs:
        modes = ("vector_entry_point", "sync") if a.sync else ("vector_entry_point",)
        for mode in modes:
            env = gym.make_vec(a.env, num_envs=n, vectorization_mode=mode)
            env.reset(seed=1)
            action = np.full((n, dim), value, dtype=np.float32)
            vector_round(env, action, max(1, 2000 // n))  # warm-up
            envs[n, mode] = (env, action)
    single_rates: list[float] = []
    rates: dict[tuple[int, str], list[float]] = {k: [] for k in envs}
    shares: dict[tuple[int, str], list[float]] = {k: [] for k in envs}
    overlap: dict[bool, list[float]] = {False: [], True: []}
    n_async = 16 if 16 in a.num_envs else a.num_envs[-1]
    work = python_work(a.learner_us) if a.learner_us > 0 else 0
    for r in range(a.rounds):
        # Interleaved within each round, so that every figure sees the same machine load; each
        # from a reset with the round's seed, so that the single env and N = 1 step the same
        # worlds (a world's cost per step depends on where the rover is).
        single_rates.append(one_round(single, np.full(dim, value, np.float32), a.env_steps, r + 1))
        for key, (env, action) in envs.items():
            rate, share = vector_round(env, action, max(1, a.env_steps // key[0]), r + 1)
            rates[key].append(rate)
            shares[key].append(share)
        if a.learner_us > 0:
            env, action = envs[n_async, "vector_entry_point"]
            for ov in (False, True):
                overlap[ov].append(async_round(env, action, max(1, a.env_steps // n_async // 4),
                                               work, ov))
        print(f"round {r + 1}: single {single_rates[-1]:,.0f}, " + ", ".join(
            f"N={n} {'native' if m != 'sync' else 'sync'} {rates[n, m][-1]:,.0f}"
            for (n, m) in envs), flush=True)
    ceil = ceiling(a.ceiling_ticks, 3) if a.ceiling_ticks > 0 else None
    load1 = os.getloadavg()
    med = statistics.median
    one = med(single_rates)
    print()
    print(f"{a.env}, {a.rounds} rounds of {a.env_steps} env-steps each, medians of "
          f"env-steps/s; {os.cpu_count()} CPUs ({cpu_model()}), "
          f"load average {load0[0]:.2f} at start, {load1[0]:.2f} at end")
    print()
    sync_col = a.sync
    print("| env | env-steps/s | vs the single env | CPU / wall |"
          + (" SyncVectorEnv | native / sync |" if sync_col else ""))
    print("|---|---|---|---|" + ("---|---|" if sync_col else ""))
    print(f"| single env (`gym.make(...).unwrapped`) | {one:,.0f} | 1 | |"
          + (" | |" if sync_col else ""))
    for n in a.num_envs:
        nat = med(rates[n, "vector_entry_point"])
        row = (f"| native N = {n} | {nat:,.0f} | {nat / one:.2f}x | "
               f"{med(shares[n, 'vector_entry_point']):.2f} |")
        if sync_col:
            syn = med(rates[n, "sync"])
            row += f" {syn:,.0f} | {nat / syn:.2f}x |"
        print(row)
    print()
    if 16 in a.num_envs:
        print(f"native N = 16 / single: {med(rates[16, 'vector_entry_point']) / one:.2f}x")
    if 1 in a.num_envs:
        print(f"native N = 1 / single: {med(rates[1, 'vector_entry_point']) / one:.2f}x")
    if a.learner_us > 0:
        s, o = med(overlap[False]), med(overlap[True])
        print(f"N = {n_async} with Python work of {a.learner_us:g} us (as timed at the start) "
              f"per step: step() "
              f"{s:,.0f}, step_async()/step_wait() {o:,.0f} env-steps/s ({o / s:.2f}x)")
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
                    help="the native vector env against the single env, aggregate env-steps/s")
    ap.add_argument("--num-envs", type=int, nargs="+", default=[1, 2, 16, 64],
                    help="with --vector: the batch sizes")
    ap.add_argument("--env-steps", type=int, default=32_768,
                    help="with --vector: env-steps per measurement (vector steps x N)")
    ap.add_argument("--sync", action="store_true",
                    help="with --vector: SyncVectorEnv over the same N envs too")
    ap.add_argument("--learner-us", type=float, default=0.0,
                    help="with --vector: also N = 16 with this much Python work per step, "
                         "step() against step_async()/step_wait()")
    ap.add_argument("--ceiling-ticks", type=int, default=0,
                    help="with --vector: ticks of the `spark-rover run` ceiling (0: skip)")
    a = ap.parse_args()
    if a.vector:
        if a.rounds < 1 or a.env_steps < 1 or min(a.num_envs) < 1 or a.learner_us < 0:
            ap.error("--rounds, --env-steps and --num-envs must be >= 1, --learner-us >= 0")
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
