"""Shared helpers: the `spark-rover` binary the CLI comparisons run."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def binary() -> Path:
    """`$SPARK_ROVER_BIN`, else the release build `cargo test --release` leaves in target/."""
    if "SPARK_ROVER_BIN" in os.environ:
        return Path(os.environ["SPARK_ROVER_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "spark-rover"


@pytest.fixture(scope="session")
def cli():
    """Run the CLI with these arguments; returns its stdout (fails on a non-zero exit)."""
    exe = binary()
    if not exe.exists():
        pytest.fail(
            f"{exe} not found: build it with `cargo build --release` "
            "(or set SPARK_ROVER_BIN)"
        )

    def run(*args: str) -> str:
        out = subprocess.run(
            [str(exe), *args], cwd=REPO, capture_output=True, text=True, check=False
        )
        assert out.returncode == 0, f"spark-rover {' '.join(args)}: {out.stderr}"
        return out.stdout

    return run


def without_timings(v):
    """Drop wall-clock fields (`seconds`, `elapsed_s`), as tests/common does."""
    if isinstance(v, dict):
        return {k: without_timings(x) for k, x in v.items() if k not in ("seconds", "elapsed_s")}
    if isinstance(v, list):
        return [without_timings(x) for x in v]
    return v


def loads(text: str):
    return json.loads(text)


def basic_trace(cli, path: Path, seed: int, ticks: int, *extra: str) -> list[dict]:
    """`spark-rover run --arena arenas/spark-learning.ron --controller basic --seed SEED
    --ticks TICKS EXTRA... --trace PATH`: its trace lines, one per tick."""
    cli("run", "--arena", "arenas/spark-learning.ron", "--controller", "basic", *extra,
        "--seed", str(seed), "--ticks", str(ticks), "--trace", str(path))
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert len(lines) == ticks
    return lines


def follow_trace(env, seed: int, lines: list[dict], action) -> int:
    """Step `env` from `reset(seed=seed)` with `action` every step (a plain `reset()` after
    each episode end), asserting at each tick the trace line's observation, executed turn,
    contact and target reached; returns the number of targets reached."""
    obs, _ = env.reset(seed=seed)
    found = 0
    for k, line in enumerate(lines):
        want = np.array(
            [line["front_scaled"], line["left_scaled"], line["right_scaled"],
             line["phase_scaled"]],
            dtype=np.float32,
        )
        assert np.array_equal(obs, want), f"tick {k}: {obs} != {want}"
        obs, _, term, trunc, info = env.step(action)
        assert np.float32(info["turn_rad"]) == np.float32(line["turn_rad"]), f"tick {k}"
        assert info["in_contact"] == line["in_contact"], f"tick {k}"
        reached = line["target_reached"]
        assert info["target_reached"] == (-1 if reached is None else reached), f"tick {k}"
        if term or trunc:
            found += term
            obs, _ = env.reset()
    return found
