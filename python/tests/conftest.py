"""Shared helpers: the `spark-rover` binary the CLI comparisons run."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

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
