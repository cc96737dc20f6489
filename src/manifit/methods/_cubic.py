"""Exact derivatives of the curves whose segments are cubic polynomials on a
flat manifold (the smoothing spline itself; their classes declare
``cubic_on_flat``): ``"blend"``, ``"unrolled"``, ``"bezier"``,
``"bezier-midpoint"`` and ``"tangent"``.

Each segment's power coefficients in its local time ``tau`` come from its values
at ``tau = 0, 1/3, 2/3, 1`` (exact for a cubic; rounding about
``eps * |B| / h**nu``, as for the coefficients of a B-spline).  At many times
(at least one per segment) the derivative is evaluated as a piecewise
polynomial by :class:`scipy.interpolate.PPoly`, whose intervals are those of
:meth:`manifit.ManifoldCurve._locate` (the right-hand segment at a knot).
"""

from __future__ import annotations

import numpy as np

__all__: list[str] = []

NODES = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0])
# Power-basis coefficients of the Lagrange basis on NODES: row j is node j's polynomial.
LAGRANGE = np.linalg.inv(np.vander(NODES, 4, increasing=True)).T   # (node, power)


def on_flat(curve):
    """Whether the segments of `curve` are cubic polynomials (its class declares
    ``cubic_on_flat``, on a flat manifold, ``M.is_flat``)."""
    return curve.cubic_on_flat and curve._manifold.is_flat


def coefficients(curve, seg):
    """The power coefficients (4, len(seg), ...) of the segments `seg`, from the
    curve's ``_cubic_values`` (its values, or a polynomial that differs from them
    by a constant: ``"tangent"``'s in its tangent space, without the offset of the
    reference point)."""
    own = getattr(curve, "_cubic_coefficients", None)
    if own is not None:                         # from the curve's own controls
        return own(seg)
    m = len(seg)
    kk = np.repeat(seg, 4)
    vals = curve._cubic_values(kk, np.tile(NODES, m))
    tail = vals.shape[1:]
    nodes = np.moveaxis(vals.reshape((m, 4, -1)), 1, 0).reshape(4, -1)   # (node, ...)
    return (LAGRANGE.T @ nodes).reshape((4, m) + tail)


def at(coef, h, k, tau, nu):
    """Derivative `nu` (1 or 2) in the curve's time of the cubic segments with
    power coefficients `coef` (4, segments, ...) and lengths `h`, at segments `k`,
    local times `tau`."""
    t = tau.reshape((len(k),) + (1,) * (coef.ndim - 2))
    hk = h[k].reshape(t.shape)
    if nu == 1:
        return (coef[1][k] + t * (2.0 * coef[2][k] + t * (3.0 * coef[3][k]))) / hk
    return (2.0 * coef[2][k] + t * (6.0 * coef[3][k])) / (hk * hk)


def derivative(curve, k, tau, nu):
    """Derivative `nu` at segments `k`, local times `tau`: from every segment's
    coefficients when there are at least as many times, else from those of `k`."""
    m = len(k)
    if m >= curve.n_segments:
        return at(coefficients(curve, np.arange(curve.n_segments)), curve._h, k, tau, nu)
    return at(coefficients(curve, k), curve._h[k], np.arange(m), tau, nu)


def in_domain(t, flat, extrapolate):
    """Whether the times `flat` (1-D, not empty) are finite and, without
    `extrapolate`, within the domain of the knots `t` up to the tolerance of
    :meth:`manifit.ManifoldCurve._locate` (else the general path reports them)."""
    with np.errstate(invalid="ignore"):
        lo, hi = float(np.min(flat)), float(np.max(flat))
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return False
    fuzz = 1e-12 * (t[-1] - t[0])
    return bool(extrapolate) or (lo >= t[0] - fuzz and hi <= t[-1] + fuzz)


def call(curve, s, nu, extrapolate):
    """``curve(s, nu)`` for nu = 1, 2 at many times (at least one per segment) by
    :class:`scipy.interpolate.PPoly`; None where the general path must run
    (other curves, few times, or times it reports: not finite or outside)."""
    if not on_flat(curve) or not type(curve).__module__.startswith("manifit."):
        return None
    s = curve._times(s)
    flat = s.ravel()
    n = curve.n_segments
    if flat.size < n:
        return None
    t = curve._t
    if not in_domain(t, flat, extrapolate):
        return None
    if not extrapolate:
        flat = np.clip(flat, t[0], t[-1])
    from scipy.interpolate import PPoly

    coef = coefficients(curve, np.arange(n))
    # powers of tau = (s - t_k) / h_k to powers of s - t_k, the highest first
    scale = (curve._h[None, :] ** np.arange(4.0)[:, None]).reshape(
        (4, n) + (1,) * (coef.ndim - 2))
    with np.errstate(over="ignore", invalid="ignore"):
        out = PPoly((coef / scale)[::-1], t, extrapolate=True)(flat, nu)
        if not np.isfinite(np.sum(out)):
            return None                          # (the general path names the times)
    return out.reshape(s.shape + out.shape[1:])
