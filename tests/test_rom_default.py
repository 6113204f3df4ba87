"""The default reduced-model size: 60 retained modes meet the accuracy criteria, 50 do not.

``experiments/convergence/rom_accuracy.py`` chose ``n_modes = 60`` as the smallest count
(of 10, 20, ..., 80) whose seal-coupled reduced model has, against the full model at the
operating point, frequency errors <= 1e-4 (relative) over the lowest 14 damped modes,
growth-rate error <= 1 % on the least stable mode and time-domain amplitude errors <= 1 %.
The frequency criterion is the binding one (the time-domain and growth-rate errors pass
from 40 modes on), so this test pins it cheaply through the linearised model of the
unstable case (k_s = 5e7 N/m), without a time integration.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from dualrotor_gym.analysis.modal import modal_analysis, rpm_to_rad_s
from dualrotor_gym.analysis.stability import with_seal
from dualrotor_gym.dynamics.reduction import reduce_model
from dualrotor_gym.dynamics.seal import SealParams
from dualrotor_gym.fe.assembly import assemble

DEFAULT_N_MODES = 60  # the choice of experiments/convergence/rom_accuracy.py
FREQ_TOL, GROWTH_TOL = 1e-4, 1e-2  # the criteria


def test_default_mode_count_meets_the_linear_criteria_in_the_unstable_case() -> None:
    system = assemble()
    wl, wh = rpm_to_rad_s(10780.0), rpm_to_rad_s(14000.0)
    coupled = with_seal(system, wl, wh, SealParams(k_s=5e7, N0=50.0, mu=0.3, r_s=0.04))
    lam_full = modal_analysis(coupled, wl, wh, n_modes=40).eigenvalues
    low = lam_full[:14]
    i_ls = int(np.argmax(lam_full.real))
    assert lam_full[i_ls].real > 1.0  # the case is unstable: there is a growth rate to pin

    def errors(n_modes: int) -> tuple[float, float]:
        """(max relative frequency error over the lowest 14 modes, relative growth-rate
        error of the least stable mode) of the Galerkin-reduced seal-coupled model."""
        T = reduce_model(system, n_modes).T
        k, d = T.T @ coupled.K @ T, T.T @ coupled.damping(wl, wh) @ T  # T' M T = I
        r = T.shape[1]
        a = np.block([[np.zeros((r, r)), np.eye(r)], [-k, -d]])
        lam = sla.eigvals(a)
        lam = lam[lam.imag > 0]
        near = [lam[np.argmin(np.abs(lam - lf))] for lf in (*low, lam_full[i_ls])]
        f_err = max(abs(m.imag - lf.imag) / lf.imag for m, lf in zip(near, low, strict=False))
        g_err = abs(near[-1].real - lam_full[i_ls].real) / abs(lam_full[i_ls].real)
        return float(f_err), float(g_err)

    f60, g60 = errors(DEFAULT_N_MODES)
    # observed 1.2e-5 and 1.0e-6: the criteria themselves are the tolerances, with margins of
    # 8x and 1e4x for round-off and small model edits (e.g. a recalibrated damping)
    assert f60 <= FREQ_TOL
    assert g60 <= GROWTH_TOL
    # ...and 50 modes miss the frequency criterion (observed 1.45e-4, on the HP pitching mode
    # H2+ near 120 Hz), so 60 is the smallest tested count that meets it; a tighter bound
    # than 1e-4 here would make the test fragile, a looser one would not pin the choice.
    # If a model edit makes this fail, 50 modes have become enough: re-run rom_accuracy.py
    # and revisit the default rather than loosen the bound.
    f50, _ = errors(DEFAULT_N_MODES - 10)
    assert f50 > FREQ_TOL
