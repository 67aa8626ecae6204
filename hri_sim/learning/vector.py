"""The batched kinematic environment as a Stable-Baselines3 ``VecEnv``.

Stable-Baselines3 does not take a Gymnasium ``VectorEnv``: its ``VecEnv`` is its own
interface (``step_async``/``step_wait``, one info dict per environment, the last
observation of an episode in ``terminal_observation``, ``TimeLimit.truncated`` for a
time limit). ``BatchVecEnv`` is that small adapter over
hri_sim.envs.batch.EyeContactBatchEnv, giving what ``DummyVecEnv`` over N
``EyeContact-v1`` environments gives (observations, rewards as float32, dones, the
infos training reads), so that a training sees the same numbers either way
(tests/test_batch_env.py trains both and compares the models).

Only imported when a training starts (Stable-Baselines3 is the optional extra).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from hri_sim.envs.batch import EyeContactBatchEnv


class BatchVecEnv(VecEnv):
    """Stable-Baselines3's VecEnv over one EyeContactBatchEnv."""

    def __init__(self, batch: EyeContactBatchEnv):
        self.batch = batch
        super().__init__(batch.num_envs, batch.single_observation_space,
                         batch.single_action_space)
        self._actions = None

    def reset(self):
        seeds = [None if s is None else int(s) for s in self._seeds]
        obs, _ = self.batch.reset(seed=None if all(s is None for s in seeds) else seeds)
        self.reset_infos = [{} for _ in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, reward, terminated, truncated, infos = self.batch.step(self._actions)
        dones = terminated | truncated
        out: list[dict[str, Any]] = [{"TimeLimit.truncated": bool(truncated[i] and not terminated[i])}
                                     for i in range(self.num_envs)]
        if dones.any():
            for i in np.flatnonzero(dones):
                out[i]["terminal_observation"] = infos["final_obs"][i].copy()
        return obs, reward.astype(np.float32), dones, out

    def close(self) -> None:
        self.batch.close()

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        """The batch's attribute, once per environment of ``indices`` (they share it)."""
        return [getattr(self.batch, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.batch, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        result = getattr(self.batch, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._get_indices(indices))


__all__ = ["BatchVecEnv"]
