"""Compatibility alias: moved to :mod:`dualrotor_gym.analysis.linear` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.analysis.linear import Array as Array
from dualrotor_gym.analysis.linear import StateSpace as StateSpace
from dualrotor_gym.analysis.linear import discretize as discretize
from dualrotor_gym.analysis.linear import state_space as state_space
