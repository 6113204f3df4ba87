"""Figures of the FE model and its modes (matplotlib is imported lazily).

- :func:`plot_campbell`: Campbell diagram with 1x LP / 1x HP lines and critical speeds
  (the paper's Fig. 6, both rotors in one picture).
- :func:`plot_mode_shapes`: deflected shapes along the engine axis (the paper's Fig. 7).
- :func:`plot_rotor`: the beam model's cross-sections, disks, bearings and seal (Fig. 2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dualrotor_gym.analysis.campbell import CampbellResult
from dualrotor_gym.analysis.modal import ModalResult, rad_s_to_rpm
from dualrotor_gym.fe.assembly import N_DOF_NODE, RotorSystem
from dualrotor_gym.plots._mpl import pyplot as _plt

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

ROTOR_COLORS = {"LP": "tab:blue", "HP": "tab:red", "coupled": "tab:purple"}


def plot_campbell(c: CampbellResult, ax: Axes | None = None,
                  operating_lp_rpm: float | None = None) -> Figure:
    """Campbell diagram: damped frequency (Hz) versus LP speed (rpm), HP speed on top.

    Forward branches are solid, backward dashed, colored by dominant rotor; the 1x LP and
    1x HP lines are black; forward critical speeds excited by the rotor's own unbalance
    are circled and labelled.
    """
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(10.5, 6))
    else:
        fig = ax.figure
    rpm = np.array([rad_s_to_rpm(w) for w in c.lp_speeds])
    for j, (name, rotor) in enumerate(zip(c.branches, c.rotor, strict=True)):
        w = c.whirl[:, j]
        style = "-" if np.mean(w == "FW") >= 0.5 else "--"
        ax.plot(rpm, c.frequency_hz[:, j], style, color=ROTOR_COLORS.get(rotor, "gray"), lw=1.4)
        k = int(0.92 * (len(rpm) - 1))
        ax.annotate(name + ("+" if style == "-" else "-"), (rpm[k], c.frequency_hz[k, j]),
                    fontsize=7, color=ROTOR_COLORS.get(rotor, "gray"),
                    xytext=(2, 2), textcoords="offset points")
    ratio = float(c.hp_speeds[-1] / c.lp_speeds[-1]) if c.lp_speeds[-1] else 1.0
    ax.plot(rpm, rpm / 60.0, "k-", lw=1.0, label="1x LP")
    if not np.allclose(c.hp_speeds, c.lp_speeds):
        ax.plot(rpm, ratio * rpm / 60.0, "k-.", lw=1.0, label="1x HP")
    for cs in c.critical_speeds:
        if cs.is_unbalance_critical:
            ax.plot(cs.lp_rpm, cs.frequency_hz, "o", mfc="none", mec="k", ms=8)
            spd = cs.lp_rpm if cs.excitation == "LP" else cs.hp_rpm
            ax.annotate(f"{cs.label}: {spd:.0f} rpm {cs.excitation}", (cs.lp_rpm, cs.frequency_hz),
                        fontsize=7, xytext=(6, -10), textcoords="offset points")
    if operating_lp_rpm is not None:
        ax.axvline(operating_lp_rpm, color="gray", lw=0.8, ls=":", label="operating point")
    ax.plot([], [], "-", color="gray", label="forward (+)")
    ax.plot([], [], "--", color="gray", label="backward (-)")
    for r in dict.fromkeys(c.rotor):
        ax.plot([], [], "s", color=ROTOR_COLORS.get(r, "gray"), label=f"{r} rotor modes")
    ax.set_xlabel("LP speed (rpm)")
    ax.set_ylabel("damped natural frequency (Hz)")
    top = float(np.nanmax(c.frequency_hz))
    ax.set_ylim(0, min(top, 1.6 * ratio * rpm[-1] / 60.0))
    ax.set_xlim(rpm[0], rpm[-1])
    if ratio != 1.0:
        def to_hp(x: np.ndarray) -> np.ndarray:
            return np.asarray(x) * ratio

        def to_lp(x: np.ndarray) -> np.ndarray:
            return np.asarray(x) / ratio

        # matplotlib's stubs type these callables loosely (ArrayLike -> ArrayLike)
        sec = ax.secondary_xaxis("top", functions=(to_hp, to_lp))  # type: ignore[arg-type]
        sec.set_xlabel("HP speed (rpm)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _deflection(system: RotorSystem, shape: np.ndarray) -> np.ndarray:
    """Signed orbit size of each node: the semi-major axis ``(|X+iY| + |X-iY|)/2``, with
    the sign of the node's motion relative to the largest one (in phase or opposed)."""
    x = shape[0::N_DOF_NODE]
    y = shape[1::N_DOF_NODE]
    semi_major = 0.5 * (np.abs(x + 1j * y) + np.abs(x - 1j * y))
    k = int(np.argmax(semi_major))
    ref = np.array([x[k], y[k]])
    ref = ref / np.linalg.norm(ref)
    proj = np.conj(ref[0]) * x + np.conj(ref[1]) * y
    sign = np.sign(np.real(proj * np.conj(proj[k])))
    return np.asarray(semi_major * np.where(sign == 0, 1.0, sign))


def plot_mode_shapes(m: ModalResult, modes: list[int], ax: Axes | None = None,
                     labels: list[str] | None = None) -> Figure:
    """Deflected shapes of the chosen modes (indices into ``m``) along z, per rotor."""
    plt = _plt()
    if ax is None:
        fig, axes = plt.subplots(len(modes), 1, figsize=(9, 2.2 * len(modes)), sharex=True,
                                 squeeze=False)
        axs = list(axes[:, 0])
    else:
        fig, axs = ax.figure, [ax] * len(modes)
    system = m.system
    names: list[str] = labels or [""] * len(modes)
    for a, j, lab in zip(axs, modes, names, strict=True):
        d = _deflection(system, m.shapes[:, j])
        for name, dofs in system.rotor_dofs.items():
            nodes = dofs[::N_DOF_NODE] // N_DOF_NODE
            z = np.array([system.nodes[n].z for n in nodes])
            a.plot(z, d[nodes], "-o", ms=2, color=ROTOR_COLORS[name], label=f"{name} rotor")
        a.axhline(0, color="k", lw=0.5)
        title = lab or f"mode {j + 1}"
        a.set_title(f"{title}: {m.frequency_hz[j]:.1f} Hz, {m.whirl[j]}, {m.rotor[j]}",
                    fontsize=9)
        a.set_ylabel("orbit size (-)")
        a.grid(alpha=0.3)
    axs[-1].set_xlabel("axial position z (m)")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_rotor(system: RotorSystem, ax: Axes | None = None) -> Figure:
    """Half-section drawing of the beam model: shafts, disks, bearings, seal."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(11, 3.6))
    else:
        fig = ax.figure
    spec = system.spec
    for r in spec.rotors:
        z = r.node_z
        col = ROTOR_COLORS[r.name]
        for i, e in enumerate(r.elements):
            zz = [z[i], z[i + 1], z[i + 1], z[i]]
            ax.fill(zz, [e.id / 2, e.id_right / 2, e.od_right / 2, e.od / 2], color=col, alpha=0.5,
                    lw=0.3, ec="k")
        for dsk in r.disks:
            h = 0.05 + 0.15 * np.sqrt(dsk.m / 50.0)
            ax.plot([z[dsk.node]] * 2, [0.0, h], color=col, lw=3, alpha=0.8)
        ax.plot(z, np.zeros(len(z)), ".", color="k", ms=2)
    for b in spec.bearings:
        zb = system.nodes[system.node_index(b.rotor, b.node)].z
        ax.plot(zb, -0.02, "^", color="k", ms=9)
        ax.annotate(b.name, (zb, -0.05), ha="center", va="top", fontsize=8)
    if spec.seal is not None:
        zs = system.nodes[system.node_index("LP", spec.seal.lp_node)].z
        ax.plot(zs, 0.0, "*", color="gold", mec="k", ms=14, label="seal")
        ax.legend(fontsize=8)
    ax.set_xlabel("z (m)")
    ax.set_ylabel("radius (m)")
    ax.set_ylim(-0.08, None)
    ax.set_title(f"{spec.name}: shafts (half section), disks (bars), supports, seal",
                 fontsize=9)
    fig.tight_layout()
    return fig
