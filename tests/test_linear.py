"""Linear state space: poles equal the modal analysis, input/output maps equal simulation."""

from __future__ import annotations

import numpy as np
import pytest

from dualrotor_gym.analysis.linear import discretize, state_space
from dualrotor_gym.analysis.modal import rpm_to_rad_s
from dualrotor_gym.analysis.stability import growth_rate, seal_modes
from dualrotor_gym.dynamics.excitation import ConstantSpeed
from dualrotor_gym.dynamics.integrate import simulate
from dualrotor_gym.dynamics.reduction import reduce_model
from dualrotor_gym.dynamics.seal import SealParams
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.fe.assembly import RotorSystem, assemble

WL, WH = rpm_to_rad_s(10780.0), rpm_to_rad_s(14000.0)
SEAL = SealParams(k_s=5e7, N0=50.0, mu=0.3, r_s=0.04)


@pytest.fixture(scope="module")
def system() -> RotorSystem:
    return assemble()


def _io(system: RotorSystem) -> tuple[np.ndarray, np.ndarray]:
    act = np.array([*system.bearing_dofs("2#"), *system.bearing_dofs("3#")])
    return act, act  # collocated: force and displacement at the same DOFs


def test_poles_are_the_seal_coupled_modes(system: RotorSystem) -> None:
    act, sen = _io(system)
    ss = state_space(system, WL, WH, act, sen, seal=SEAL)
    m = seal_modes(system, WL, WH, SEAL)
    # the same eigenproblem in another form: the least stable pole matches to round-off of
    # a 488-state eigensolve. Round-off moves a complex eigenvalue by a fraction of its
    # modulus, not of its real part (here 4.0 of |lambda| = 372 1/s): measured 2.5e-9 and
    # 4.2e-9 1/s (7e-12 and 1.1e-11 of |lambda|) on the session-23 machine with two BLAS
    # thread set-ups, below 4e-9 on the earlier one; 1e-10 of |lambda| leaves ~10x
    lam = ss.poles[np.argmax(ss.poles.real)]
    assert lam.real == pytest.approx(growth_rate(m)[0], abs=1e-10 * abs(lam))
    rom = state_space(reduce_model(system, 60), WL, WH, act, sen, seal=SEAL)
    # 60 modes + static shapes: the growth rate within 1e-4 (experiments/convergence)
    assert np.max(rom.poles.real) == pytest.approx(growth_rate(m)[0], rel=1e-4)


def test_zoh_step_response_matches_newmark(system: RotorSystem) -> None:
    """A constant force at 2#.x from rest: the exact ZOH model against Newmark (linear,
    no seal) at fine dt; they differ by Newmark's O((w dt)^2) error only."""
    rom = reduce_model(system, 60)
    act, sen = _io(system)
    dt = 2e-5
    ss = discretize(state_space(rom, WL, WH, act[:1], sen[:1]), dt)
    n_steps = 1000
    x = np.zeros(ss.A.shape[0])
    y = np.empty(n_steps + 1)
    y[0] = 0.0
    for k in range(n_steps):
        x = ss.A @ x + ss.B[:, 0] * 100.0
        y[k + 1] = (ss.C @ x)[0]

    class Constant:
        dofs = act[:1]

        def evaluate(self, q, v, wl, wh):  # type: ignore[no-untyped-def]
            return np.array([100.0]), np.zeros((1, 1)), np.zeros((1, 1))

    res = simulate(rom, ConstantSpeed(WL, WH), n_steps * dt, dt, forces=[Constant()],
                   engine="python")
    newmark = res.channel("2#.x")
    err = np.max(np.abs(newmark - y)) / np.max(np.abs(y))
    # Newmark's relative error on the modes that respond (up to ~2 kHz, w dt <= 0.25):
    # (w dt)^2/12 ~ 5e-3 on the highest, far less on the dominant low ones: 1e-2 bounds it
    assert err < 1e-2



def test_dc_gain_is_the_full_model_flexibility(system: RotorSystem) -> None:
    """-C A^-1 B is the static flexibility at the collocated supports; the reduced model's
    static correction at those DOFs makes it equal the full model's K^-1 there (Galerkin
    is exact for loads whose static shapes are in the basis)."""
    act, sen = _io(system)
    ss = state_space(reduce_model(system, 20), WL, WH, act, sen)
    dc = -ss.C @ np.linalg.solve(ss.A, ss.B)
    flex = np.linalg.inv(system.K)[np.ix_(sen, act)]
    np.testing.assert_allclose(dc, flex, rtol=1e-8, atol=1e-8 * np.max(np.abs(flex)))


def test_bad_arguments(system: RotorSystem) -> None:
    act, sen = _io(system)
    with pytest.raises(ParameterError, match="outputs must be"):
        state_space(system, WL, WH, act, sen, outputs="acceleration")
    with pytest.raises(ParameterError, match="actuator_dofs must be"):
        state_space(system, WL, WH, np.array([10**6]), sen)
    with pytest.raises(ParameterError, match="already discrete"):
        discretize(discretize(state_space(system, WL, WH, act, sen), 1e-4), 1e-4)
