"""Compatibility alias: moved to :mod:`dualrotor_gym.dynamics.results` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.dynamics.results import SEAL_LOAD_COLUMNS as SEAL_LOAD_COLUMNS
from dualrotor_gym.dynamics.results import STATUSES as STATUSES
from dualrotor_gym.dynamics.results import Array as Array
from dualrotor_gym.dynamics.results import SimulationResult as SimulationResult
