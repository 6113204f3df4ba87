"""Observation features for PPO policies on the speed task (``PPOConfig.features``).

``"speed_errors"`` (:class:`SpeedErrorFeatures`): the raw observation followed by the
spools' relative tracking errors and the HP / LP speed ratio, each passed through
``tanh`` at a fixed scale, computed from the observation alone (no privileged state):

================  ================================================  =======================
feature           value                                             scale
================  ================================================  =======================
LP, HP error      ``tanh(e_k / s)``, ``e_k = (t_k - w_k) / t_k``    ``s``: each of
                                                                    :data:`ERROR_SCALES`
speed ratio       ``tanh((w_H / w_L - 1) / s_r)``                   :data:`RATIO_SCALE`
================  ================================================  =======================

``w_k``: the spool speeds, ``t_k``: their operating-point targets (LP from the
observation's last entry, HP = the operating ratio x LP), rad/s, read from the observation
as :class:`agents.speed.RampAgent` reads them.

Why: the observation gives the speeds and the target in units of the operating speeds, so
a 1 % tracking error is a difference of ~0.01 between two inputs of ~1, and holding the
target needs an action that changes sign across it. A 64x64 ``tanh`` network fitted to the
planner (which commands ``clip((t - w) / rate_step)``, a step at this resolution) landed
the LP 2 % over its target and drifted there (docs/speed_v1.md); the ``tanh`` of the error
at 0.3 % and 3 % gives the network that step at the resolution the 1 % band needs. The
ratio feature resolves the sign of ``W = wL - wH`` (the seal's friction-tilt coupling) at
1 %. The extractor has no parameters; actor and critic share it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from agents.ppo_config import FEATURES

#: the relative tracking-error scales of the ``tanh`` features (-)
ERROR_SCALES = (0.003, 0.03)
#: the scale of the speed-ratio feature (-)
RATIO_SCALE = 0.01

__all__ = ["ERROR_SCALES", "FEATURES", "RATIO_SCALE", "SpeedErrorFeatures",
           "features_kwargs"]


class SpeedErrorFeatures(BaseFeaturesExtractor):
    """The observation and the features of the module notes (``features_dim`` = the
    observation's size + 2 x len(``error_scales``) + 1).

    Parameters
    ----------
    observation_space : gymnasium.spaces.Box
        The speed env's observation space (1-D).
    i_speed : int
        Index of the LP speed entry (the HP entry follows it).
    w_op : (float, float)
        The operating speeds the speed entries are divided by, rad/s (> 0).
    ratio : float
        The operating HP / LP ratio (> 0).
    error_scales : tuple of float
        Scales of the error features (> 0; default :data:`ERROR_SCALES`).
    ratio_scale : float
        Scale of the ratio feature (> 0; default :data:`RATIO_SCALE`).
    """

    w_op: torch.Tensor
    scales: torch.Tensor

    def __init__(self, observation_space: gym.spaces.Box, i_speed: int,
                 w_op: tuple[float, float], ratio: float,
                 error_scales: tuple[float, ...] = ERROR_SCALES,
                 ratio_scale: float = RATIO_SCALE) -> None:
        shape = observation_space.shape
        if shape is None or len(shape) != 1:
            raise ValueError(f"SpeedErrorFeatures needs a 1-D observation space, got {shape}")
        n = int(shape[0])
        if not 0 <= int(i_speed) <= n - 3:
            raise ValueError(f"i_speed must be in [0, {n - 3}] for an observation of size {n}, "
                             f"got {i_speed!r}")
        w = np.asarray(w_op, dtype=np.float64)
        scales = np.asarray(error_scales, dtype=np.float64)
        checks = {"w_op": w, "ratio": np.array([ratio]), "error_scales": scales,
                  "ratio_scale": np.array([ratio_scale])}
        for name, v in checks.items():
            if v.size == 0 or not (np.all(np.isfinite(v)) and np.all(v > 0)):
                raise ValueError(f"{name} must be finite and > 0, got {v.tolist()!r}")
        if w.shape != (2,):
            raise ValueError(f"w_op must hold the two operating speeds, got {w.tolist()!r}")
        super().__init__(observation_space, n + 2 * scales.size + 1)
        self.i_speed = int(i_speed)
        self.register_buffer("w_op", torch.as_tensor(w, dtype=torch.float32))
        self.register_buffer("scales", torch.as_tensor(scales, dtype=torch.float32))
        self.ratio, self.ratio_scale = float(ratio), float(ratio_scale)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        w = obs[:, self.i_speed:self.i_speed + 2] * self.w_op          # rad/s
        t_l = obs[:, -1:] * self.w_op[0]
        tgt = torch.cat([t_l, self.ratio * t_l], dim=1)
        err = (tgt - w) / tgt.clamp_min(1e-9)                          # (n, 2)
        e = torch.tanh(err[:, :, None] / self.scales).flatten(1)       # (n, 2 n_scales)
        r = torch.tanh((w[:, 1:2] / w[:, 0:1].clamp_min(1e-9) - 1.0) / self.ratio_scale)
        return torch.cat([obs, e, r], dim=1)


def features_kwargs(name: str, env: Any) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` entries for the features ``name`` (:data:`FEATURES`) on
    ``env`` (a speed env for ``"speed_errors"``: ValueError otherwise)."""
    if name == "none":
        return {}
    if name != "speed_errors":
        raise ValueError(f"features must be one of {FEATURES}, got {name!r}")
    from agents.speed import RampAgent  # the observation's layout, read in one place

    try:
        layout = RampAgent(env)
    except ValueError as exc:
        raise ValueError(f"features='speed_errors' needs a DualRotorSealSpeed env: {exc}"
                         ) from None
    return {"features_extractor_class": SpeedErrorFeatures,
            "features_extractor_kwargs": {"i_speed": layout.i_speed,
                                          "w_op": tuple(float(x) for x in layout.w_op),
                                          "ratio": layout.ratio}}
