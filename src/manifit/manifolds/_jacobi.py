r"""The interface of the closed-form differentials of exp and log (Jacobi fields),
which a manifold returns from :meth:`~manifit.manifolds.Manifold.jacobi`.

An object of this interface has the forward (tangent) derivatives of

* ``exp(p, v)`` with respect to the base point and the tangent vector,
* ``log(p, q)`` with respect to both points,
* ``geodesic(p, q, tau) = exp(p, tau log(p, q))`` (chain rule of the two),

in ambient coordinates: for a direction ``dp`` tangent at ``p`` (and ``dv``, the
ambient derivative of the tangent vector field ``v``), ``exp_jvp`` returns the
ambient derivative ``dq``, tangent at ``q = exp(p, v)``; ``log_jvp`` returns the
ambient derivative of ``v = log(p, q)`` (not tangent in general: the tangent
space moves with ``p``).  ``covariant`` turns the ambient derivative of a
tangent field into its covariant derivative where the metric is not the ambient
one (affine-invariant SPD), so that ``d/de <s, s> = 2 <Ds, s>`` holds with the
manifold's inner product; ``acceleration(p, v, a)`` is the covariant derivative
at ``p`` of a velocity field of value ``v`` and ambient derivative ``a``.

Every derivative argument carries one more leading axis than the points (the
directions), so that the values (trigonometric functions, eigen-decompositions)
are computed once for all directions; ``None`` stands for a zero direction.

The closed forms live with their manifolds: ``Sphere(n)``, ``Quaternions()``
(S^3 with the nearest representative) and ``Hyperbolic(n)``
(:mod:`manifit.manifolds._sphere`, curvature +1 and -1), ``SO(3)``
(:mod:`manifit.manifolds._so3`), ``SE3()`` (SO(3) on the rotation block,
identity on the translation), ``SPD(n)`` affine-invariant
(:mod:`manifit.manifolds._spd`, the Daleckii–Krein formula).  Other manifolds
return ``None`` and the callers fall back to finite differences.

References
----------
J. Cheeger, D. Ebin, "Comparison theorems in Riemannian geometry" (Jacobi
fields of symmetric spaces); T. D. Barfoot, "State estimation for robotics"
(2017), Section 7.1 (SO(3) Jacobians); R. Bhatia, "Matrix analysis" (1997),
Theorem V.3.3 (Daleckii–Krein).

Examples
--------
>>> import numpy as np
>>> from manifit.manifolds import Sphere
>>> S2 = Sphere(2); J = S2.jacobi()
>>> p, v = np.array([0., 0., 1.]), np.array([0.3, 0., 0.])
>>> dv = np.array([[0., 1., 0.]])                    # one direction
>>> q, dq = J.exp_jvp(p, v, None, dv)
>>> fd = (S2.exp(p, v + 1e-6 * dv[0]) - S2.exp(p, v - 1e-6 * dv[0])) / 2e-6
>>> bool(np.allclose(dq[0], fd, atol=1e-9))
True
"""

from __future__ import annotations

import numpy as np

__all__: list[str] = []

# Below this argument the coefficient functions use their Taylor polynomials
# (truncation error below theta^6 < 1e-18); above, the closed forms lose at most
# eps / theta^2 relative accuracy in terms that are O(theta^2) themselves.
_SMALL = 1e-3


def _dot(a, b):
    return np.sum(a * b, axis=-1, keepdims=True)


def _series(th, closed, coeffs):
    """``closed(th)`` (evaluated where ``th >= _SMALL``), or the even polynomial."""
    small = th < _SMALL
    ts = np.where(small, 1.0, th)
    with np.errstate(invalid="ignore", divide="ignore"):
        val = closed(ts)
    t2 = th * th
    poly = sum(c * t2 ** k for k, c in enumerate(coeffs))
    return np.where(small, poly, val)


def _or_zero(x):
    """`x`, or 0 for a missing (None) direction."""
    return 0.0 if x is None else x


class Jacobi:
    """Generic chain rule; subclasses provide ``exp_jvp``, ``log_jvp`` and
    ``acceleration``."""

    def __init__(self, M):
        self.M = M

    def geodesic_jvp(self, p, q, tau, dp, dq):
        """``(g, dg)`` for ``g = exp(p, tau log(p, q))``; `tau` broadcasts against the
        batch axes of the points (shaped with trailing ones)."""
        v, dv = self.log_jvp(p, q, dp, dq)
        return self.exp_jvp(p, tau * v, dp, tau * dv)

    def covariant(self, c, dc, s, ds):
        """Covariant derivative of the tangent field ``s`` (ambient derivative ``ds``)."""
        return ds
