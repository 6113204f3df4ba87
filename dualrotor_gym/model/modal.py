"""Compatibility alias: moved to :mod:`dualrotor_gym.analysis.modal` (issue 10).

Re-exports that module's public names; new code imports from the new path.
"""

from dualrotor_gym.analysis.modal import OSCILLATORY_REL as OSCILLATORY_REL
from dualrotor_gym.analysis.modal import RIGID_BODY_REL as RIGID_BODY_REL
from dualrotor_gym.analysis.modal import ROTOR_DOMINANCE as ROTOR_DOMINANCE
from dualrotor_gym.analysis.modal import WHIRL_MIN_AMPLITUDE as WHIRL_MIN_AMPLITUDE
from dualrotor_gym.analysis.modal import WHIRL_TOLERANCE as WHIRL_TOLERANCE
from dualrotor_gym.analysis.modal import Array as Array
from dualrotor_gym.analysis.modal import CArray as CArray
from dualrotor_gym.analysis.modal import ModalResult as ModalResult
from dualrotor_gym.analysis.modal import block_state_matrix as block_state_matrix
from dualrotor_gym.analysis.modal import dominant_rotors as dominant_rotors
from dualrotor_gym.analysis.modal import has_rigid_body_modes as has_rigid_body_modes
from dualrotor_gym.analysis.modal import modal_analysis as modal_analysis
from dualrotor_gym.analysis.modal import rad_s_to_rpm as rad_s_to_rpm
from dualrotor_gym.analysis.modal import rotor_energy_fractions as rotor_energy_fractions
from dualrotor_gym.analysis.modal import rpm_to_rad_s as rpm_to_rad_s
from dualrotor_gym.analysis.modal import state_matrix as state_matrix
from dualrotor_gym.analysis.modal import uncoupled_blocks as uncoupled_blocks
from dualrotor_gym.analysis.modal import whirl_direction as whirl_direction
