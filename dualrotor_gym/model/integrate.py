"""Compatibility alias: moved to :mod:`dualrotor_gym.dynamics.integrate` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.dynamics.integrate import ENGINES as ENGINES
from dualrotor_gym.dynamics.integrate import Array as Array
from dualrotor_gym.dynamics.integrate import NonlinearForce as NonlinearForce
from dualrotor_gym.dynamics.integrate import recorded_dofs as recorded_dofs
from dualrotor_gym.dynamics.integrate import simulate as simulate
