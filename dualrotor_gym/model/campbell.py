"""Compatibility alias: moved to :mod:`dualrotor_gym.analysis.campbell` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.analysis.campbell import CRITICAL_RTOL as CRITICAL_RTOL
from dualrotor_gym.analysis.campbell import START_FRACTION as START_FRACTION
from dualrotor_gym.analysis.campbell import Array as Array
from dualrotor_gym.analysis.campbell import CampbellResult as CampbellResult
from dualrotor_gym.analysis.campbell import CriticalSpeed as CriticalSpeed
from dualrotor_gym.analysis.campbell import campbell as campbell
from dualrotor_gym.analysis.campbell import mac_matrix as mac_matrix
from dualrotor_gym.analysis.campbell import mode_labels as mode_labels
