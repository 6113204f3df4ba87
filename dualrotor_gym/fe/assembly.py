"""The assembled rotor system: global matrices, DOF maps, speed-dependent gyroscopics.

Equation of motion (SI units, speeds in rad/s):

    M q'' + (C + wL*G_LP + wH*G_HP) q' + K q = F(t)

with ``q`` stacking ``[x, y, thx, thy]`` for every node, LP rotor nodes first, then HP.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dualrotor_gym.errors import SpecError
from dualrotor_gym.fe.elements import beam_matrices, bearing_matrices, disk_matrices
from dualrotor_gym.fe.spec import RotorSystemSpec, load_spec

Array = NDArray[np.float64]
DOF_NAMES = ("x", "y", "thx", "thy")
N_DOF_NODE = 4


@dataclass(frozen=True)
class NodeInfo:
    """A node of the assembled system."""

    index: int  # global node index
    rotor: str  # "LP" or "HP"
    local: int  # node index on its rotor
    z: float  # axial position, m


@dataclass(frozen=True, eq=False)
class RotorSystem:
    """Assembled matrices of a dual (or single) rotor system.

    Build one with :meth:`from_spec` (or :func:`assemble`). Arrays are read-only.

    Attributes
    ----------
    spec : RotorSystemSpec
    nodes : tuple of NodeInfo
    M : ndarray
        Mass matrix (n_dof x n_dof), SI.
    K : ndarray
        Stiffness matrix: shafts and bearings, SI.
    C : ndarray
        Damping matrix: Rayleigh damping (global or shaft-only) plus bearing damping.
    G : dict of str to ndarray
        Gyroscopic matrix per unit speed of each rotor (``G["LP"]``, ``G["HP"]``).
    rotor_dofs : dict of str to ndarray
        Global DOF indices belonging to each rotor.
    """

    spec: RotorSystemSpec
    nodes: tuple[NodeInfo, ...]
    M: Array
    K: Array
    C: Array
    G: dict[str, Array]
    rotor_dofs: dict[str, NDArray[np.intp]]
    _node_offset: dict[str, int] = field(repr=False)

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_spec(
        cls,
        spec: RotorSystemSpec,
        *,
        shear: bool = True,
        rotary_inertia: bool = True,
        damping_scope: str | None = None,
    ) -> RotorSystem:
        """Assemble the global matrices.

        Parameters
        ----------
        spec : RotorSystemSpec
        shear, rotary_inertia : bool
            Timoshenko options of the beam elements (``shear=False``: Euler-Bernoulli).
        damping_scope : {"global", "shaft"}, optional
            Override ``spec.damping_scope``: Rayleigh damping ``alpha*M + beta*K`` over the
            whole system (the paper) or over the shaft elements only (as ROSS does).
        """
        scope = spec.damping_scope if damping_scope is None else damping_scope
        if scope not in ("global", "shaft"):
            raise SpecError(f"damping_scope must be 'global' or 'shaft', got {scope!r}")
        nodes: list[NodeInfo] = []
        offset: dict[str, int] = {}
        for r in spec.rotors:
            offset[r.name] = len(nodes)
            nodes.extend(NodeInfo(len(nodes), r.name, i, z) for i, z in enumerate(r.node_z))
        n = N_DOF_NODE * len(nodes)
        M = np.zeros((n, n))
        K = np.zeros((n, n))
        C = np.zeros((n, n))
        C_shaft = np.zeros((n, n))
        G = {r.name: np.zeros((n, n)) for r in spec.rotors}
        rotor_dofs: dict[str, NDArray[np.intp]] = {}
        for r in spec.rotors:
            base = N_DOF_NODE * offset[r.name]
            rotor_dofs[r.name] = np.arange(base, base + N_DOF_NODE * r.n_nodes)
            for i, e in enumerate(r.elements):
                me, ke, ge = beam_matrices(e, shear=shear, rotary_inertia=rotary_inertia)
                sl = slice(base + N_DOF_NODE * i, base + N_DOF_NODE * (i + 2))
                M[sl, sl] += me
                K[sl, sl] += ke
                G[r.name][sl, sl] += ge
                C_shaft[sl, sl] += spec.alpha * me + spec.beta * ke
            for d in r.disks:
                md, gd = disk_matrices(d)
                sl = slice(base + N_DOF_NODE * d.node, base + N_DOF_NODE * (d.node + 1))
                M[sl, sl] += md
                G[r.name][sl, sl] += gd
        K_b = np.zeros((n, n))
        C_b = np.zeros((n, n))
        for b in spec.bearings:
            kb, cb = bearing_matrices(b)
            bi = N_DOF_NODE * (offset[b.rotor] + b.node) + np.array([0, 1])
            if b.link_rotor is None:
                K_b[np.ix_(bi, bi)] += kb
                C_b[np.ix_(bi, bi)] += cb
            else:
                assert b.link_node is not None  # guaranteed by the spec parser
                bj = N_DOF_NODE * (offset[b.link_rotor] + b.link_node) + np.array([0, 1])
                for ra, s_a in ((bi, 1.0), (bj, -1.0)):
                    for rc, s_c in ((bi, 1.0), (bj, -1.0)):
                        K_b[np.ix_(ra, rc)] += s_a * s_c * kb
                        C_b[np.ix_(ra, rc)] += s_a * s_c * cb
        K += K_b
        if scope == "global":
            C = spec.alpha * M + spec.beta * K
        else:
            C = C_shaft
        C = C + C_b
        for arr in (M, K, C, *G.values()):
            arr.setflags(write=False)
        return cls(spec=spec, nodes=tuple(nodes), M=M, K=K, C=C, G=G,
                   rotor_dofs=rotor_dofs, _node_offset=offset)

    # ---------------------------------------------------------------- queries
    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    @property
    def rotor_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.spec.rotors)

    def node_index(self, rotor: str, local: int) -> int:
        """Global node index of local node ``local`` of ``rotor``."""
        if rotor not in self._node_offset:
            raise SpecError(f"no rotor named {rotor!r} (have: {self.rotor_names})")
        n_nodes = self.spec.rotor(rotor).n_nodes
        if not 0 <= local < n_nodes:
            raise SpecError(f"node must be in [0, {n_nodes - 1}] for rotor {rotor}, got {local}")
        return self._node_offset[rotor] + local

    def dof(self, rotor: str, local: int, name: str) -> int:
        """Global DOF index of ``name`` in ("x", "y", "thx", "thy") at a rotor node."""
        if name not in DOF_NAMES:
            raise SpecError(f"DOF name must be one of {DOF_NAMES}, got {name!r}")
        return N_DOF_NODE * self.node_index(rotor, local) + DOF_NAMES.index(name)

    def bearing_dofs(self, name: str) -> tuple[int, int]:
        """Global (x, y) DOF indices of the node carrying bearing ``name`` (e.g. "2#")."""
        for b in self.spec.bearings:
            if b.name == name:
                return self.dof(b.rotor, b.node, "x"), self.dof(b.rotor, b.node, "y")
        raise SpecError(f"no bearing named {name!r} "
                        f"(have: {', '.join(b.name for b in self.spec.bearings)})")

    def seal_dofs(self) -> NDArray[np.intp]:
        """The 8 seal DOFs ``[xL, yL, thxL, thyL, xH, yH, thxH, thyH]``."""
        if self.spec.seal is None:
            raise SpecError("this rotor file marks no seal node pair ([seal] table)")
        lp = N_DOF_NODE * self.node_index("LP", self.spec.seal.lp_node)
        hp = N_DOF_NODE * self.node_index("HP", self.spec.seal.hp_node)
        return np.concatenate([np.arange(lp, lp + 4), np.arange(hp, hp + 4)])

    def gyroscopic(self, lp_speed: float, hp_speed: float = 0.0) -> Array:
        """``wL*G_LP + wH*G_HP`` for speeds in rad/s."""
        out = lp_speed * self.G["LP"]
        if "HP" in self.G:
            out = out + hp_speed * self.G["HP"]
        return out

    def damping(self, lp_speed: float, hp_speed: float = 0.0) -> Array:
        """Total velocity matrix ``C + wL*G_LP + wH*G_HP`` (speeds in rad/s)."""
        return self.C + self.gyroscopic(lp_speed, hp_speed)


def assemble(spec: RotorSystemSpec | str | Path | None = None, **kwargs: object) -> RotorSystem:
    """Assemble a rotor system from a spec, a TOML path, or (``None``) the default model.

    Keyword arguments go to :meth:`RotorSystem.from_spec`.
    """
    if not isinstance(spec, RotorSystemSpec):
        spec = load_spec(spec)
    return RotorSystem.from_spec(spec, **kwargs)  # type: ignore[arg-type]
