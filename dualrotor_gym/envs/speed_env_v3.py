"""``DualRotorSealSpeed-v3``: ``DualRotorSealSpeed-v2``'s task with one factorisation a step."""

from __future__ import annotations

from typing import Any

from dualrotor_gym.envs.speed_env_v2 import DualRotorSealSpeedV2Env


class DualRotorSealSpeedV3Env(DualRotorSealSpeedV2Env):
    """``DualRotorSealSpeed-v2`` with the speed-dependent matrices formed once a step.

    Description
    -----------
    v2's plant, reward, spaces, seals, splits, HP floor and adaptive seal quadrature; only
    the integrator's varying-speed matrices differ (``speed_matrices="step"``): within a
    control step the gyroscopic damping ``wL G_LP + wH G_HP`` and the Newmark effective
    matrix are those of the mean of the step's substep speeds, formed and factorised once,
    where v2 forms and factorises them at every substep's own speeds. The unbalance force,
    the spin angles, the seal's sliding speeds and the speed commands are unchanged. A step
    costs ~2.5x less in its kernel (the 78 x 78 LU factorisations were ~60 % of v2's); the
    difference to v2 is that the gyroscopic terms see a speed off by at most 2 substeps'
    change (at the full default rates 0.12 rad/s LP, 0.16 rad/s HP: 6e-4 of the start
    speed, 1e-4 of the operating speed); what that changes is measured on the protocol
    episodes in docs/speed_v1.md ("v3"). Native vector env:
    :class:`~dualrotor_gym.envs.vector_speed_env.DualRotorSealSpeedV3VectorEnv`.

    Arguments
    ---------
    speed_matrices : str
        Default ``"step"`` (``"substep"`` gives v2's dynamics).
    **kwargs
        Every argument of ``DualRotorSealSpeed-v2``.

    Version History
    ---------------
    v3: the speed-dependent matrices once per control step (this class).
    v2: :class:`~dualrotor_gym.envs.speed_env_v2.DualRotorSealSpeedV2Env`.
    """

    def __init__(self, *, speed_matrices: str = "step", **kwargs: Any) -> None:
        super().__init__(speed_matrices=speed_matrices, **kwargs)


__all__ = ["DualRotorSealSpeedV3Env"]
