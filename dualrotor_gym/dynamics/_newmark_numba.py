"""The numba engine of :func:`~dualrotor_gym.dynamics.integrate.simulate`: constant speeds,
no force other than one seal force (evaluated inline by the seal kernels).

This wrapper lays the problem out as the kernel
(:func:`dualrotor_gym.kernels.newmark.newmark_constant_speed`) wants it: float64
C-contiguous arrays, index vectors (full model) or basis rows (reduced model) for every set
of physical DOFs, preallocated outputs; it runs the kernel in chunks (a progress bar) and
turns its outputs into a :class:`~dualrotor_gym.dynamics.results.SimulationResult`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits
from tqdm.auto import tqdm

from dualrotor_gym.dynamics._newmark_python import Plant, Speeds
from dualrotor_gym.dynamics.results import SimulationResult
from dualrotor_gym.dynamics.seal import kernel_args
from dualrotor_gym.kernels import newmark as _ik

Array = NDArray[np.float64]
Address = tuple[NDArray[np.int64], Array]
# numba's Dispatcher stub does not describe the kernel's signature
_newmark_kernel = cast(Callable[..., tuple[int, int, int]], _ik.newmark_constant_speed)


def _f64(x: NDArray[np.generic]) -> Array:
    """A writeable float64 C-contiguous copy (one compiled kernel signature)."""
    return np.array(x, dtype=np.float64, order="C")


class _Addresser:
    """Index (full model) or basis rows (reduced model) of sets of physical DOFs."""

    def __init__(self, T: Array | None, n: int) -> None:
        self.T, self.n = T, n

    def __call__(self, dofs: NDArray[np.intp]) -> Address:
        idx = np.array(dofs, dtype=np.int64)
        return idx, (_f64(self.T[dofs]) if self.T is not None else np.zeros((0, self.n)))


def _unbalance_args(plant: Plant, addr: _Addresser) -> tuple[Any, ...]:
    """The kernel's unbalance arguments: magnitude, phase, rotor, x index, x and y rows."""
    unb = plant.unb
    unb_idx, unb_rows_x = addr(np.array([ix for _, ix, _ in unb], dtype=np.intp))
    _, unb_rows_y = addr(unb_idx + 1)
    unb_mag = np.array([u.magnitude for u, _, _ in unb], dtype=np.float64)
    unb_phase = np.array([u.phase for u, _, _ in unb], dtype=np.float64)
    unb_rotor = np.array([k for _, _, k in unb], dtype=np.int64)
    return unb_mag, unb_phase, unb_rotor, unb_idx, unb_rows_x, unb_rows_y


def _seal_args(plant: Plant, J_inv: Array, w: Speeds, addr: _Addresser) -> tuple[Any, ...]:
    """The kernel's seal arguments: on/off, address, Woodbury ``Z = J^-1 Ts'``, ``Ts Z``
    and the seal kernel's parameters (placeholders without a seal force)."""
    n = J_inv.shape[0]
    seal_force = plant.seal_forces[0] if plant.seal_forces else None
    if seal_force is None:
        one = np.ones(1)
        one.flags.writeable = False
        return (False, np.zeros(0, dtype=np.int64), np.zeros((0, n)), np.zeros((n, 8)),
                np.zeros((8, 8)), 1.0, 0.0, 0.0, 1.0, 1.0, one, one, False, one, one, 4)
    seal_idx, seal_rows = addr(seal_force.dofs)
    ts = seal_rows if plant.T is not None else np.eye(n)[seal_force.dofs]
    Z = _f64(J_inv @ ts.T)
    TsZ = _f64(ts @ Z)
    # as seal.py passes them (read-only arrays): the seal kernels' compiled signature
    params = kernel_args(w[0], w[1], seal_force.params)[2:]
    return (True, seal_idx, seal_rows, Z, TsZ, *params)


def _outputs(first: SimulationResult, n_max: int, n: int, n_rec_dofs: int, seal: bool,
             record_all: bool, q: Array, v: Array) -> list[Array]:
    """Preallocated output arrays (t, q, v, seal load, q_all, v_all) with row 0 = t = 0."""
    out_t = np.zeros(n_max)
    out_q = np.zeros((n_max, n_rec_dofs))
    out_v = np.zeros((n_max, n_rec_dofs))
    out_load = np.zeros((n_max if seal else 0, 8))
    out_qa = np.zeros((n_max if record_all else 0, n))
    out_va = np.zeros_like(out_qa)
    out_q[0], out_v[0] = first.q[0], first.v[0]
    if first.seal_load is not None and seal:
        out_load[0] = first.seal_load[0]
    if record_all:
        out_qa[0], out_va[0] = q, v
    return [out_t, out_q, out_v, out_load, out_qa, out_va]


def run_numba(plant: Plant, result: SimulationResult, D: Array, J_lin: Array, q: Array,
              v: Array, a: Array, h: float, n_steps: int, w: Speeds, *, record_every: int,
              record_all: bool, divergence_limit: float, rub_clearance: float | None,
              newton_tol: float, max_newton: int, progress: bool, t_end: float
              ) -> tuple[SimulationResult, int, int, float]:
    """Steps 1..n_steps in the numba kernel; ``result`` holds the record of t = 0.

    Returns
    -------
    result : SimulationResult
        The histories (status still ``"ok"``: the caller sets it from the code).
    code, stop : int
        The kernel's stop code and the step it stopped at.
    value : float
        The value that tripped the stop, m.
    """
    n = q.size
    addr = _Addresser(plant.T, n)
    J_inv = _f64(sla.lu_solve(sla.lu_factor(J_lin), np.eye(n)))
    seal = plant.seal
    rub_on = rub_clearance is not None and seal is not None
    rub_idx, rub_rows = addr(seal) if seal is not None else addr(np.zeros(0, dtype=np.intp))
    rec_dofs = result.dofs
    rec_idx, rec_rows = addr(rec_dofs)
    first = result.finish("ok", "", t_end)  # the record of t = 0
    with_seal = bool(plant.seal_forces)
    outs = _outputs(first, n_steps // record_every + 1, n, rec_dofs.size, with_seal,
                    record_all, q, v)
    head = (_f64(plant.model.M), _f64(plant.model.K), _f64(D), J_inv, float(h), float(w[0]),
            float(w[1]))
    state = [_f64(q), _f64(v), _f64(a), np.zeros(2)]
    middle = (plant.T is not None, *_unbalance_args(plant, addr),
              *_seal_args(plant, J_inv, w, addr), *addr(plant.trans), float(divergence_limit),
              rub_on, rub_idx, rub_rows, float(rub_clearance or 0.0), float(newton_tol),
              int(max_newton), int(record_every), rec_idx, rec_rows, bool(record_all))
    info = np.zeros(1)
    chunk = max(1, -(-n_steps // 200)) if progress else n_steps
    code, stop, n_rec, done = _ik.OK, n_steps, 1, 0
    # one BLAS thread: the kernel's many small products run 2-8x slower with threads on a
    # 2-core machine (and other work keeps its own setting after the run)
    with threadpool_limits(1), tqdm(total=n_steps, disable=not progress, desc="Newmark",
                                    unit="step", mininterval=0.5, leave=False) as bar:
        while done < n_steps and code == _ik.OK:
            end = min(done + chunk, n_steps)
            code, stop, n_rec = _newmark_kernel(*head, *state, done, end, *middle, n_rec,
                                                *outs, info)
            bar.update(stop - done)
            done = end
    return _result(first, plant, outs, n_rec, w, with_seal, record_all, t_end), code, stop, \
        float(info[0])


def _result(first: SimulationResult, plant: Plant, outs: list[Array], n_rec: int, w: Speeds,
            with_seal: bool, record_all: bool, t_end: float) -> SimulationResult:
    """The kernel's first ``n_rec`` output rows as a result (physical full states)."""
    out_t, out_q, out_v, out_load, out_qa, out_va = outs
    q_all = v_all = None
    if record_all:
        q_all, v_all = out_qa[:n_rec], out_va[:n_rec]
        if plant.T is not None:
            q_all, v_all = q_all @ plant.T.T, v_all @ plant.T.T
    return SimulationResult.from_arrays(
        list(first.channels), first.dofs, first.dt, t=out_t[:n_rec], q=out_q[:n_rec],
        v=out_v[:n_rec], speeds=np.tile(np.array(w, dtype=np.float64), (n_rec, 1)),
        q_all=q_all, v_all=v_all, seal_load=out_load[:n_rec] if with_seal else None,
        status="ok", message="", t_end=t_end)
