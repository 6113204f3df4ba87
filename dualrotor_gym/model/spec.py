"""Compatibility alias: moved to :mod:`dualrotor_gym.fe.spec` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.fe.spec import DAMPING_SCOPES as DAMPING_SCOPES
from dualrotor_gym.fe.spec import DEFAULT_MODEL as DEFAULT_MODEL
from dualrotor_gym.fe.spec import DEFAULT_SEAL_RADIUS as DEFAULT_SEAL_RADIUS
from dualrotor_gym.fe.spec import ROTOR_NAMES as ROTOR_NAMES
from dualrotor_gym.fe.spec import BeamSpec as BeamSpec
from dualrotor_gym.fe.spec import BearingSpec as BearingSpec
from dualrotor_gym.fe.spec import DiskSpec as DiskSpec
from dualrotor_gym.fe.spec import Material as Material
from dualrotor_gym.fe.spec import RotorSpec as RotorSpec
from dualrotor_gym.fe.spec import RotorSystemSpec as RotorSystemSpec
from dualrotor_gym.fe.spec import SealLocation as SealLocation
from dualrotor_gym.fe.spec import load_spec as load_spec
from dualrotor_gym.fe.spec import refine as refine
from dualrotor_gym.fe.spec import spec_from_dict as spec_from_dict
