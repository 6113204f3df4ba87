"""The seal kernels' shortcut for one face at offset 0 gives bit for bit the general path.

``kernels.seal._seal_eval`` skips the offset transform ``T(d)`` when there is one face at
``d = 0`` (the default; the environments' case). The general path
(``_seal_eval_faces``, through ``T = I``) adds exact zeros to every entry, which changes
no value but turns ``-0.0`` into ``+0.0``; ``_face`` does the same to ``q, qd`` (the
face's ``atan2`` tells the two zeros apart). Compared here bit for bit (the int64 views,
so signed zeros count) over states with full, partial and lost contact, signed-zero
inputs, both normals and the lateral-load option.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualrotor_gym.dynamics.seal import SealFace, SealParams, kernel_args
from dualrotor_gym.envs._kernels.newton import contact_state
from dualrotor_gym.kernels import seal as sk


def _general(q, qd, args):
    """Load and Jacobians through the general (transform) path."""
    (w_l, w_h, k_s, z0, mu, r_s, eps_v, sign, offset, lateral, gl_x, gl_w, n_uni) = args
    out, k, c = np.zeros(8), np.zeros((8, 8)), np.zeros((8, 8))
    sk._seal_eval_faces(q, qd, w_l, w_h, k_s, z0, mu, r_s, eps_v, sign, offset, lateral,
                        gl_x, gl_w, n_uni, out, k, c, True, np.empty(sk.SCRATCH_SIZE))
    return out, k, c


def _bits(x: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(x).view(np.int64)


@pytest.mark.parametrize("normal,lateral,n_uniform", [(1, False, 8), (-1, True, 32)])
def test_single_face_at_zero_offset_matches_general_path_bit_for_bit(normal, lateral,
                                                                     n_uniform):
    p = SealParams(k_s=2e7, N0=50.0, mu=0.3, r_s=0.04, n_uniform=n_uniform,
                   faces=(SealFace(normal, 0.0),), lateral_normal_load=lateral)
    rng = np.random.default_rng(3)
    seen = set()
    for w_l, w_h in [(1000.0, 1500.0), (900.0, 400.0)]:
        args = kernel_args(w_l, w_h, p)
        # z0 = 2.5e-6 m; tilts up to ~1e-4 rad at r_s = 0.04 m open the contact
        # last case: equal LP and HP tilts (R = 0), whose product with the offset loses
        # the contact all around on one side
        for scale, tilt in [(0.0, 0.0), (1e-6, 1e-5), (1e-5, 1e-4), (1e-4, 1e-3), (1e-4, 0.1)]:
            for _ in range(40):
                q = rng.normal(size=8) * scale  # scale 0: signed zeros
                q[[2, 3, 6, 7]] = rng.normal(size=4) * tilt
                if tilt == 0.1:
                    q[[6, 7]] = q[[2, 3]]
                qd = rng.normal(size=8) * scale * 1e3
                out, k, c = np.empty(8), np.empty((8, 8)), np.empty((8, 8))
                sk.seal_jacobian_kernel(q, qd, *args, out, k, c)
                load = np.empty(8)
                sk.seal_load_kernel(q, qd, *args, load)
                ref = _general(q, qd, args)
                for got, want in ((out, ref[0]), (k, ref[1]), (c, ref[2]), (load, ref[0])):
                    np.testing.assert_array_equal(_bits(got), _bits(want))
                _, _, _, z0, _, r_s, _, sign, offset = args[:9]
                seen.add(contact_state(q, z0, r_s, sign, offset))
    assert seen == {0, 1, 2}  # full, partial and lost contact all compared
