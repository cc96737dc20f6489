"""Fused per-time evaluation of the curve classes on the sphere, the quaternions
and SO(3): one loop over the evaluation times, no intermediate arrays; with the
location of the times (finite and domain checks, segment, local time) compiled
once for every method, and the finiteness check of the values
(:mod:`manifit.kernels._curves_drive`; in NumPy for the serial evaluation).

The generic loops (:mod:`manifit.kernels._curves_rows`) serve every sphere S^n
through an integer `kind` (0 the sphere S^n; 1, the unit quaternions, the
sphere log after the nearest-representative flip, is what the quaternion loops
on scalars of :mod:`manifit.kernels._curves_quat` compute); S^2 and SO(3) have
loops on scalars (:mod:`manifit.kernels._curves_scalar`).
For SO(3) the points are carried as unit quaternions and the tangent vectors as
body rotation vectors ``vee(p^T v)`` (prepared once per curve), so that
``exp_p(v) = p exp(omega)`` is a quaternion product and ``log_p(q)`` the
rotation vector of ``p^{-1} q``; the values leave the kernel as rotation
matrices.  The formulas are those of the NumPy ``_eval`` methods (the
reference), operation for operation where the order matters.
"""

from __future__ import annotations

import numpy as np

from . import _curves_quat, _curves_rows, _curves_scalar
from ._kinds import KIND_CODES
from ._curves_drive import _locate

__all__ = []

SPHERE, QUAT, SO3 = KIND_CODES["sphere"], KIND_CODES["quat"], KIND_CODES["so3"]


def quats_of_matrices(r):
    """Unit quaternions (N, 4) of the flattened 3 x 3 matrices r (N, 9): Shepperd's
    method of :func:`manifit.kernels._geometry.quat_of_matrix` in NumPy, the same
    operations (so the same values), nothing to compile."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r.T
    tr = r00 + r11 + r22
    c = np.zeros(len(r), dtype=np.int64)
    best = r00
    hit = r11 > best
    c[hit], best = 1, np.where(hit, r11, best)
    hit = r22 > best
    c[hit], best = 2, np.where(hit, r22, best)
    c[tr > best] = 3
    d01, d02, d12 = r01 + r10, r02 + r20, r12 + r21
    e0, e1, e2 = r21 - r12, r02 - r20, r10 - r01
    q = np.empty((len(r), 4))
    for case, vals in enumerate(((1.0 - tr + 2.0 * r00, d01, d02, e0),
                                 (d01, 1.0 - tr + 2.0 * r11, d12, e1),
                                 (d02, d12, 1.0 - tr + 2.0 * r22, e2),
                                 (e0, e1, e2, 1.0 + tr))):
        hit = c == case
        for col, v in enumerate(vals):
            q[hit, col] = v[hit]
    x, y, z, w = q.T
    return q / np.sqrt(x * x + y * y + z * z + w * w)[:, None]


# ---------------------------------------------------------------- preparation
class Prepared:
    """The arrays of one curve in the kernel's layout, the drivers to run and the
    knots for locating the times."""

    def __init__(self, curve, family, args, Q):
        mod = (_curves_rows if family in _GENERIC else
               _curves_quat if family.endswith("_quat") else _curves_scalar)
        self.rows = getattr(mod, family + "_rows")
        self.parallel = getattr(mod, family + "_parallel")
        self.args = args
        t = np.array(curve._t, dtype=np.float64)
        fuzz = 1e-12 * (t[-1] - t[0])
        # the domain with the tolerance of ManifoldCurve._locate, same operations
        self.loc = (t, np.array(curve._h, dtype=np.float64), float(t[0] - fuzz),
                    float(t[-1] + fuzz))
        self.W = int(np.prod(curve._batch_shape, dtype=np.int64)) * Q
        self.step = max(16, _BLOCK // max(self.W, 1))

    def run(self, k, tau, out, nthreads, s=None, mode=0):
        """Evaluate into the flat `out` at `k`, `tau` (mode 0), or locate the times
        `s` into `k`, `tau` first (mode 1: clipped to the domain, 2: extrapolated)
        and check the values; returns the (blocks, 3) error table of the drivers."""
        out = out.reshape(-1)
        if nthreads:
            err = np.empty((-(-k.size // self.step), 3), dtype=np.int64)
            self.parallel(self.args, self.loc + (mode,), _NO_TIMES if s is None else s, k,
                          tau, out, err, self.step, self.W)
            return err
        # serial: one block, the rows function called directly (no driver to compile)
        err = np.array([[-1, -1, 0]], dtype=np.int64)
        m = k.size
        if mode == 0:
            self.rows(*self.args, k, tau, out, 0, m)
            return err
        _locate(self.loc + (mode,), s, k, tau, max(m, 1), err, 0)
        self.rows(*self.args, k, tau, out, 0, m)
        # the finiteness check in NumPy (one compiled function less to build)
        if m and not np.isfinite(out).all():
            err[0, 2] = m - int(np.isfinite(out.reshape(m, -1)).all(axis=1).sum())
        return err


_GENERIC = ("blend", "tangent", "bezier", "bl2", "bl1")
# The methods with quaternion loops on scalars (:mod:`manifit.kernels._curves_quat`).
_QUAT = ("blend", "unrolled", "tangent", "bezier", "bezier-midpoint", "bl2", "bl1")
# Times per block of the drivers: about this many values.
_BLOCK = 4096
_NO_TIMES = np.empty(0)


def prepare(curve, kind):
    """A :class:`Prepared` for `curve` on a manifold of kernel `kind`, or None."""
    code = KIND_CODES[kind]
    B = int(np.prod(curve._batch_shape, dtype=np.int64))
    ps = tuple(curve._manifold.point_shape)

    def pts(a, lead):
        """Points with `lead` leading axes to (..., B, P) (quaternions for SO(3))."""
        a = np.asarray(a, dtype=np.float64)
        shape = a.shape[:lead]
        if code != SO3:
            return np.ascontiguousarray(a.reshape(shape + (B, -1)))
        q = quats_of_matrices(a.reshape(-1, 9))
        return q.reshape(shape + (B, 4))

    def vecs(v, base, lead):
        """Tangent vectors at `base` (broadcast) to (..., B, T) (body rotation
        vectors for SO(3))."""
        v = np.asarray(v, dtype=np.float64)
        shape = v.shape[:lead]
        if code != SO3:
            return np.ascontiguousarray(v.reshape(shape + (B, -1)))
        m = np.swapaxes(base, -1, -2) @ v
        w = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                            m[..., 1, 0] - m[..., 0, 1]], axis=-1)
        return np.ascontiguousarray(w.reshape(shape + (B, 3)))

    P = 4 if code == SO3 else ps[-1]
    T = 3 if code == SO3 else ps[-1]

    # S^2, SO(3) and the quaternions have loops on scalars; the other spheres the
    # generic loops, which also take the kind and the point sizes
    method = curve.method
    sfx = "_so3" if code == SO3 else ("_s2" if code == SPHERE and P == 3 else "")
    if code == QUAT and method in _QUAT:
        sfx = "_quat"

    def flat(*arrays):
        # copies: writeable (one compiled specialisation) and owned by the kernel
        head = (B,) if sfx else (code, B, P, T)
        return head + tuple(np.array(a, dtype=np.float64).reshape(-1) for a in arrays)

    n = len(curve._t) - 1
    if method in ("blend", "unrolled"):
        d = curve._d
        dk = d[:n, None]
        d1 = d[1:, None]
        left_body = getattr(curve, "_left_body", None)
        if code == SO3 and left_body is not None:
            # the blend's compact SO(3) storage: body rotation vectors already
            left, right = left_body, curve._right_body
        else:
            left, right = vecs(curve._left, dk, 2), vecs(curve._right, d1, 2)
        family, args = "blend", flat(pts(d, 1), left, right)
    elif method == "tangent":
        ref = curve._ref
        family, args = "tangent", flat(pts(ref[None], 1)[0], vecs(curve._ctrl, ref, 2))
    elif method in ("bezier", "bezier-midpoint"):
        family, args = "bezier", flat(pts(curve._ctrl, 2))
    elif method == "bl2":
        d = curve._d
        dk, d1 = d[:n], d[1:]
        xl = np.stack([vecs(curve._p[:n], dk, 1), vecs(curve._bplus, dk, 1),
                       vecs(curve._bminus_tr, dk, 1)], axis=1)
        xr = np.stack([vecs(curve._bplus_tr, d1, 1), vecs(curve._bminus, d1, 1),
                       vecs(curve._p[1:], d1, 1)], axis=1)
        family, args = "bl2", flat(pts(d, 1), xl, xr)
    elif method == "bl1":
        d = curve._d
        dk, d1 = d[:n], d[1:]
        p = vecs(curve._p, d, 1)
        family, args = "bl1", flat(pts(d, 1), p, vecs(curve._bplus, dk, 1),
                                   vecs(curve._bminus, d1, 1), pts(curve._bplus_pt, 1),
                                   pts(curve._bminus_pt, 1))
    elif method == "unwrap" and code == SPHERE and ps == (2,):
        # the circle's lifted spline: the angles' cubic Bezier controls (n, 4, B)
        return Prepared(curve, "circle", (B, np.array(curve._ctrl, dtype=np.float64).ravel()), 2)
    else:
        return None
    return Prepared(curve, family + sfx, args, 9 if code == SO3 else P)
