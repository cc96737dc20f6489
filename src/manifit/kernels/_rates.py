r"""Angular velocities of the composite Bezier curves on rotations (``SO(3)``,
``Quaternions()``) and of the blended spline on ``SO(3)`` in one pass on the
group: De Casteljau (the blend: ``L Exp(w Log(L^-1 R))``) by geodesics, each
point carried with its body angular velocity, so that no jet of the sphere S^3
(and no 3 x 3 matrix) is formed.  The other families' rates are the velocity
jets of :mod:`manifit.kernels._families` written as rates (``Layout.ops`` with
`rates`).

A point is a pair ``(q, w)``: a unit quaternion ``(x, y, z, w)`` and the body
angular velocity ``omega = 2 vec(q^-1 q')`` per unit of the local time.  The
geodesic ``g(t) = a Exp(t z)``, ``z = Log(a^-1 b)`` the principal rotation
vector of the nearer of ``+-a^-1 b`` (the geodesic of
:func:`manifit.kernels._so3.geo` and of the sphere with `flip`), moves at

.. math::

    \omega_g = \mathrm{Exp}(t z)^{-1} \omega_a + J_r(t z)\,(t' z + t \dot z),
    \qquad \dot z = J_r^{-1}(z)\,\bigl(\omega_b - \Delta^{-1} \omega_a\bigr),

with ``Delta = a^-1 b`` (``Delta^-1 x`` the rotation of ``x`` by
``Delta^T``), :math:`J_r(\varphi) = I - \frac{1 - \cos\varphi}{\varphi^2}
[\varphi]_\times + \frac{\varphi - \sin\varphi}{\varphi^3} [\varphi]_\times^2`
the right Jacobian of SO(3) and :math:`J_r^{-1}(z) = I + \tfrac12 [z]_\times +
\frac{1 - (\theta/2)\cot(\theta/2)}{\theta^2} [z]_\times^2` (Chirikjian,
*Stochastic Models, Information Theory, and Lie Groups* II, eq. 10.86;
Sola et al., *A micro Lie theory*, 2018, eqs. 143-146).  The half angles come
from the quaternions (``cot(theta/2) = Delta_w / |Delta_v|``), so that a
geodesic costs one ``atan2``, one ``sqrt`` and one ``sin``/``cos`` pair.  The
coefficient functions take their Taylor polynomials below an angle of
:data:`_SMALL` (their cancellation above it costs at most ``eps / angle^2``
of a term of size ``angle^2``).  The values equal the sphere jets of
:mod:`manifit.kernels._families` to rounding (tests: about 1e-15 relative);
identical points give a rate of exactly zero.
"""

from __future__ import annotations

import math
from typing import Any

from . import _geometry as g
from ._jit import HELPER, specialise

__all__: list[str] = []

_SMALL = 1e-2
_FRAMES = {"body": 0, "space": 1}


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _axpy(a, x, y):
    """``a x + y`` of 3-tuples."""
    return (a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2])


def _rot_t(v, w, x):
    """``R(q)^T x`` for the unit quaternion ``q = (v, w)``: ``x - 2 w (v x x) + 2 v x
    (v x x)``."""
    c = _cross(v, x)
    return _axpy(2.0, _cross(v, c), _axpy(-2.0 * w, c, x))


def _jr(phi, psi, sh, ch, x):
    """``J_r(phi) x``, `psi` the (signed) angle of `phi`, `sh`, `ch` the sine and
    cosine of ``psi / 2``."""
    p2 = psi * psi
    if abs(psi) < _SMALL:
        a1 = 0.5 - p2 * (1.0 / 24.0 - p2 / 720.0)
        a2 = 1.0 / 6.0 - p2 * (1.0 / 120.0 - p2 / 5040.0)
    else:
        a1 = 2.0 * sh * sh / p2
        a2 = (psi - 2.0 * sh * ch) / (p2 * psi)
    pc = _cross(phi, x)
    return _axpy(a2, _cross(phi, pc), _axpy(-a1, pc, x))


def _geo_rate(qa, wa, qb, wb, t, dt):
    """``(g(t), omega_g(t))`` of the geodesic from ``(qa, wa)`` to ``(qb, wb)``
    (see the module) at the parameter `t` moving at `dt` (the exponential ``L
    Exp(x)`` of the blend: ``omega = J_r(x) x'``, :func:`_exp_rate`)."""
    dx, dy, dz, dw = g.qrel(qa[0], qa[1], qa[2], qa[3], qb[0], qb[1], qb[2], qb[3])
    if dw < 0.0:
        dx, dy, dz, dw = -dx, -dy, -dz, -dw
    dv = (dx, dy, dz)
    nv = math.sqrt(dx * dx + dy * dy + dz * dz)
    half = math.atan2(nv, dw)
    th = 2.0 * half
    f = th / nv if nv > 0.0 else 2.0
    z = (f * dx, f * dy, f * dz)
    # the body velocity of Delta = a^-1 b, then z' = J_r^-1(z) of it
    wd = _axpy(-1.0, _rot_t(dv, dw, wa), wb)
    th2 = th * th
    if th < _SMALL:
        c2 = 1.0 / 12.0 + th2 / 720.0
    else:
        c2 = (1.0 - half * dw / nv) / th2
    zc = _cross(z, wd)
    zd = _axpy(c2, _cross(z, zc), _axpy(0.5, zc, wd))
    # Exp(t z): the half angle t theta / 2
    sh = math.sin(t * half)
    ch = math.cos(t * half)
    fe = sh / nv if nv > 0.0 else 0.5 * t
    ev = (fe * dx, fe * dy, fe * dz)
    q = g.qmul(qa[0], qa[1], qa[2], qa[3], ev[0], ev[1], ev[2], ch)
    dphi = _axpy(t, zd, (dt * z[0], dt * z[1], dt * z[2]))
    jr = _jr((t * z[0], t * z[1], t * z[2]), t * th, sh, ch, dphi)
    w = _axpy(1.0, _rot_t(ev, ch, wa), jr)
    return q, w


def _geo_rate0(qa, qb, t):
    """:func:`_geo_rate` between points at rest: ``(a Exp(t z), z)``."""
    dx, dy, dz, dw = g.qrel(qa[0], qa[1], qa[2], qa[3], qb[0], qb[1], qb[2], qb[3])
    if dw < 0.0:
        dx, dy, dz, dw = -dx, -dy, -dz, -dw
    nv = math.sqrt(dx * dx + dy * dy + dz * dz)
    half = math.atan2(nv, dw)
    f = 2.0 * half / nv if nv > 0.0 else 2.0
    sh = math.sin(t * half)
    fe = sh / nv if nv > 0.0 else 0.5 * t
    q = g.qmul(qa[0], qa[1], qa[2], qa[3], fe * dx, fe * dy, fe * dz, math.cos(t * half))
    return q, (f * dx, f * dy, f * dz)


def _bezier(a, h, k, tau, out, i0, i1):
    """Composite Bezier: De Casteljau by geodesics on the group, the angular
    velocity per unit of ``s`` (body: ``FRAME`` 0; space: 1) into the flat `out`
    (3 entries a value)."""
    B, ctrl = a
    st = 4 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        rh = 1.0 / h[kk]
        for j in range(B):
            o = (4 * kk * B + j) * 4
            c0 = (ctrl[o], ctrl[o + 1], ctrl[o + 2], ctrl[o + 3])
            c1 = (ctrl[o + st], ctrl[o + st + 1], ctrl[o + st + 2], ctrl[o + st + 3])
            o2 = o + 2 * st
            c2 = (ctrl[o2], ctrl[o2 + 1], ctrl[o2 + 2], ctrl[o2 + 3])
            o3 = o + 3 * st
            c3 = (ctrl[o3], ctrl[o3 + 1], ctrl[o3 + 2], ctrl[o3 + 3])
            x0, w0 = GEO0(c0, c1, t)
            x1, w1 = GEO0(c1, c2, t)
            x2, w2 = GEO0(c2, c3, t)
            x0, w0 = GEO(x0, w0, x1, w1, t, 1.0)
            x1, w1 = GEO(x1, w1, x2, w2, t, 1.0)
            q, w = GEO(x0, w0, x1, w1, t, 1.0)
            PUT(out, (i * B + j) * 3, q, w, rh)


def _exp_rate(a, o, st, p, t):
    """``(p Exp(x), J_r(x) x')`` of the cubic Bezier polynomial ``x(t)`` of the
    body vectors at ``o + r st`` of `a` (the blend's tangent controls)."""
    s = 1.0 - t
    b = (s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t)
    d = (-3.0 * s * s, 3.0 * s * s - 6.0 * s * t, 6.0 * s * t - 3.0 * t * t, 3.0 * t * t)
    x = (-0.0, -0.0, -0.0)
    dx = (-0.0, -0.0, -0.0)
    for r in range(4):
        c = (a[o + r * st], a[o + r * st + 1], a[o + r * st + 2])
        x = _axpy(b[r], c, x)
        dx = _axpy(d[r], c, dx)
    ang = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    sh = math.sin(0.5 * ang)
    ch = math.cos(0.5 * ang)
    f = sh / ang if ang > 0.0 else 0.5
    q = g.qmul(p[0], p[1], p[2], p[3], f * x[0], f * x[1], f * x[2], ch)
    return q, _jr(x, ang, sh, ch, dx)


def _blend(a, h, k, tau, out, i0, i1):
    """The blended spline on SO(3) (body tangent controls): ``L Exp(w Log(L^-1 R))``
    of ``L = d_k Exp(x(tau))``, ``R = d_{k+1} Exp(y(tau))``, the smoothstep `w`
    held at 0 or 1 outside the domain; the angular velocity into `out`."""
    B, d, left, right = a
    n = h.size
    st = 3 * B
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        rh = 1.0 / h[kk]
        tc = t
        free = 1.0
        if kk == 0 and t < 0.0:
            tc = 0.0
            free = 0.0
        elif kk == n - 1 and t > 1.0:
            tc = 1.0
            free = 0.0
        w = tc * tc * (3.0 - 2.0 * tc)
        dw = free * (6.0 * tc * (1.0 - tc))
        for j in range(B):
            o = (4 * kk * B + j) * 3
            po = (kk * B + j) * 4
            p1 = po + 4 * B
            L, wl = EXPR(left, o, st, (d[po], d[po + 1], d[po + 2], d[po + 3]), t)
            R, wr = EXPR(right, o, st, (d[p1], d[p1 + 1], d[p1 + 2], d[p1 + 3]), t)
            q, v = GEO(L, wl, R, wr, w, dw)
            PUT(out, (i * B + j) * 3, q, v, rh)


def _put(out, o, q, w, rh):
    """The body rate `w` of `q` per unit of ``s`` (body: ``FRAME`` 0; space: 1)."""
    if FRAME == 1:
        nq = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
        w = _rot_t((-nq * q[0], -nq * q[1], -nq * q[2]), nq * q[3], w)
    out[o] = rh * w[0] + 0.0
    out[o + 1] = rh * w[1] + 0.0
    out[o + 2] = rh * w[2] + 0.0


_H: dict[Any, Any] = {}


def _helpers():
    """The compiled helpers (built once, on first use)."""
    if not _H:
        cross = specialise(_cross, "v3", HELPER)
        axpy = specialise(_axpy, "v3", HELPER)
        rot_t = specialise(_rot_t, "v3", HELPER, _cross=cross, _axpy=axpy)
        jr = specialise(_jr, "v3", HELPER, _cross=cross, _axpy=axpy)
        geo = specialise(_geo_rate, "so3", HELPER, _cross=cross, _axpy=axpy, _rot_t=rot_t,
                         _jr=jr)
        _H.update(_cross=cross, _axpy=axpy, _rot_t=rot_t, GEO=geo,
                  GEO0=specialise(_geo_rate0, "so3", HELPER),
                  EXPR=specialise(_exp_rate, "so3", HELPER, _axpy=axpy, _jr=jr))
    return _H


#: the families with a rates kernel of their own: family -> (template, whether
#: it also serves the quaternions' layout, whose tangent vectors are not body vectors)
TEMPLATES = {"bezier": (_bezier, True), "blend": (_blend, False)}


def template(family, layout):
    """The rates template of `family` for the layout, or None."""
    tmpl, quat = TEMPLATES.get(family, (None, False))
    return tmpl if tmpl is not None and (layout.so3 or quat) else None


def constants(frame):
    """The constants of a rates template for `frame` ("body", "space")."""
    h = _helpers()
    put = specialise(_put, frame, HELPER, _rot_t=h["_rot_t"], FRAME=_FRAMES[frame])
    return dict(h, PUT=put)
