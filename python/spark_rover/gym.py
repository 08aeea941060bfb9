"""Gymnasium environments of spark-rover; importing this module registers them.

``SparkRover/Spark-v0``
    The SPARK task in the learning arena (``arenas/spark-learning.ron``, Fig. 7.19a): find the
    target. Observation: the scaled front, left, right distances and target phase, a
    ``Box(-1, 1, (4,), float32)`` (SparkController::inputs). Action: the modulation
    ``(k_o, k_a, k_p)``, a ``Box(0, 1, (3,), float32)`` projected onto the simplex, which the
    SPARK basic behaviours (Rust, src/behaviour/) turn into ``AF = k_o Ao + k_a Aa + k_p Ap``
    (7.16) clamped to 45 deg, then the fixed 10 px step -- as the SPARK controller does.
    Reward: RF (7.17) of the new observation with the executed turn as AF(t-1).
    Terminated when the target is reached, truncated after ``max_steps`` (1000) steps.

    ``behaviours=[...]`` (a list of names, or a comma-separated string as the CLI's
    ``--behaviours``; ``None``: the chapter's three) chooses the basic behaviours the
    modulation weighs, from the built-ins optomotor, avoidance, phonotaxis, wander (a seeded
    random turn within the turn limit) and anti-phonotaxis (turn away from the target): with N
    of them the action is a ``Box(0, 1, (N,), float32)``, one weight per behaviour in the
    set's order, projected onto the simplex, ``AF = sum_i k_i A_i`` (7.16). ``wander`` draws
    from the episode's world seed (the same ``reset(seed=s)``, the same turns, as
    ``spark-rover run --behaviours ... --seed s``). ``env.unwrapped.behaviours`` lists the
    set. The observation, reward and ``info`` are unchanged. An unknown name, a name twice or
    an empty set raises ValueError naming the known behaviours.

``SparkRover/SparkTurn-v0``
    The same task with the turn as the action: ``Box(-1, 1, (1,), float32)``, a fraction of
    the 45 deg turn limit, then the 10 px step. It takes no ``behaviours`` (ValueError
    unless None): the turn is given, no behaviour proposes it.

Episodes: ``reset(seed=s)`` builds a fresh world from seed ``s`` (the rover at the arena's
start, the world's randomness -- where the target reappears -- from ``s``, as
``spark-rover run --seed s``). ``reset()`` without a seed continues the same world: the rover
where it found the last target, the next target, like the chapter's learning sequence of
target findings (``options={"new_world": True}`` draws a fresh world from the env's seeded
generator instead). ``options={"arena": "generated", "arena_seed": k, "size": (w, h),
"obstacles": n, "kind": "spark"}`` (all but ``arena`` optional; ``arena_seed`` defaults to the
reset's seed) replaces the arena by the one ``spark-rover arena generate --seed k`` writes and
starts a fresh world in it; the env stays in that arena until another such reset. With the
uniform modulation every step, the observations are those of
``spark-rover run --controller basic --seed s --trace``.

Vector env: ``gymnasium.make_vec(id, num_envs=N)`` gives the native
:class:`spark_rover.vector.SparkVectorEnv` (N worlds stepped in parallel in Rust);
``vectorization_mode="sync"`` gives Gymnasium's ``SyncVectorEnv`` over N of these envs instead,
with the same numbers.

``info`` per step: ``in_contact`` (a collision, as Table 7.3 counts them), ``turn_rad``,
``target_reached`` (the target's number, -1 when none: always an int, so that a vector env can
batch it into one int array).
"""

from __future__ import annotations

from typing import Any, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._native import SparkEnvCore
from ._options import (
    GENERATED_OPTIONS,
    LEARNING_ARENA,
    TESTING_ARENA,
    action_space,
    check_arena,
    check_known,
    core_options,
    size,
)

__all__ = ["LEARNING_ARENA", "TESTING_ARENA", "SparkEnv"]


class SparkEnv(gym.Env):
    """The SPARK target-finding task; see the module doc."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        arena: str = LEARNING_ARENA,
        action: str = "modulation",
        max_steps: int = 1000,
        render_mode: str | None = None,
        world_params: dict | None = None,
        behaviour_params: dict | None = None,
        behaviours: Sequence[str] | str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} (known: rgb_array)")
        self.render_mode = render_mode
        self._core = SparkEnvCore(
            arena,
            **core_options(action, max_steps, world_params, behaviour_params, behaviours),
        )
        self.observation_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.action_space = action_space(action, self._core.action_dim)
        self._started = False

    @property
    def behaviours(self) -> list[str] | None:
        """The names of the behaviours the modulation weighs, in the order of the action's
        components (the chapter's optomotor, avoidance, phonotaxis by default); None for the
        turn action."""
        return self._core.behaviours

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        new_world = bool(options and options.get("new_world"))
        arena = options.get("arena") if options else None
        check_arena(arena)
        if arena is not None:
            check_known(options, {"arena", "new_world"} | GENERATED_OPTIONS)
            width, height = size(options)
            # A reset that fails leaves the generator as it was.
            state = self.np_random.bit_generator.state
            try:
                arena_seed = options.get("arena_seed")
                if arena_seed is None:
                    arena_seed = seed if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
                self._core.use_generated_arena(
                    int(arena_seed), width, height,
                    options.get("obstacles"), options.get("kind", "spark"),
                )
            except BaseException:
                self.np_random.bit_generator.state = state
                raise
            new_world = True
        if seed is not None:
            obs = self._core.reset(int(seed))
        elif new_world or not self._started:
            obs = self._core.reset(int(self.np_random.integers(0, 2**63 - 1)))
        else:
            obs = self._core.resume()
        self._started = True
        return obs, {}

    def step(self, action):
        return self._core.step(action)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._core.render()
        return None

    def skip_target(self) -> bool:
        """Give up the active target of a numbered-sequence arena (``TESTING_ARENA``) and go on
        to the next one, as the SPARK test does with a target capped at 1000 actions; then
        ``reset()`` continues. Whether the arena's rule allowed it."""
        return self._core.skip_target()

    def state(self) -> dict:
        """The world's live state: pose, tick, collisions, targets found."""
        return self._core.state()


def _register() -> None:
    ids = {
        "SparkRover/Spark-v0": {"action": "modulation"},
        "SparkRover/SparkTurn-v0": {"action": "turn"},
    }
    for env_id, kwargs in ids.items():
        if env_id not in gym.registry:
            gym.register(
                id=env_id,
                entry_point="spark_rover.gym:SparkEnv",
                vector_entry_point="spark_rover.vector:SparkVectorEnv",
                kwargs=kwargs,
                disable_env_checker=False,
            )


_register()
