"""dualrotor-gym: an aero-engine dual rotor with an inter-shaft graphite seal.

Physics lives in :mod:`dualrotor_gym.model` (numpy, scipy, numba only).
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
