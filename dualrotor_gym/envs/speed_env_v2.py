"""``DualRotorSealSpeed-v2``: the run-up task with the HP spool free to ride near the LP speed."""

from __future__ import annotations

from typing import Any

import numpy as np

from dualrotor_gym.envs.speed_env import HP_FLOOR_RATIO
from dualrotor_gym.envs.speed_env_v1 import GRID_RATIOS, DualRotorSealSpeedV1Env
from dualrotor_gym.errors import ParameterError

#: HP / LP ratio just below equal speeds where the seal-linearised growth is least on the
#: default seal (docs/speed_v1.md, "v2"): ``W = wL - wH = 0.005 wL``
BAND_RATIO = 0.995
#: v2's default HP floor (HP >= this x LP)
V2_HP_FLOOR = 0.95


class DualRotorSealSpeedV2Env(DualRotorSealSpeedV1Env):
    """``DualRotorSealSpeed-v1`` with the HP speed allowed below the LP speed.

    Description
    -----------
    v1's plant, reward, spaces, seals and splits, with two changes (docs/speed_v1.md has
    the measurements behind them):

    * the HP speed is kept >= ``hp_floor`` x LP (default 0.95) instead of 1.05, so a
      schedule can change the sign and size of ``W = wL - wH``, which sets the seal's
      friction-tilt coupling: holding HP at :data:`BAND_RATIO` x LP (W small and positive)
      lowers the default seal's growth rate by up to ~2 1/s at low speeds and, measured,
      keeps its self-excited vibration ~50x smaller over a run-up than the ramp does;
    * the seal force uses the adaptive quadrature (``seal_quadrature="adaptive"``, accurate
      near equal speeds, docs/seal_faces.md), about 2x slower a step than v1's fixed rule.

    The per-episode stability grid (``info["stability_grid"]``) adds the ratios
    ``hp_floor`` and :data:`BAND_RATIO`. Native vector env:
    :class:`~dualrotor_gym.envs.vector_speed_env.DualRotorSealSpeedV2VectorEnv`.

    Arguments
    ---------
    hp_floor : float
        In (0, 1.05]: the lowest HP / LP speed ratio (default 0.95).
    seal_quadrature : str
        Default ``"adaptive"``.
    **kwargs
        Every argument of ``DualRotorSealSpeed-v1``.

    Version History
    ---------------
    v3: the speed-dependent matrices once per control step:
    :class:`~dualrotor_gym.envs.speed_env_v3.DualRotorSealSpeedV3Env`.
    v2: HP floor 0.95 x LP, adaptive seal quadrature (this class).
    v1: :class:`~dualrotor_gym.envs.speed_env_v1.DualRotorSealSpeedV1Env`.
    """

    def __init__(self, *, hp_floor: float = V2_HP_FLOOR, seal_quadrature: str = "adaptive",
                 **kwargs: Any) -> None:
        if not (isinstance(hp_floor, (int, float)) and 0.0 < hp_floor <= HP_FLOOR_RATIO):
            raise ParameterError(f"hp_floor must be a number in (0, {HP_FLOOR_RATIO}], got "
                                 f"{hp_floor!r}")
        super().__init__(seal_quadrature=seal_quadrature, **kwargs)
        self.hp_floor = float(hp_floor)
        ratios = {self.hp_floor, BAND_RATIO, *GRID_RATIOS, self.ratio}
        self.grid_ratio = np.array(sorted(r for r in ratios if r >= self.hp_floor))
        self.grid_growth = np.zeros((self.grid_lp.size, self.grid_ratio.size))


__all__ = ["BAND_RATIO", "V2_HP_FLOOR", "DualRotorSealSpeedV2Env"]
