"""Compatibility alias: moved to :mod:`dualrotor_gym.dynamics.seal` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.dynamics.seal import DOF_NAMES as DOF_NAMES
from dualrotor_gym.dynamics.seal import LOAD_NAMES as LOAD_NAMES
from dualrotor_gym.dynamics.seal import SealFace as SealFace
from dualrotor_gym.dynamics.seal import SealForce as SealForce
from dualrotor_gym.dynamics.seal import SealParams as SealParams
from dualrotor_gym.dynamics.seal import kernel_args as kernel_args
from dualrotor_gym.dynamics.seal import seal_jacobian as seal_jacobian
from dualrotor_gym.dynamics.seal import seal_linearisation as seal_linearisation
from dualrotor_gym.dynamics.seal import seal_load as seal_load
