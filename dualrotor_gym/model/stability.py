"""Compatibility alias: moved to :mod:`dualrotor_gym.analysis.stability` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.analysis.stability import SCANNABLE as SCANNABLE
from dualrotor_gym.analysis.stability import Array as Array
from dualrotor_gym.analysis.stability import SpeedStability as SpeedStability
from dualrotor_gym.analysis.stability import StabilityMap as StabilityMap
from dualrotor_gym.analysis.stability import growth_rate as growth_rate
from dualrotor_gym.analysis.stability import seal_modes as seal_modes
from dualrotor_gym.analysis.stability import stability_boundary as stability_boundary
from dualrotor_gym.analysis.stability import stability_map as stability_map
from dualrotor_gym.analysis.stability import stability_vs_speed as stability_vs_speed
from dualrotor_gym.analysis.stability import with_seal as with_seal
from dualrotor_gym.analysis.stability import zero_crossings as zero_crossings
