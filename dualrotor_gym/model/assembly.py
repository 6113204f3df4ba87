"""Compatibility alias: moved to :mod:`dualrotor_gym.fe.assembly` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.fe.assembly import DOF_NAMES as DOF_NAMES
from dualrotor_gym.fe.assembly import N_DOF_NODE as N_DOF_NODE
from dualrotor_gym.fe.assembly import Array as Array
from dualrotor_gym.fe.assembly import NodeInfo as NodeInfo
from dualrotor_gym.fe.assembly import RotorSystem as RotorSystem
from dualrotor_gym.fe.assembly import assemble as assemble
