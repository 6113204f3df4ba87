"""Stable-Baselines3 adapter: a Gymnasium 1.x ``VectorEnv`` seen through SB3's ``VecEnv`` API.

SB3 2.x builds its own vector envs from single envs (``DummyVecEnv``, ``SubprocVecEnv``)
and cannot take a Gymnasium vector env. :class:`GymnasiumVecEnvAdapter` wraps one (e.g.
the native :class:`~dualrotor_gym.envs.vector_env.DualRotorSealVectorEnv`)::

    import gymnasium as gym
    from stable_baselines3 import PPO
    from dualrotor_gym.envs.sb3 import GymnasiumVecEnvAdapter

    venv = gym.make_vec("DualRotorSeal-v0", num_envs=8, vectorization_mode="vector_entry_point")
    model = PPO("MlpPolicy", GymnasiumVecEnvAdapter(venv)).learn(10_000)

Conventions translated:

* SB3 auto-resets in the same step: when env ``i``'s episode ends, the returned
  observation is already the first one of its next episode and the last one is in
  ``infos[i]["terminal_observation"]``; ``infos[i]["TimeLimit.truncated"]`` is true when
  the episode was truncated and not terminated (SB3's bootstrapping flag). The adapter
  resets the ended envs at once with ``reset(options={"reset_mask": done})`` (supported
  by Gymnasium's own vector envs and ours), so the wrapped env never sees a ``NEXT_STEP``
  autoreset step.
* Infos: the batched dict with ``_key`` masks becomes a list of per-env dicts (masked-out
  entries left out, nested dicts kept nested).
* Seeds: :meth:`seed` (SB3's base method) stores ``seed + i`` per env; the next
  :meth:`reset` passes them on as a list, then forgets them; options likewise.
* Attributes and methods: the sub-envs of a native vector env share one object, so
  :meth:`get_attr`, :meth:`set_attr` and :meth:`env_method` act on the wrapped vector env
  itself and return one entry per requested index.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)


def unbatch_info(info: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """Per-env dicts from a Gymnasium vector info dict (``key`` arrays, ``_key`` masks).

    Parameters
    ----------
    info : dict
        Batched info: ``info[key][i]`` is env ``i``'s value where ``info["_" + key][i]``.
    n : int
        Number of envs.

    Returns
    -------
    list of dict
        ``n`` dicts; NumPy scalars become Python scalars, arrays stay arrays.
    """
    out: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, val in info.items():
        if key.startswith("_") and key[1:] in info:
            continue
        mask = info.get(f"_{key}", np.ones(n, dtype=np.bool_))
        if isinstance(val, dict):
            sub = unbatch_info(val, n)
            for i in np.flatnonzero(mask):
                out[i][key] = sub[i]
            continue
        for i in np.flatnonzero(mask):
            v = val[i]
            out[i][key] = v.item() if isinstance(v, np.generic) else v
    return out


class GymnasiumVecEnvAdapter(VecEnv):
    """SB3 ``VecEnv`` over a Gymnasium ``VectorEnv`` (Box/Discrete spaces, NEXT_STEP
    autoreset or one that honours ``reset_mask``).

    Parameters
    ----------
    venv : gymnasium.vector.VectorEnv
        The vector env; its ``single_observation_space`` / ``single_action_space`` become
        the adapter's spaces.
    """

    def __init__(self, venv: gym.vector.VectorEnv) -> None:
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space,
                         venv.single_action_space)
        self._actions: NDArray[Any] | None = None

    def reset(self) -> VecEnvObs:
        """Reset every env with the stored seeds/options; the observations."""
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        opts = self._options[0] if self._options and self._options[0] else None
        obs, info = self.venv.reset(seed=seeds, options=opts)  # type: ignore[arg-type]
        self.reset_infos = unbatch_info(info, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return np.asarray(obs)

    def step_async(self, actions: np.ndarray) -> None:
        """Store the actions, ``(num_envs, *action_shape)``."""
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        """Step, then reset the envs that ended (SB3 convention, see the module notes)."""
        if self._actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        obs, rew, term, trunc, info = self.venv.step(self._actions)
        self._actions = None
        obs = np.array(obs)
        infos = unbatch_info(info, self.num_envs)
        done = np.logical_or(term, trunc)
        if done.any():
            new_obs, reset_info = self.venv.reset(options={"reset_mask": done.copy()})
            resets = unbatch_info(reset_info, self.num_envs)
            for i in np.flatnonzero(done):
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
                self.reset_infos[i] = resets[i]
                obs[i] = np.asarray(new_obs)[i]
        return obs, np.asarray(rew, dtype=np.float32), done, infos

    def close(self) -> None:
        """Close the wrapped vector env."""
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """``getattr(venv, attr_name)`` once per requested index."""
        val = getattr(self.venv, attr_name)
        return [val for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """``setattr(venv, attr_name, value)`` (shared by all sub-envs)."""
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        """Call ``venv.<method_name>`` once and return its result per requested index."""
        res = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [res for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper],
                       indices: VecEnvIndices = None) -> list[bool]:
        """Sub-envs of a vector env carry no ``gymnasium.Wrapper``: all False."""
        return [False for _ in self._get_indices(indices)]

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seeds ``seed + i`` for the next :meth:`reset` (SB3's convention)."""
        return super().seed(seed)
