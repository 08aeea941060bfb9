"""Stable-Baselines3 on the native vector environment: :class:`SparkSB3VecEnv`, an SB3
``VecEnv`` over :class:`spark_rover.vector.SparkVectorEnv`.

Stable-Baselines3 has its own vector API (``VecEnv``: ``reset()`` returns only the
observations, ``step`` returns ``(obs, rewards, dones, infos)`` with ``infos`` a list of N
dicts, an ended env reset in the same step with its last observation in
``info["terminal_observation"]``) and no wrapper for a Gymnasium ``VectorEnv``; this adapter is
that wrapper. It runs the vector env with ``AutoresetMode.SAME_STEP``, which is SB3's
autoreset, so its numbers are those of SB3's ``DummyVecEnv`` over N ``gymnasium.make`` envs
with the same seeds (``seed(s)``: env ``i`` gets ``s + i`` at the next reset, as SB3 does).

    from stable_baselines3 import PPO
    from spark_rover.sb3 import make_sb3_vec_env
    venv = make_sb3_vec_env("SparkRover/Spark-v0", num_envs=16)
    PPO("MlpPolicy", venv, seed=1).learn(100_000)

Needs ``stable-baselines3`` (not a dependency of ``spark_rover``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

import spark_rover.gym  # noqa: F401  (registers the ids)

from .vector import SparkVectorEnv


def make_sb3_vec_env(env_id: str = "SparkRover/Spark-v0", num_envs: int = 16, **kwargs: Any):
    """The native vector env of ``env_id`` with ``num_envs`` envs as an SB3 ``VecEnv``;
    ``kwargs`` go to the env (``arena``, ``max_steps``, ``behaviours``, ``num_threads``,
    ...)."""
    venv = gym.make_vec(
        env_id,
        num_envs=num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.SAME_STEP,
        **kwargs,
    )
    return SparkSB3VecEnv(venv)


class SparkSB3VecEnv(VecEnv):
    """An SB3 ``VecEnv`` over a :class:`SparkVectorEnv` in ``SAME_STEP`` autoreset mode."""

    def __init__(self, venv: SparkVectorEnv):
        base = venv.unwrapped
        if not isinstance(base, SparkVectorEnv):
            raise ValueError(f"not a SparkVectorEnv: {type(base).__name__}")
        if base.metadata["autoreset_mode"] != AutoresetMode.SAME_STEP:
            raise ValueError(
                "the vector env must use AutoresetMode.SAME_STEP (SB3's autoreset), not "
                f"{base.metadata['autoreset_mode']}"
            )
        self.venv = base
        super().__init__(base.num_envs, base.single_observation_space, base.single_action_space)

    def reset(self):
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options = self._options[0] if self._options else {}
        if any(o != options for o in self._options):
            raise ValueError("SparkSB3VecEnv takes the same reset options for every env")
        obs, _ = self.venv.reset(seed=seeds, options=dict(options) or None)
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        # The worlds start stepping now, on the vector env's threads, while the caller goes
        # on; step_wait collects them.
        self.venv.step_async(actions)

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step_wait()
        dones = terminated | truncated
        final = info.get("final_info")
        contact, turn, reached = info["in_contact"], info["turn_rad"], info["target_reached"]
        infos: list[dict[str, Any]] = []
        for i in range(self.num_envs):
            d = {
                "in_contact": bool(contact[i]),
                "turn_rad": float(turn[i]),
                "target_reached": int(reached[i]),
                "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
            }
            if dones[i]:
                d["terminal_observation"] = info["final_obs"][i]
                d["in_contact"] = bool(final["in_contact"][i])
                d["turn_rad"] = float(final["turn_rad"][i])
                d["target_reached"] = int(final["target_reached"][i])
            infos.append(d)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def _indices(self, indices) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        if self._indices(indices) != list(range(self.num_envs)):
            raise ValueError("set_attr on a subset of the envs: they share one object")
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        """Per-env methods of the vector env that take the env's index first (``state``,
        ``skip_target``), and ``render``."""
        idx = self._indices(indices)
        if method_name == "render":
            frames = self.venv.render()
            return [None if frames is None else frames[i] for i in idx]
        method = getattr(self.venv, method_name)
        return [method(i, *method_args, **method_kwargs) for i in idx]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self):
        frames = self.venv.render()
        return [None] * self.num_envs if frames is None else list(frames)
