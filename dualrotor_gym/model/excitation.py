"""Compatibility alias: moved to :mod:`dualrotor_gym.dynamics.excitation` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.dynamics.excitation import DEFAULT_MODEL_UNBALANCE as DEFAULT_MODEL_UNBALANCE
from dualrotor_gym.dynamics.excitation import G2_5 as G2_5
from dualrotor_gym.dynamics.excitation import ConstantSpeed as ConstantSpeed
from dualrotor_gym.dynamics.excitation import SpeedFunction as SpeedFunction
from dualrotor_gym.dynamics.excitation import SpeedRamp as SpeedRamp
from dualrotor_gym.dynamics.excitation import SpeedSchedule as SpeedSchedule
from dualrotor_gym.dynamics.excitation import Unbalance as Unbalance
from dualrotor_gym.dynamics.excitation import balance_grade_unbalance as balance_grade_unbalance
from dualrotor_gym.dynamics.excitation import unbalance_force as unbalance_force
