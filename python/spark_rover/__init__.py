"""spark-rover from Python: the arena world, the RD-CNN and the chapter's experiments.

Built from the Rust crate (cargo feature ``python``) by maturin; see docs/python.md.

- :class:`World` -- the Rapier2d arena world (``World(arena_file, seed=1, params=None)``).
- :func:`run_episode` -- one headless episode of a controller, as ``spark-rover run``.
- :func:`settle`, :func:`pattern_code`, :func:`spark_cell_map` -- the RD-CNN and its patterns.
- :func:`reward_rf` -- SPARK's reward RF (7.17).
- :func:`experiment_spark`, :func:`experiment_representation` -- Tables 7.3 and 7.2, the
  same dicts as ``spark-rover experiment spark|representation --json``.
- ``spark_rover.gym`` -- Gymnasium environments ``SparkRover/Spark-v0`` and
  ``SparkRover/SparkTurn-v0`` (import it to register them); ``gymnasium.make_vec`` gives their
  native vector env, ``spark_rover.vector.SparkVectorEnv``; ``spark_rover.sb3`` adapts it to
  Stable-Baselines3.

Bad input raises ``ValueError``; a failure while working raises ``RuntimeError``.
"""

from __future__ import annotations

import json as _json
from typing import Any

from . import _native
from ._native import (
    SparkEnvCore,
    SparkVecCore,
    World,
    __version__,
    arena_dict,
    pattern_code,
    reward_rf,
    run_episode,
    settle,
    spark_cell_map,
)

__all__ = [
    "SparkEnvCore",
    "SparkVecCore",
    "World",
    "__version__",
    "arena_dict",
    "experiment_representation",
    "experiment_spark",
    "pattern_code",
    "reward_rf",
    "run_episode",
    "settle",
    "spark_cell_map",
]


def _argv(options: dict[str, Any]) -> list[str]:
    """Keyword options as the CLI's arguments: ``max_targets=20`` -> ``--max-targets 20``,
    ``True`` -> the bare flag, ``False``/``None`` -> omitted."""
    argv: list[str] = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            argv.append(flag)
        elif value is False or value is None:
            continue
        else:
            argv += [flag, str(value)]
    return argv


def experiment_spark(**options: Any) -> dict:
    """``spark-rover experiment spark`` with these options (the CLI's long names with ``_``
    for ``-``, e.g. ``seed=1, max_targets=20, test_every=2000``); returns the report as its
    ``--json`` prints it. Defaults are the CLI's (the full protocol: minutes per seed)."""
    return _json.loads(_native.experiment_spark_json(_argv(options)))


def experiment_representation(**options: Any) -> dict:
    """``spark-rover experiment representation`` with these options (e.g. ``seed=3,
    cycles=20``); returns the report as its ``--json`` prints it."""
    return _json.loads(_native.experiment_representation_json(_argv(options)))
