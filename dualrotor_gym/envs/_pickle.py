"""Pickling of the seal envs: everything but the plant's derived matrices and the window.

The plant (:class:`~dualrotor_gym.envs.plant.SealPlant`) is rebuilt from the env's
arguments on loading, then given the episode's seal and unbalance and the saved state
arrays (:data:`PLANT_STATE`); the render window is not saved (a new one opens).
"""

from __future__ import annotations

from typing import Any

#: the plant's arrays that hold the state of an episode (copied into a pickle and into the
#: vector env's batch)
PLANT_STATE = ("q", "v", "a", "theta", "g", "jac", "jpiv", "jrate", "f_act", "u_cmd", "y",
               "yd", "ys", "z", "resid")


def env_getstate(env: Any) -> dict[str, Any]:
    """The env's ``__dict__`` for pickling, with the plant replaced by its state."""
    state = env.__dict__.copy()
    state.pop("_viewer")
    plant = state.pop("plant")
    state["_plant_state"] = {k: getattr(plant, k).copy() for k in PLANT_STATE}
    state["_plant_episode"] = (plant.unbalance, getattr(plant, "params", None))
    return state


def env_setstate(env: Any, state: dict[str, Any]) -> None:
    """Restore an env from :func:`env_getstate`'s dict: rebuild the plant, refill its
    state, open a new window if it renders to one."""
    saved, (unb, params) = state.pop("_plant_state"), state.pop("_plant_episode")
    env.__dict__.update(state)
    env._build_plant()
    env.plant.set_unbalance(unb)
    if params is not None:
        env.plant.set_seal(params)
    for k, val in saved.items():
        getattr(env.plant, k)[...] = val
    env._viewer = None
    env._open_viewer()
