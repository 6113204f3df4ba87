"""Compatibility alias: moved to :mod:`dualrotor_gym.fe.elements` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.fe.elements import XZ_PLANE as XZ_PLANE
from dualrotor_gym.fe.elements import YZ_PLANE as YZ_PLANE
from dualrotor_gym.fe.elements import Array as Array
from dualrotor_gym.fe.elements import beam_matrices as beam_matrices
from dualrotor_gym.fe.elements import bearing_matrices as bearing_matrices
from dualrotor_gym.fe.elements import cowper_shear_coefficient as cowper_shear_coefficient
from dualrotor_gym.fe.elements import disk_matrices as disk_matrices
from dualrotor_gym.fe.elements import section_properties as section_properties
from dualrotor_gym.fe.elements import timoshenko_shape as timoshenko_shape
