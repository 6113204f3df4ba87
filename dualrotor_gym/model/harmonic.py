"""Compatibility alias: moved to :mod:`dualrotor_gym.analysis.harmonic` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.analysis.harmonic import Array as Array
from dualrotor_gym.analysis.harmonic import unbalance_steady_state as unbalance_steady_state
