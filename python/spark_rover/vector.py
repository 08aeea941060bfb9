"""The native vector environment of ``SparkRover/Spark-v0`` and ``SparkRover/SparkTurn-v0``.

``gymnasium.make_vec(id, num_envs=N)`` (or ``vectorization_mode="vector_entry_point"``) gives a
:class:`SparkVectorEnv`: the N worlds live in one Rust object (``_native.SparkVecCore``) and
``step`` is one call into it: with the GIL released, the calling thread and persistent worker
threads (``num_threads`` in all, default one per core) step contiguous chunks of the worlds,
and the results come back as arrays -- no per-env Python object. ``step_async(actions)`` /
``step_wait()`` split the step, so that the caller's Python runs while the worlds step. Each
env is exactly ``SparkRover/Spark-v0`` (or ``SparkTurn-v0``): the same seeds and actions give
the same numbers as ``SyncVectorEnv`` over ``gymnasium.make``, at any thread count.

Seeding: ``reset(seed=s)`` seeds env ``i`` with ``s + i`` (``SyncVectorEnv``'s rule); a list of
N seeds (ints or None) gives each its own. An env with no seed builds a fresh world the first
time (its seed drawn from its own generator, itself seeded from the OS) and otherwise
*continues* its world, as the single env's ``reset()`` does: the rover where it found the
target, the next target. ``options={"new_world": True}`` draws fresh worlds instead;
``options={"reset_mask": m}`` (a bool array of shape ``(N,)``) resets only the envs where ``m``
is True (the way to reset under ``AutoresetMode.DISABLED``).

Generated arenas: ``options={"arena": "generated", "arena_seed": k, "size": (w, h),
"obstacles": n, "kind": "spark"}`` (all but ``arena`` optional) puts each reset env ``i`` in the
arena ``spark-rover arena generate --seed k + i`` writes (``arena_seed`` may also be a list of N
seeds), in a fresh world; without ``arena_seed`` env ``i``'s arena seed is its episode seed
(``s + i`` for ``reset(seed=s)``), so env ``i`` is the single env's ``reset(seed=s + i,
options={"arena": "generated"})``. The arena stays with the env until another such reset.

Autoreset (``metadata["autoreset_mode"]``, chosen with ``autoreset_mode=``):

- ``NEXT_STEP`` (the default): the step after an env terminated or was truncated ignores its
  action and continues its world (the single env's ``reset()``): it returns the reset
  observation, reward 0, ``terminated`` and ``truncated`` False, and no info for that env.
- ``SAME_STEP``: the step that ends an episode resets the env at once and returns the reset
  observation; ``info["final_obs"]`` (an object array, None elsewhere) holds the observation
  it ended on and ``info["final_info"]`` its info.
- ``DISABLED``: no autoreset; stepping an env that ended before resetting it is a
  RuntimeError.

``info``: ``in_contact`` (bool), ``turn_rad`` (float32), ``target_reached`` (int64, -1 when
none), each of shape ``(N,)`` with its Gymnasium mask ``_in_contact`` ... (False where the env
has no info this step).

Behaviours: ``behaviours=[...]`` (or a comma-separated string; ``None``: the chapter's
optomotor, avoidance, phonotaxis) is the single env's option: every env weighs that set, so
``single_action_space`` is ``Box(0, 1, (K,), float32)`` for K behaviours and ``step`` takes
``(N, K)`` actions; ``envs.behaviours`` lists the set. A ``wander`` in env ``i`` draws from
that env's world seed (``s + i`` for ``reset(seed=s)``), so env ``i`` is still the single env
reset with ``s + i``. Observations and ``info`` are unchanged.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ._native import SparkVecCore
from ._options import (
    GENERATED_OPTIONS,
    LEARNING_ARENA,
    action_space,
    check_arena,
    check_known,
    core_options,
    size,
)

_MODES = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    AutoresetMode.DISABLED: "disabled",
}
_SEED_LIMIT = 2**64


def _positive_int(what: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ValueError(f"{what} must be an int >= 1, not {v!r}")
    return int(v)


def _seed(v: Any, i: int, what: str = "seed") -> int | None:
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= v < _SEED_LIMIT:
        raise ValueError(f"{what} for env {i} must be an int in [0, 2**64), not {v!r}")
    return int(v)


def _per_env(what: str, v: Any, n: int) -> list[int | None]:
    """``v`` as one seed (or None) per env: None for every env, an int ``k`` gives env ``i``
    ``k + i``, a list of ``n`` is taken as it is."""
    if v is None:
        return [None] * n
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        k = _seed(v, 0, what)
        return [_seed(k + i, i, what) for i in range(n)]
    try:
        vs = list(v)
    except TypeError:
        raise ValueError(f"{what} must be an int, a list of {n} or None, not {v!r}") from None
    if len(vs) != n:
        raise ValueError(f"{len(vs)} {what}s for {n} environments")
    return [_seed(s, i, what) for i, s in enumerate(vs)]


class SparkVectorEnv(VectorEnv):
    """N SPARK target-finding environments stepped together in Rust; see the module doc."""

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        arena: str | None = None,
        action: str = "modulation",
        max_steps: int = 1000,
        render_mode: str | None = None,
        world_params: dict | None = None,
        behaviour_params: dict | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        num_threads: int | None = None,
        behaviours: Sequence[str] | str | None = None,
    ):
        num_envs = _positive_int("num_envs", num_envs)
        if num_threads is not None:
            num_threads = _positive_int("num_threads", num_threads)
        max_steps = _positive_int("max_steps", max_steps)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} (known: rgb_array)")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            known = ", ".join(m.value for m in AutoresetMode)
            raise ValueError(f"autoreset_mode {autoreset_mode!r} (known: {known})") from None
        self._core = SparkVecCore(
            num_envs,
            LEARNING_ARENA if arena is None else arena,
            autoreset=_MODES[mode],
            num_threads=num_threads,
            **core_options(action, max_steps, world_params, behaviour_params, behaviours),
        )
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.autoreset_mode = mode
        self.metadata = dict(type(self).metadata)
        self.metadata["autoreset_mode"] = mode
        self.single_observation_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self._dim = self._core.action_dim
        self.single_action_space = action_space(action, self._dim)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        # Each env's own generator, as each single env's np_random: seeded by reset(seed=...),
        # drawn from for a fresh world without a seed.
        self._rngs: list[np.random.Generator | None] = [None] * num_envs

    @property
    def behaviours(self) -> list[str] | None:
        """The names of the behaviours every env's modulation weighs, in the order of the
        action's components; None for the turn action."""
        return self._core.behaviours

    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ):
        n = self.num_envs
        seeds = _per_env("seed", seed, n)
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
        options = dict(options or {})
        arena = options.pop("arena", None)
        check_arena(arena)
        if arena is not None:
            check_known(options, {"arena", "reset_mask", "new_world"} | GENERATED_OPTIONS)
        mask = options.pop("reset_mask", None)
        if mask is not None:
            if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (n,):
                raise ValueError(f"options['reset_mask'] must be a bool numpy array of shape ({n},)")
            if not mask.any():
                raise ValueError("options['reset_mask'] resets no environment")
            mask = [bool(m) for m in mask]
        else:
            mask = [True] * n
        new_world = bool(options.get("new_world")) or arena is not None
        arena_seeds = _per_env("arena seed", options.get("arena_seed"), n) if arena is not None else None
        size_px = size(options) if arena is not None else None
        # A reset that fails leaves every env's generator as it was.
        saved = [(r, None if r is None else r.bit_generator.state) for r in self._rngs]
        try:
            return self._reset_envs(seeds, mask, new_world, arena_seeds, options, size_px)
        except BaseException:
            for i, (r, state) in enumerate(saved):
                if r is not None:
                    r.bit_generator.state = state
                self._rngs[i] = r
            raise

    def _reset_envs(self, seeds, mask, new_world, arena_seeds, options, size_px):
        n = self.num_envs
        started = self._core.started()
        fresh = [False] * n
        resume = [False] * n
        world_seeds = [0] * n
        for i in range(n):
            if not mask[i]:
                continue
            if arena_seeds is not None and arena_seeds[i] is None:
                # As the single env: the arena seed is the episode's seed, else a draw from
                # the env's generator (before the world's).
                if seeds[i] is not None:
                    arena_seeds[i] = seeds[i]
                else:
                    if self._rngs[i] is None:
                        self._rngs[i], _ = seeding.np_random()
                    arena_seeds[i] = int(self._rngs[i].integers(0, 2**63 - 1))
            if seeds[i] is not None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
                world_seeds[i], fresh[i] = seeds[i], True
            elif new_world or not started[i]:
                if self._rngs[i] is None:
                    self._rngs[i], _ = seeding.np_random()
                world_seeds[i] = int(self._rngs[i].integers(0, 2**63 - 1))
                fresh[i] = True
            else:
                resume[i] = True
        if arena_seeds is not None:
            self._core.use_generated_arenas(
                [s if s is not None else 0 for s in arena_seeds], mask,
                size_px[0], size_px[1], options.get("obstacles"), options.get("kind", "spark"),
            )
        obs = None
        if any(fresh):
            obs = self._core.reset(world_seeds, fresh)
        if any(resume):
            obs = self._core.resume(resume)
        return obs, {}

    def step(self, actions):
        """One step of the N envs: one call into Rust, which steps the worlds in parallel
        with the GIL released and returns ``(obs, reward, terminated, truncated, info)`` as
        arrays (see the module doc)."""
        return self._core.step(actions)

    def step_async(self, actions) -> None:
        """Start a step with ``actions`` and return at once: the worlds step on the worker
        threads, without the GIL, while the caller's Python goes on (Stable-Baselines3's
        ``VecEnv.step_async``, EnvPool's ``send``). Bad actions raise here and start nothing.
        Until :meth:`step_wait` every other call on the env raises ``RuntimeError``."""
        self._core.step_async(actions)

    def step_wait(self):
        """Wait for the step :meth:`step_async` started; returns what :meth:`step` does."""
        return self._core.step_wait()

    def render(self):
        """``render_mode="rgb_array"``: the N frames, a tuple of ``(H, W, 3)`` uint8 arrays (as
        ``SyncVectorEnv.render``); otherwise None."""
        if self.render_mode != "rgb_array":
            return None
        return tuple(self._core.render(i) for i in range(self.num_envs))

    def skip_target(self, i: int) -> bool:
        """Env ``i``: give up the active target of a numbered-sequence arena and go on to the
        next (the single env's ``skip_target``). Whether the arena's rule allowed it."""
        return self._core.skip_target(int(i))

    def state(self, i: int) -> dict:
        """Env ``i``'s live state: pose, tick, collisions, targets found, the episode's steps."""
        return self._core.state(int(i))
