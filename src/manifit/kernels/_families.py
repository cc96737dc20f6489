"""The curve families of the compiled evaluation, each formula written once.

A family's rows function ``rows(a, h, k, tau, out, i0, i1)`` evaluates the
times ``i0 <= i < i1`` (segment ``k[i]``, local time ``tau[i]``, knot spacings
``h``) of one curve into the flat ``out``: ``ORDER + 1`` blocks of ``m B Q``
entries (``m`` times, ``B`` curves, ``Q`` entries a value), the values, then the
velocities and the covariant accelerations per unit of ``s`` (or, with the
`rates` of :func:`kernel` on rotations, one block of angular velocities,
``Q = 3``).
It is a template (:func:`manifit.kernels._jit.specialise`) over

* the point layout (:mod:`manifit.kernels._layouts`): the entries ``P`` of a
  stored point and ``T`` of a stored tangent vector, their zero tuples ``ZP``,
  ``ZT``, the exponential ``EXP(p, v)`` at a data point, the geodesic
  ``GEO(p, q, w)`` and the output ``PUT(out, m, o, x, rh)``;
* the order ``ORDER`` (0: values; 1: and velocities; 2: and accelerations): at
  order 0 a point is a tuple, at order 1 and 2 a jet ``(x, x', x'')`` of
  derivatives in ``tau`` (:mod:`manifit.kernels._sphere`), and the polynomials
  of tangent vectors (``POLY4``, ``POLY3``, ``LINE``), the constant points
  (``PT``) and the weights (``PARAM``, ``SMOOTH``) come with their
  derivatives.

The families ("blend" serves the unrolled spline too, "bezier" both composite
Bezier methods) and their arrays (``a = (B, ...)``, flat float64, batch ``B``)
are declared by the curve classes (``kernel_family``, ``_kernel_arrays``):

* "blend": ``d`` (n+1, B, P), ``left``, ``right`` (n, 4, B, T): ``exp_L(w
  log_L R)`` with ``L = exp_{d_k}(Bezier(left))``, ``R = exp_{d_{k+1}}
  (Bezier(right))``, ``w`` the smoothstep held at 0 or 1 outside the domain;
* "bl2": the same formula with ``xl``, ``xr`` (n, 3, B, T) for ``left``,
  ``right``: quadratic Bezier curves in ``T_{d_k}`` and ``T_{d_{k+1}}``, the
  smoothstep not held (the family's own constants: the polynomial ``POLY``,
  its ``NC`` controls, ``HOLD``);
* "tangent": ``ref`` (B, P), ``ctrl`` (n, 4, B, T): ``exp_ref(Bezier(ctrl))``;
* "bezier": ``ctrl`` (n, 4, B, P) points: De Casteljau by geodesics;
* "bl1": ``d`` (n+1, B, P), ``p`` (n+1, B, T), ``bp``, ``bm`` (n, B, T), ``bpp``,
  ``bmp`` (n, B, P): tangent lines at ``d_k`` and ``d_{k+1}`` around the
  geodesic ``b_k^+ -> b_{k+1}^-``, two levels of geodesics at the smoothstep;
* "circle": ``ctrl`` (n, 4, B) angles (the lifted spline of ``"unwrap"`` on
  the circle, values only): ``(cos a, sin a)``.
"""

from __future__ import annotations

import math

from . import _rates
from ._drive import parallel
from ._jit import specialise

__all__: list[str] = []


def blend(a, h, k, tau, out, i0, i1):
    """The blended spline (and the unrolled one, and bl2): ``exp_L(w log_L R)``
    of ``L = exp_{d_k}(x(tau))`` and ``R = exp_{d_{k+1}}(y(tau))``, ``x``, ``y``
    the Bezier polynomials ``POLY`` of ``NC`` tangent controls a segment; the
    smoothstep ``w`` held at 0 or 1 outside the domain where ``HOLD``."""
    B, d, left, right = a
    n = h.size
    st = T * B
    m = k.size * B         # points in a block of out
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        rh = 1.0 / h[kk]
        tc = t
        free = 1.0
        if HOLD:
            if kk == 0 and t < 0.0:
                tc = 0.0
                free = 0.0
            elif kk == n - 1 and t > 1.0:
                tc = 1.0
                free = 0.0
        w = SMOOTH(tc, free)
        for j in range(B):
            o = (NC * kk * B + j) * T
            L = EXP(PT(d, (kk * B + j) * P), POLY(left, o, st, t))
            R = EXP(PT(d, ((kk + 1) * B + j) * P), POLY(right, o, st, t))
            PUT(out, m, (i * B + j) * Q, GEO(L, R, w), rh)


def tangent(a, h, k, tau, out, i0, i1):
    """The single tangent space."""
    B, ref, ctrl = a
    st = T * B
    m = k.size * B         # points in a block of out
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        rh = 1.0 / h[kk]
        for j in range(B):
            x = EXP(PT(ref, j * P), POLY4(ctrl, (4 * kk * B + j) * T, st, t))
            PUT(out, m, (i * B + j) * Q, x, rh)


def bezier(a, h, k, tau, out, i0, i1):
    """Composite Bezier: De Casteljau by geodesics."""
    B, ctrl = a
    st = P * B
    m = k.size * B         # points in a block of out
    for i in range(i0, i1):
        kk = k[i]
        t = PARAM(tau[i])
        rh = 1.0 / h[kk]
        for j in range(B):
            o = (4 * kk * B + j) * P
            x0 = PT(ctrl, o)
            x1 = PT(ctrl, o + st)
            x2 = PT(ctrl, o + 2 * st)
            x3 = PT(ctrl, o + 3 * st)
            x0 = GEO(x0, x1, t)
            x1 = GEO(x1, x2, t)
            x2 = GEO(x2, x3, t)
            x0 = GEO(x0, x1, t)
            x1 = GEO(x1, x2, t)
            PUT(out, m, (i * B + j) * Q, GEO(x0, x1, t), rh)


def bl1(a, h, k, tau, out, i0, i1):
    """Bezier-like curve of type I."""
    B, d, p, bp, bm, bpp, bmp = a
    m = k.size * B         # points in a block of out
    for i in range(i0, i1):
        kk = k[i]
        t = PARAM(tau[i])
        w = SMOOTH(tau[i], 1.0)
        rh = 1.0 / h[kk]
        for j in range(B):
            o, o1 = (kk * B + j) * T, ((kk + 1) * B + j) * T
            po, po1 = (kk * B + j) * P, ((kk + 1) * B + j) * P
            x0 = EXP(PT(d, po), LINE(p, o, bp, o, t))
            x1 = GEO(PT(bpp, po), PT(bmp, po), t)
            x2 = EXP(PT(d, po1), LINE(bm, o, p, o1, t))
            x0 = GEO(x0, x1, w)
            x1 = GEO(x1, x2, w)
            PUT(out, m, (i * B + j) * Q, GEO(x0, x1, w), rh)


def circle(a, h, k, tau, out, i0, i1):
    """The circle's lifted spline: ``(cos a, sin a)`` of the cubic Bezier angle."""
    B, ctrl = a
    for i in range(i0, i1):
        kk = k[i]
        t = tau[i]
        s = 1.0 - t
        b0, b1, b2, b3 = s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t
        for j in range(B):
            o = 4 * kk * B + j
            x = ctrl[o] * b0 + ctrl[o + B] * b1 + ctrl[o + 2 * B] * b2 + ctrl[o + 3 * B] * b3
            oo = (i * B + j) * 2
            out[oo] = math.cos(x)
            out[oo + 1] = math.sin(x)


#: family name -> (template, its own constants)
FAMILIES = {"blend": (blend, dict(NC=4, HOLD=True, POLY="POLY4")),
            "bl2": (blend, dict(NC=3, HOLD=False, POLY="POLY3")),
            "tangent": (tangent, {}), "bezier": (bezier, {}), "bl1": (bl1, {}),
            "circle": (circle, {})}


def kernel(family, layout, order, rates=None):
    """``(rows, parallel)``: the rows function of `family` for the
    :class:`~manifit.kernels._layouts.Layout` `layout` at `order` and its
    parallel driver (:func:`manifit.kernels._drive.parallel`), each compiled on
    its first call (or loaded from the cache); `rates` ("body", "space"): the
    angular velocities only, 3 entries a value (see ``Layout.ops``)."""
    template, own = FAMILIES[family]
    own_rates = _rates.template(family, layout) if rates else None
    if own_rates is not None:
        # the family's own pass on the group (:mod:`manifit.kernels._rates`)
        name = f"{family}_{layout.key}_{rates}"
        rows = specialise(own_rates, name, **_rates.constants(rates))
        return rows, parallel(rows)
    if family == "circle":
        name, consts = "circle", {}
    else:
        ops = layout.ops(order, rates)
        name = f"{family}_{layout.key}_o{order}" + (f"_{rates}" if rates else "")
        # a family's own constants; "POLY" names one of the layout's polynomials
        consts = dict(ops, **{key: ops[val] if key == "POLY" else val
                              for key, val in own.items()})
    rows = specialise(template, name, **consts)
    return rows, parallel(rows)
