"""The point layouts of the compiled curve kernels: how a manifold's points and
tangent vectors are stored for the kernels (in NumPy, once per curve), and the
operations a family formula (:mod:`manifit.kernels._families`) is specialised
with, per order of derivatives.

=========  =====================  ===============  ==================  =====
layout     manifolds              point            tangent vector      value
=========  =====================  ===============  ==================  =====
"sphere"   ``Sphere(n)``          ``n + 1`` floats  ``n + 1`` floats    same
"quat"     ``Quaternions()``      4 floats         4 floats            same
"so3"      ``SO(3)``              unit quaternion  body vector (3)     3 x 3
=========  =====================  ===============  ==================  =====

"quat" is the sphere S^3 with the nearest of ``+-q`` in its geodesics; "so3"
carries rotations as unit quaternions (:mod:`manifit.kernels._so3`) and
returns rotation matrices.  On both, ``ops(1, rates)`` ("body", "space")
writes the angular velocity of the velocity jet instead (3 entries a value).
"""

from __future__ import annotations

import numpy as np

from . import _geometry as g
from . import _so3, _sphere
from ._jit import HELPER, specialise

__all__: list[str] = []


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


class Layout:
    """A point layout of one manifold (see the module).

    Attributes
    ----------
    name : str
        "sphere", "quat" or "so3".
    P, T, Q : int
        Entries of a stored point, of a stored tangent vector and of a value.
    B : int
        The batch size of the curve the arrays are made for.
    """

    def __init__(self, name, point_size, batch):
        self.name = name
        self.so3 = name == "so3"
        self.P = 4 if self.so3 else point_size
        self.T = 3 if self.so3 else point_size
        self.Q = 9 if self.so3 else point_size
        self.B = batch

    def points(self, a, lead):
        """Points with `lead` leading axes as (..., B, P) float64 (quaternions for SO(3))."""
        a = np.asarray(a, dtype=np.float64)
        shape = a.shape[:lead]
        if not self.so3:
            return np.ascontiguousarray(a.reshape(shape + (self.B, -1)))
        return quats_of_matrices(a.reshape(-1, 9)).reshape(shape + (self.B, 4))

    def vectors(self, v, base, lead):
        """Tangent vectors at `base` (broadcast) as (..., B, T) (body rotation vectors
        ``vee(base^T v)`` for SO(3))."""
        v = np.asarray(v, dtype=np.float64)
        shape = v.shape[:lead]
        if not self.so3:
            return np.ascontiguousarray(v.reshape(shape + (self.B, -1)))
        m = np.swapaxes(base, -1, -2) @ v
        w = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                            m[..., 1, 0] - m[..., 0, 1]], axis=-1)
        return np.ascontiguousarray(w.reshape(shape + (self.B, 3)))

    @property
    def key(self):
        """The name of the compiled specialisations of this layout."""
        return "so3" if self.so3 else f"{self.name}{self.P}"

    def ops(self, order, rates=None):
        """The operations of a family formula at `order` (0, 1 or 2): the constants
        of :func:`manifit.kernels._jit.specialise` (see
        :mod:`manifit.kernels._families`); `rates` ("body" or "space", rotations
        only: "so3", "quat"): order 1 with the angular velocities as the output."""
        return _ops(self.name, self.P, self.T, self.Q, order, rates)


# --------------------------------------------------- the operations, compiled
def _poly(c, o, st, t):
    """The Bernstein polynomial of degree ``DEG`` of the tangent vectors at
    ``o + r st`` and its derivatives in `t` (a jet at orders 1, 2), summed from
    -0.0 left to right (the terms of the NumPy path)."""
    s = 1.0 - t
    if DEG == 3:
        w0 = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
        w1 = (-3.0 * s * s, 3.0 * s * s - 6.0 * s * t, 6.0 * s * t - 3.0 * t * t, 3.0 * t * t)
        w2 = (6.0 * s, 6.0 * t - 12.0 * s, 6.0 * s - 12.0 * t, 6.0 * t)
    else:
        w0 = (s * s, 2.0 * s * t, t * t)
        w1 = (-2.0 * s, 2.0 * s - 2.0 * t, 2.0 * t)
        w2 = (2.0, -4.0, 2.0)
    x0 = x1 = x2 = ZT
    for r in range(DEG + 1):
        cr = _sphere.load(c, o + r * st, ZT)
        x0 = _sphere.comb(1.0, x0, w0[r], cr)
        if ORDER >= 1:
            x1 = _sphere.comb(1.0, x1, w1[r], cr)
        if ORDER == 2:
            x2 = _sphere.comb(1.0, x2, w2[r], cr)
    if ORDER == 0:
        return x0
    if ORDER == 1:
        return (x0, x1)
    return (x0, x1, x2)


def _line(a, oa, b, ob, t):
    """``a + t (b - a)`` of the tangent vectors at `oa`, `ob` (`t` a scalar jet)."""
    x = _sphere.load(a, oa, ZT)
    y = _sphere.load(b, ob, ZT)
    d = _sphere.comb(1.0, y, -1.0, x)
    if ORDER == 0:
        return _sphere.comb(1.0, x, t, d)
    if ORDER == 1:
        return (_sphere.comb(1.0, x, t[0], d), _sphere.scale(t[1], d))
    return (_sphere.comb(1.0, x, t[0], d), _sphere.scale(t[1], d), _sphere.scale(t[2], d))


def _point(a, o):
    """The point at offset `o`, constant (a jet with zero derivatives)."""
    x = _sphere.load(a, o, ZP)
    if ORDER == 0:
        return x
    z = _sphere.scale(0.0, x)
    if ORDER == 1:
        return (x, z)
    return (x, z, z)


def _param(t):
    """The curve parameter as a scalar jet."""
    if ORDER == 0:
        return t
    if ORDER == 1:
        return (t, 1.0)
    return (t, 1.0, 0.0)


def _smooth(t, free):
    """The smoothstep ``t^2 (3 - 2 t)``; its derivatives times `free` (0: held)."""
    w = t * t * (3.0 - 2.0 * t)
    if ORDER == 0:
        return w
    if ORDER == 1:
        return (w, free * (6.0 * t * (1.0 - t)))
    return (w, free * (6.0 * t * (1.0 - t)), free * (6.0 - 12.0 * t))


def _exp_sphere(p, v):
    if ORDER == 0:
        return _sphere.exp(p, v)
    return EXP_JET(p, v)


def _exp_so3(p, v):
    if ORDER == 0:
        return _so3.exp(p, v)
    p0 = p[0]
    if ORDER == 1:
        return EXP_JET(p, (_so3.tangent(p0, v[0]), _so3.tangent(p0, v[1])))
    return EXP_JET(p, (_so3.tangent(p0, v[0]), _so3.tangent(p0, v[1]),
                       _so3.tangent(p0, v[2])))


def _geo(p, q, t):
    if ORDER == 0:
        if SO3:
            return _so3.geo(p, q, t)
        return _sphere.geo(p, q, t, FLIP)
    return GEO_JET(p, q, t, FLIP)


def _put_sphere(out, m, o, x, rh):
    """The value, the velocity ``x' / h`` and the covariant acceleration (the
    tangent part of ``x'' / h^2``) at offset `o` of the blocks of ``m * Q``
    entries of the flat `out`."""
    if ORDER == 0:
        _sphere.store(out, o, x)
        return
    x0 = x[0]
    _sphere.store(out, o, x0)
    _sphere.store(out, o + m * Q, _sphere.scale(rh, x[1]))
    if ORDER == 2:
        a = _sphere.comb(1.0, x[2], -_sphere.dot(x0, x[2]), x0)
        _sphere.store(out, o + 2 * m * Q, _sphere.scale(rh * rh, a))


def _put_so3(out, m, o, x, rh):
    """The rotation matrix, ``R hat(omega)`` and ``R hat(alpha)`` (body angular
    velocity and acceleration per unit of ``s``)."""
    if ORDER == 0:
        _sphere.store(out, o, _so3.matrix(x))
        return
    q = x[0]
    r = g.rot9(q[0], q[1], q[2], q[3])
    _sphere.store(out, o, r)
    _sphere.store(out, o + m * Q, _so3.hat_rows(r, _sphere.scale(rh, _so3.rates(q, x[1]))))
    if ORDER == 2:
        _sphere.store(out, o + 2 * m * Q,
                      _so3.hat_rows(r, _sphere.scale(rh * rh, _so3.rates(q, x[2]))))


def _put_rates(out, m, o, x, rh):
    """The angular velocity (3 entries) of the unit quaternion jet `x` per unit
    of ``s``: body ``2 vec(q^-1 q')`` (``FRAME`` 0) or space ``2 vec(q' q^-1)``
    (``FRAME`` 1), the rotation and its matrix not written; ``+ 0.0`` makes a
    rate of zero ``+0.0``."""
    q, dq = x[0], x[1]
    if FRAME == 0:
        wx, wy, wz, _ = g.qrel(q[0], q[1], q[2], q[3], dq[0], dq[1], dq[2], dq[3])
    else:
        wx, wy, wz, _ = g.qmul(dq[0], dq[1], dq[2], dq[3], -q[0], -q[1], -q[2], q[3])
    f = 2.0 * rh
    out[o] = f * wx + 0.0
    out[o + 1] = f * wy + 0.0
    out[o + 2] = f * wz + 0.0


_OPS: dict[tuple, dict] = {}
_FRAMES = {"body": 0, "space": 1}


def _ops(name, P, T, Q, order, rates=None):
    key = (name, P, T, order, rates)
    ops = _OPS.get(key)
    if ops is not None:
        return ops
    if rates is not None:
        # the velocity jets of order 1, output as angular velocities (Q = 3)
        tag = f"{'so3' if name == 'so3' else name + str(P)}_{rates}"
        ops = dict(_ops(name, P, T, Q, 1), Q=3,
                   PUT=specialise(_put_rates, tag, HELPER, FRAME=_FRAMES[rates]))
        _OPS[key] = ops
        return ops
    so3 = name == "so3"
    tag = f"{'so3' if so3 else name + str(P)}_o{order}"
    ZP = (0.0,) * P
    ZT = (-0.0,) * T
    base = dict(ORDER=order, ZP=ZP, ZT=ZT, P=P, T=T, Q=Q)
    jets = _sphere.jets(order) if order else (None, None, None)
    consts = dict(base, EXP_JET=jets[0], GEO_JET=jets[2], SO3=so3,
                  FLIP=0.0 if name == "sphere" else 1.0)
    tt = f"t{T}_o{order}"
    ops = dict(
        base,
        POLY4=specialise(_poly, f"d3_{tt}", HELPER, DEG=3, **base),
        POLY3=specialise(_poly, f"d2_{tt}", HELPER, DEG=2, **base),
        LINE=specialise(_line, tt, HELPER, **base),
        PT=specialise(_point, f"p{P}_o{order}", HELPER, **base),
        PARAM=specialise(_param, f"o{order}", HELPER, ORDER=order),
        SMOOTH=specialise(_smooth, f"o{order}", HELPER, ORDER=order),
        EXP=specialise(_exp_so3 if so3 else _exp_sphere, tag, HELPER, **consts),
        GEO=specialise(_geo, tag, HELPER, **consts),
        PUT=specialise(_put_so3 if so3 else _put_sphere, tag, HELPER, **consts),
    )
    _OPS[key] = ops
    return ops
