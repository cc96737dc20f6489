"""The unit sphere S^n of R^(n+1) on tuples of floats: the scalar primitives of the
compiled kernels for ``Sphere(n)``, for ``Quaternions()`` (S^3 with the nearest of
``+-q``: `flip` 1.0) and for SO(3) carried as unit quaternions.

A point or a tangent vector is a tuple of ``n + 1`` floats (a ``UniTuple``: its
length is known when the caller is compiled, so that every loop below unrolls
into straight code on registers, and one source serves every n).  The formulas
are those of :class:`manifit.manifolds.Sphere` and of the NumPy chain rule of
:mod:`manifit.manifolds._sphere` (``SphereJacobi``), operation for operation where the order
matters (the NumPy code is the reference):

* ``exp(p, v) = cos|v| p + sinc|v| v``, renormalised;
* ``log(p, q) = theta u / |u|``, ``u = (q - p) - <p, q - p> p`` (twice near
  the antipode),
  ``theta = 2 atan2(|q - p|, |q + p|)``; at the cut locus (``|u| <= 16 eps``,
  ``theta > pi / 2``) the deterministic ``pi e`` of ``Sphere.log``;
* ``geo(p, q, t, flip) = exp_p(t log_p q)`` (``q`` replaced by ``-q`` where `flip`
  and ``<p, q> < 0``).

Jets.  :func:`jets` gives, for an order 1 or 2, the primitives on jets: a jet is
a tuple ``(x, x', x'')`` (``(x, x')`` at order 1) of a point or a tangent vector
and its first derivatives along a curve parameter, a scalar jet the same of a
float.  ``exp_jet(p, v)`` and ``geo_jet(p, q, t, flip)`` push jets through the
maps by the closed-form derivatives (see :func:`_exp_coef` and
:func:`_log_coef`); ``log_jet(p, q, flip)`` is the logarithm's.  At order 1
they compute what ``_SphereJacobi.exp_jvp``/``log_jvp`` compute.  The
first derivative of a point is projected on its tangent space (as the NumPy
path does; its normal part is rounding), the second is the ambient second
derivative (its normal part is ``-|x'|^2 x``).

These functions are called from compiled code only (no Python entry point);
other kernels import them (``from manifit.kernels import _sphere``) and call
them on tuples.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.cpython.unsafe.tuple import tuple_setitem

from ._jit import HELPER, specialise

__all__: list[str] = []

_CUT = 16 * np.finfo(np.float64).eps
# Below this angle the coefficient functions take their Taylor polynomials (the
# threshold and the polynomials of manifit.manifolds._sphere).
_SMALL = 1e-3


# ------------------------------------------------------------------ tuples
@njit(**HELPER)
def dot(a, b):
    """The inner product of two tuples, summed left to right."""
    s = 0.0
    for i in range(len(a)):
        s += a[i] * b[i]
    return s


@njit(**HELPER)
def comb(a, x, b, y):
    """``a x + b y`` of two tuples and two floats."""
    r = x
    for i in range(len(x)):
        r = tuple_setitem(r, i, a * x[i] + b * y[i])
    return r


@njit(**HELPER)
def scale(a, x):
    """``a x``."""
    r = x
    for i in range(len(x)):
        r = tuple_setitem(r, i, a * x[i])
    return r


@njit(**HELPER)
def load(a, o, like):
    """The ``len(like)`` entries of the flat array `a` at offset `o` as a tuple."""
    r = like
    for i in range(len(like)):
        r = tuple_setitem(r, i, a[o + i])
    return r


@njit(**HELPER)
def store(out, o, x):
    """Write the tuple `x` into the flat array `out` at offset `o`."""
    for i in range(len(x)):
        out[o + i] = x[i]


# -------------------------------------------------------------------- maps
@njit(**HELPER)
def exp(p, v):
    """``exp_p(v) = cos|v| p + sinc|v| v``, renormalised (``Sphere.exp``)."""
    nv = math.sqrt(dot(v, v))
    c = math.cos(nv)
    s = 1.0 if nv == 0.0 else math.sin(nv) / nv
    x = comb(c, p, s, v)
    return scale(1.0 / math.sqrt(dot(x, x)), x)


@njit(**HELPER)
def _antipodal(p):
    """``pi e``: the axis of the smallest ``|p_i|`` (lowest index on ties) made
    orthogonal to `p` and normalised (``Sphere.log`` at the cut locus)."""
    j = 0
    for i in range(1, len(p)):
        if abs(p[i]) < abs(p[j]):
            j = i
    pe = p[j]
    e = p
    for i in range(len(p)):
        e = tuple_setitem(e, i, (1.0 if i == j else 0.0) - pe * p[i])
    ne = math.sqrt(dot(e, e))
    r = e
    for i in range(len(p)):
        r = tuple_setitem(r, i, math.pi * e[i] / ne)
    return r


@njit(**HELPER)
def _parts(p, q):
    """``(u, |u|, theta)`` of ``log_p(q)`` (see the module; near the antipode,
    ``|u| < |q - p| / 16``, ``u`` is made orthogonal to `p` twice)."""
    d = comb(1.0, q, -1.0, p)
    s = comb(1.0, q, 1.0, p)
    nd = math.sqrt(dot(d, d))
    theta = 2.0 * math.atan2(nd, math.sqrt(dot(s, s)))
    u = comb(1.0, d, -dot(p, d), p)
    nu = math.sqrt(dot(u, u))
    if nu < nd / 16.0:
        u = comb(1.0, u, -dot(p, u), p)
        nu = math.sqrt(dot(u, u))
    return u, nu, theta


@njit(**HELPER)
def log(p, q, flip):
    """``log_p(q)`` (of ``-q`` where `flip` and ``<p, q> < 0``), ``Sphere.log``."""
    if flip != 0.0 and dot(p, q) < 0.0:
        q = scale(-1.0, q)
    u, nu, theta = _parts(p, q)
    if nu <= _CUT and theta > 0.5 * math.pi:
        return _antipodal(p)
    if nu > 0.0:
        return scale(theta / nu, u)
    return scale(0.0, u)


@njit(**HELPER)
def geo(p, q, t, flip):
    """``exp_p(t log_p q)``: the logarithm's angle and direction, then
    ``cos(t theta) p + sin(t theta) u / |u|`` (the exponential of ``t theta u /
    |u|``, one division less), renormalised."""
    if flip != 0.0 and dot(p, q) < 0.0:
        q = scale(-1.0, q)
    u, nu, theta = _parts(p, q)
    if nu <= _CUT and theta > 0.5 * math.pi:
        return exp(p, scale(t, _antipodal(p)))
    if nu == 0.0:
        return p
    a = t * theta
    x = comb(math.cos(a), p, math.sin(a) / nu, u)
    return scale(1.0 / math.sqrt(dot(x, x)), x)


@njit(**HELPER)
def dist(p, q, flip):
    """``2 atan2(|q - p|, |q + p|)`` (of the nearer of ``+-q`` where `flip`)."""
    if flip != 0.0 and dot(p, q) < 0.0:
        q = scale(-1.0, q)
    d = comb(1.0, q, -1.0, p)
    s = comb(1.0, q, 1.0, p)
    return 2.0 * math.atan2(math.sqrt(dot(d, d)), math.sqrt(dot(s, s)))


# -------------------------------------------------------------------- jets
@njit(**HELPER)
def _exp_coef(th):
    """``(cos th, sinc th, S_a, S_aa)``: with ``a = th^2``, ``S(a) = sin(th) / th``
    and its derivatives in `a` (``S_a = (cos th - sinc th) / (2 th^2)``,
    ``S_aa = -(S + 6 S_a) / (4 th^2)``); ``C_a = -S / 2``, ``C_aa = -S_a / 2``
    for ``C(a) = cos th``."""
    c = math.cos(th)
    s = 1.0 if th == 0.0 else math.sin(th) / th
    if th < _SMALL:
        a = th * th
        sa = 0.5 * (-1.0 / 3.0 + a / 30.0)
        saa = 1.0 / 60.0 - a / 840.0
    else:
        a = th * th
        sa = 0.5 * (c - s) / a
        saa = -(s + 6.0 * sa) / (4.0 * a)
    return c, s, sa, saa


@njit(**HELPER)
def _log_coef(th):
    """``(F, 1 / F, G, F_cc)`` of ``log_p q = F(c) u``, ``c = <p, q> = cos th``:
    ``F = th / sin th`` (as ``1 / np.sinc(th / pi)``), ``G = -dF/dc = (sin th -
    th cos th) / sin^3 th``, ``F_cc = (F - 3 c G) / sin^2 th``; Taylor
    polynomials below ``_SMALL``."""
    a = th * th
    y = math.pi * (th / math.pi) if th != 0.0 else 1e-20 * math.pi
    s = math.sin(y) / y
    f = 1.0 / s
    if th < _SMALL:
        return f, s, 1.0 / 3.0 + a * (2.0 / 15.0 + a * (2.0 / 63.0)), \
            4.0 / 15.0 + a * (6.0 / 35.0 + a * (13.0 / 210.0))
    sn = math.sin(th)
    c = math.cos(th)
    g = (sn - th * c) / (sn * sn * sn)
    return f, s, g, (f - 3.0 * c * g) / (sn * sn)


def _exp_jet(p, v):
    """``exp_p(v)`` on jets `p`, `v` (order ``ORDER``): with ``a = <v, v>``,
    ``x = C(a) p + S(a) v`` differentiated by the product and chain rules."""
    p0 = p[0]
    v0 = v[0]
    th = math.sqrt(dot(v0, v0))
    c, s, sa, saa = _exp_coef(th)
    ca = -0.5 * s
    x0 = exp(p0, v0)
    a1 = 2.0 * dot(v0, v[1])
    c1 = ca * a1
    s1 = sa * a1
    x1 = comb(1.0, comb(c1, p0, c, p[1]), 1.0, comb(s1, v0, s, v[1]))
    x1 = comb(1.0, x1, -dot(x0, x1), x0)                 # tangent at x0
    if ORDER == 1:
        return (x0, x1)
    a2 = 2.0 * (dot(v[1], v[1]) + dot(v0, v[2]))
    c2 = -0.5 * sa * a1 * a1 + ca * a2
    s2 = saa * a1 * a1 + sa * a2
    x2 = comb(1.0, comb(c2, p0, 2.0 * c1, p[1]), c, p[2])
    x2 = comb(1.0, x2, 1.0, comb(s2, v0, 2.0 * s1, v[1]))
    x2 = comb(1.0, x2, s, v[2])
    return (x0, x1, x2)


def _log_jet(p, q, flip):
    """``log_p(q)`` on jets (``-q`` where `flip` and ``<p, q> < 0``): ``v = F(c) u``,
    ``u = q - c p``, ``c = <p, q>`` (the value and ``u`` as
    ``_SphereJacobi._log_parts`` takes them: ``v = log(p, q)``, ``th = |v|``,
    ``u = sinc(th) v``)."""
    p0 = p[0]
    q0 = q[0]
    if flip != 0.0 and dot(p0, q0) < 0.0:
        if ORDER == 1:
            q = (scale(-1.0, q0), scale(-1.0, q[1]))
        else:
            q = (scale(-1.0, q0), scale(-1.0, q[1]), scale(-1.0, q[2]))
        q0 = q[0]
    v0 = log(p0, q0, 0.0)
    th = math.sqrt(dot(v0, v0))
    f, s, g, fcc = _log_coef(th)
    u0 = scale(s, v0)
    c = dot(p0, q0)
    c1 = dot(p[1], q0) + dot(p0, q[1])
    u1 = comb(1.0, comb(1.0, q[1], -c1, p0), -c, p[1])
    v1 = comb(f, u1, -c1 * g, u0)
    if ORDER == 1:
        return (v0, v1)
    c2 = dot(p[2], q0) + 2.0 * dot(p[1], q[1]) + dot(p0, q[2])
    u2 = comb(1.0, comb(1.0, q[2], -c2, p0), 1.0, comb(-2.0 * c1, p[1], -c, p[2]))
    v2 = comb(fcc * c1 * c1 - g * c2, u0, -2.0 * g * c1, u1)
    v2 = comb(1.0, v2, f, u2)
    return (v0, v1, v2)


def _geo_jet(p, q, t, flip):
    """``exp_p(t log_p q)`` on jets (`t` a scalar jet)."""
    v = LOG_JET(p, q, flip)
    u0 = scale(t[0], v[0])
    u1 = comb(t[1], v[0], t[0], v[1])
    if ORDER == 1:
        return EXP_JET(p, (u0, u1))
    u2 = comb(1.0, comb(t[2], v[0], 2.0 * t[1], v[1]), t[0], v[2])
    return EXP_JET(p, (u0, u1, u2))


def jets(order):
    """``(exp_jet, log_jet, geo_jet)`` of the given order (1 or 2), compiled on
    first use (see the module)."""
    name = f"o{order}"
    e = specialise(_exp_jet, name, HELPER, ORDER=order)
    lg = specialise(_log_jet, name, HELPER, ORDER=order)
    return e, lg, specialise(_geo_jet, name, HELPER, ORDER=order, EXP_JET=e, LOG_JET=lg)
