"""Compatibility alias: moved to :mod:`dualrotor_gym.dynamics.reduction` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.dynamics.reduction import DEGENERATE_RTOL as DEGENERATE_RTOL
from dualrotor_gym.dynamics.reduction import Array as Array
from dualrotor_gym.dynamics.reduction import ReducedModel as ReducedModel
from dualrotor_gym.dynamics.reduction import canonical_modes as canonical_modes
from dualrotor_gym.dynamics.reduction import default_retained_dofs as default_retained_dofs
from dualrotor_gym.dynamics.reduction import reduce_model as reduce_model
