"""What the single env (``spark_rover.gym``) and the native vector env
(``spark_rover.vector``) share: the arenas they start in, the options they hand to their Rust
core, the action space built from what the core reports, and the reading of a reset's
generated-arena options. Both import this module; it imports neither.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium import spaces

LEARNING_ARENA = "arenas/spark-learning.ron"
TESTING_ARENA = "arenas/spark-testing.ron"

#: ``options["size"]`` without a size: the generator's default arena, px.
GENERATED_SIZE = (300.0, 300.0)

#: The reset options of a generated arena besides ``arena`` itself.
GENERATED_OPTIONS = frozenset({"arena_seed", "size", "obstacles", "kind"})


def core_options(
    action: str = "modulation",
    max_steps: int = 1000,
    world_params: dict | None = None,
    behaviour_params: dict | None = None,
    behaviours: Sequence[str] | str | None = None,
) -> dict[str, Any]:
    """The environment's options as both envs hand them to their Rust core
    (``SparkEnvCore(arena, **options)``, ``SparkVecCore(n, arena, ..., **options)``), which
    reads them in one place (``EnvConfig::from_options``, src/python/episode.rs). A new
    option of the task goes here, there, and into both envs' constructors.

    ``behaviours``: the basic behaviours the modulation weighs, a list of names or a
    comma-separated string as the CLI's ``--behaviours`` (``None``: the chapter's optomotor,
    avoidance, phonotaxis); checked by the core."""
    return {
        "action": action,
        "max_steps": max_steps,
        "world_params": world_params,
        "behaviour_params": behaviour_params,
        "behaviours": behaviours,
    }


def action_space(action: str, dim: int) -> spaces.Box:
    """One env's action space, ``dim`` components as its core reports them (``action_dim``):
    the modulation's weights in [0, 1] (one per behaviour of the set), or the turn in
    [-1, 1]."""
    if action == "modulation":
        return spaces.Box(0.0, 1.0, shape=(dim,), dtype=np.float32)
    return spaces.Box(-1.0, 1.0, shape=(dim,), dtype=np.float32)


def check_arena(arena: Any) -> None:
    """``options["arena"]``: only ``"generated"`` (or absent) is known."""
    if arena is not None and arena != "generated":
        raise ValueError(f"options['arena'] = {arena!r} (known: 'generated')")


def check_known(options: dict[str, Any], known: set[str]) -> None:
    """A generated-arena reset takes no option outside ``known`` (which includes ``arena``)."""
    unknown = set(options) - known
    if unknown:
        raise ValueError(f"unknown reset options {sorted(unknown)} (known: {sorted(known)})")


def size(options: dict[str, Any]) -> tuple[float, float]:
    """``options["size"]`` (default :data:`GENERATED_SIZE`) as ``(width, height)`` in px (the
    generator checks the range)."""
    v = options.get("size", GENERATED_SIZE)
    try:
        width, height = (float(x) for x in v)
    except (TypeError, ValueError):
        raise ValueError(f"options['size'] must be (width, height) in px, not {v!r}") from None
    return width, height
