"""The common interface of every controller: stable-baselines3's ``predict``.

An :class:`Agent` maps observations of a seal environment to actions in [-1, 1]::

    action, state = agent.predict(obs, state=None, episode_start=None, deterministic=False)

exactly as an SB3 model does, so ``stable_baselines3.common.evaluation.evaluate_policy``
and this project's :mod:`agents.evaluate` run every agent alike. ``obs`` is one
observation ``(n_obs,)`` or a batch ``(n_envs, n_obs)``; the action has the matching shape
``(n_act,)`` or ``(n_envs, n_act)``, float32, clipped to the action space.

State (estimators, filters, differentiators) follows SB3's recurrent-policy convention: the
returned ``state`` is passed back on the next call, and rows whose ``episode_start`` is
true start afresh. For convenience, ``state=None`` means "the agent's own last state"
(kept in the agent, also reset by :meth:`Agent.reset` or by a change of batch size), so a
plain ``a, _ = agent.predict(obs)`` loop works too, provided ``episode_start`` (or
:meth:`Agent.reset`) marks each new episode. Stateless agents return ``None``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class Agent:
    """Base class: validation, batching, state bookkeeping around :meth:`_act`.

    Subclasses implement :meth:`_act` (and, if stateful, :meth:`initial_state` and
    :meth:`reset_rows`).

    Parameters
    ----------
    observation_space, action_space : gymnasium.spaces.Box
        The single environment's spaces.
    """

    #: short name used by :func:`agents.make_agent` and the evaluation reports
    name = "agent"

    def __init__(self, observation_space: gym.spaces.Box, action_space: gym.spaces.Box) -> None:
        if not isinstance(observation_space, gym.spaces.Box) or not isinstance(
                action_space, gym.spaces.Box):
            raise TypeError("agents need Box observation and action spaces")
        self.observation_space = observation_space
        self.action_space = action_space
        self.n_obs = int(np.prod(observation_space.shape))
        self.n_act = int(np.prod(action_space.shape))
        self._state: Any = None
        self._batch = 0

    # ---------------------------------------------------------------- subclass hooks
    def initial_state(self, n_envs: int) -> Any:
        """State at an episode start for ``n_envs`` envs (None: stateless)."""
        return None

    def reset_rows(self, state: Any, rows: NDArray[np.bool_]) -> Any:
        """``state`` with the rows ``rows`` (bool, ``(n_envs,)``) at their initial value."""
        return state

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        """Actions ``(n_envs, n_act)`` (unclipped) and the next state from ``obs``
        ``(n_envs, n_obs)`` (float64, finite)."""
        raise NotImplementedError

    # ---------------------------------------------------------------- public API
    def reset(self) -> None:
        """Forget the internal state (the next call starts an episode)."""
        self._state = None
        self._batch = 0

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = False) -> tuple[NDArray[np.float32], Any]:
        """SB3's ``predict``: action(s) for ``observation`` and the next state.

        Parameters
        ----------
        observation : array_like
            ``(n_obs,)`` or ``(n_envs, n_obs)``, in the environment's observation units.
        state : optional
            The state returned by the previous call (None: the agent's own).
        episode_start : array_like of bool, optional
            ``(n_envs,)``: rows that begin a new episode.
        deterministic : bool
            Ignored by deterministic controllers; PPO takes the distribution's mode.

        Returns
        -------
        action : ndarray of float32
            ``(n_act,)`` or ``(n_envs, n_act)``, in [-1, 1].
        state
            The next state (None for stateless agents).
        """
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        if single:
            obs = obs[None, :]
        if obs.ndim != 2 or obs.shape[1] != self.n_obs:
            raise ValueError(f"observation must have shape ({self.n_obs},) or "
                             f"(n_envs, {self.n_obs}), got {np.shape(observation)}")
        if not np.all(np.isfinite(obs)):
            raise ValueError("observation must be finite")
        n = obs.shape[0]
        own = state is None
        if own:
            if self._state is None or self._batch != n:
                self._state, self._batch = self.initial_state(n), n
            state = self._state
        if episode_start is not None:
            rows = np.asarray(episode_start, dtype=bool).reshape(-1)
            if rows.shape != (n,):
                raise ValueError(f"episode_start must have shape ({n},), got "
                                 f"{np.shape(episode_start)}")
            if rows.any():
                state = self.reset_rows(state, rows)
        act, state = self._act(obs, state, deterministic)
        lo, hi = self.action_space.low, self.action_space.high
        out = np.clip(np.asarray(act, dtype=np.float64).reshape(n, self.n_act), lo, hi)
        if own:
            self._state = state
        action = out.astype(np.float32)
        return (action[0] if single else action), state


class ZeroAgent(Agent):
    """No control: every action is zero (the uncontrolled floor)."""

    name = "zero"

    def _act(self, obs: NDArray[np.float64], state: Any, deterministic: bool
             ) -> tuple[Array, Any]:
        return np.zeros((obs.shape[0], self.n_act)), state
