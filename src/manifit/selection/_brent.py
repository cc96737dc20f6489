"""Brent's minimisation of a function of one variable on a bounded interval.

R. P. Brent, *Algorithms for Minimization without Derivatives* (1973), chapter 5:
golden-section steps, replaced by the minimum of the parabola through the three best
points whenever that parabola is trusted.  It is the algorithm of
``scipy.optimize.minimize_scalar(method="bounded")``, with the same tolerance rule
and the same first point, so it visits the same values (a test checks it); it lives
here because importing :mod:`scipy.optimize` costs 0.6 to 1 s, longer than a small
search of ``lam`` itself.
"""

from __future__ import annotations

import math

__all__ = ["bounded_min"]

_GOLD = 0.5 * (3.0 - math.sqrt(5.0))
_SQRT_EPS = math.sqrt(2.2e-16)


def _parabola_step(x, w, v, fx, fw, fv, lo, hi, e):
    """The step to the parabola's minimum through ``(x, w, v)``, or None where it is
    not trusted (it would leave ``(lo, hi)`` or not halve the step before last)."""
    r = (x - w) * (fx - fv)
    q = (x - v) * (fx - fw)
    p = (x - v) * q - (x - w) * r
    q = 2.0 * (q - r)
    if q > 0.0:
        p = -p
    q = abs(q)
    if abs(p) < abs(0.5 * q * e) and q * (lo - x) < p < q * (hi - x):
        return p / q
    return None


def bounded_min(f, lo, hi, xatol=1e-5, maxfev=500):
    """``(x, f(x), evaluations)``: a local minimiser of `f` on ``[lo, hi]``.

    Stops when the bracket around the best point ``x`` is within
    ``2 (sqrt(eps) |x| + xatol / 3)`` of it, or after `maxfev` evaluations of `f`.
    `f` may return ``inf`` (a value never preferred).

    >>> x, fx, n = bounded_min(lambda x: (x - 0.3) ** 2, -1.0, 2.0)
    >>> round(x, 5), n < 10
    (0.3, True)
    """
    a, b = float(lo), float(hi)
    x = w = v = a + _GOLD * (b - a)
    fx = fw = fv = f(x)
    nfev = 1
    step = prev = 0.0                  # the last step and the one before it
    while nfev < maxfev:
        mid = 0.5 * (a + b)
        tol = _SQRT_EPS * abs(x) + xatol / 3.0
        if abs(x - mid) <= 2.0 * tol - 0.5 * (b - a):
            break
        d = None
        if abs(prev) > tol:
            e, prev = prev, step
            d = _parabola_step(x, w, v, fx, fw, fv, a, b, e)
            if d is not None and (x + d - a < 2.0 * tol or b - (x + d) < 2.0 * tol):
                d = tol if mid >= x else -tol      # not within 2 tol of an end
        if d is None:                  # golden section of the larger part
            prev = (a - x) if x >= mid else (b - x)
            d = _GOLD * prev
        step = d
        u = x + math.copysign(max(abs(d), tol), d if d != 0 else 1.0)
        fu = f(u)
        nfev += 1
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return x, fx, nfev
