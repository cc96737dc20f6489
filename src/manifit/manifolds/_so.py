"""The special orthogonal group SO(n) with the bi-invariant Frobenius metric."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from .. import kernels as _kernels
from ._base import Manifold, _check_int, _size_tuple
from ._jacobi import Jacobi
from ._linalg import _expm_skew, _logm_rotation
from ._so4 import IsoclinicCover
from ._so3 import (SO3Jacobi, SO3Model, _check_so3, _expm_so3, _logm_so3, _rodrigues,
                   _rotation_matrices, _rotvec_from_matrix)

__all__ = ["SO"]


def _skew(a):
    return 0.5 * (a - np.swapaxes(a, -1, -2))


def _eigen(omega):
    """A unitary eigenbasis ``U`` and the angles ``theta`` of skew `omega`
    (``omega = U diag(i theta) U^H``), from the Hermitian ``i omega``."""
    mu, u = np.linalg.eigh(1j * omega)
    return u, -mu


def _divided_exp(th):
    r"""The divided differences of ``exp`` at ``i theta``:
    :math:`(e^{i\theta_a} - e^{i\theta_b}) / (i\theta_a - i\theta_b)
    = e^{i(\theta_a + \theta_b)/2}\,\mathrm{sinc}((\theta_a - \theta_b)/2)`,
    a form without cancellation for close angles."""
    a, b = th[..., :, None], th[..., None, :]
    return np.exp(0.5j * (a + b)) * np.sinc(0.5 * (a - b) / np.pi)


def _in_basis(u, f, x):
    """``U (f o (U^H x U)) U^H`` (real part): the differential of a matrix function
    of a normal matrix (Daleckii-Krein) with divided differences `f`."""
    uh = np.conj(np.swapaxes(u, -1, -2))
    return np.real(u @ (f * (uh @ x @ u)) @ uh)


class SOJacobi(Jacobi):
    r"""Differentials of exp and log on SO(n), n >= 4: in the unitary eigenbasis
    of the Lie algebra element, the divided differences of ``exp`` (and their
    reciprocals for ``log``), as :class:`SO3Jacobi` gives them in closed form."""

    def acceleration(self, p, v, a):
        """The tangent part ``p skew(p^T a)`` (the bi-invariant metric is the ambient one)."""
        return p @ _skew(np.swapaxes(p, -1, -2) @ a)

    def exp_jvp(self, p, v, dp, dv):
        pt = np.swapaxes(p, -1, -2)
        om = _skew(pt @ v)
        u, th = _eigen(om)
        e = self.M._expm(om)
        q = p @ e
        m = 0.0
        if dp is not None:
            m = m + np.swapaxes(dp, -1, -2) @ v
        if dv is not None:
            m = m + pt @ dv
        dq = p @ _in_basis(u, _divided_exp(th), _skew(m + np.zeros_like(om)))
        if dp is not None:
            dq = dq + p @ _skew(pt @ dp) @ e
        return q, dq

    def log_jvp(self, p, q, dp, dq):
        pt = np.swapaxes(p, -1, -2)
        r = pt @ q
        z = self.M._logm(r)
        u, th = _eigen(z)
        dr = np.zeros_like(r)
        a = None if dp is None else _skew(pt @ dp)
        if dq is not None:
            dr = dr + r @ _skew(np.swapaxes(q, -1, -2) @ dq)
        if a is not None:
            dr = dr - a @ r
        dv = p @ _in_basis(u, 1.0 / _divided_exp(th), dr)
        if a is not None:
            dv = dv + p @ (a @ z)
        return p @ z, dv


class SO(Manifold):
    r"""The rotation group :math:`SO(n)` of n x n orthogonal matrices with det 1.

    Points are ``(n, n)`` arrays.  Tangent vectors at ``X`` are stored in ambient
    coordinates, ``H = X Omega`` with ``Omega`` skew-symmetric.  The metric is the
    Frobenius inner product ``<H1, H2> = trace(H1^T H2)`` (the paper's Table 5),
    so that ``dist(X, Y) = ||log(X^T Y)||_F``; for n = 3 this is sqrt(2) times
    the rotation angle, and the injectivity radius is ``sqrt(2) pi``.

    Parameters
    ----------
    n : int
        Matrix size (n >= 2).

    Notes
    -----
    * ``exp_X(H) = X expm(X^T H)`` and ``log_X(Y) = X logm(X^T Y)``.
    * n = 2: closed form by the rotation angle ``atan2``; a rotation by exactly
      pi has log angle +pi.
    * n = 3: Rodrigues' formula with ``np.sinc`` (no branch near zero) and a
      logarithm through the unit quaternion (Shepperd's method), accurate up to
      and including the angle pi.  At exactly pi (the cut locus) the axis sign is
      chosen so that the first nonzero axis component is positive.
    * n >= 4: batched closed forms through the symmetric eigenproblems of
      ``Omega^T Omega`` (exp) and of ``(R + R^T) / 2`` (log; angles from
      ``atan2``, accurate near 0 and pi).  At exactly pi the plane's
      orientation is a deterministic choice (see ``_linalg._logm_rotation``).

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import SO
    >>> M = SO(3)
    >>> X = np.eye(3)
    >>> H = np.array([[0., -1., 0.], [1., 0., 0.], [0., 0., 0.]]) * np.pi / 2
    >>> Y = M.exp(X, H)              # rotation by 90 degrees about z
    >>> np.round(Y, 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    >>> bool(np.isclose(M.dist(X, Y), np.sqrt(2) * np.pi / 2))
    True
    """

    ambient_metric = True

    def __init__(self, n: int) -> None:
        self.n = n = _check_int(n, "n", 2)
        self.point_shape = (n, n)

    @property
    def dim(self):
        return self.n * (self.n - 1) // 2

    # geometry (see Manifold): closed forms for n = 3, the compiled kernels too
    @property
    def kernel_kind(self):
        return "so3" if self.n == 3 else None

    @property
    def rotation_kind(self):
        return "so3" if self.n == 3 else None

    def jacobi(self):
        return SO3Jacobi(self) if self.n == 3 else SOJacobi(self) if self.n > 3 else None

    def regression_model(self):
        return SO3Model(self) if self.n == 3 else None

    def isoclinic(self) -> Any:
        """The double cover of SO(4) by pairs of unit quaternions, or None.

        Every rotation of R^4 is ``x -> a x conj(b)`` for unit quaternions ``(a, b)``
        (scalar first), unique up to the joint sign; the Frobenius metric is 4 times
        the product metric of the pair.  The default method fits SO(4) data on the
        pairs: two problems on the 3-sphere.

        Returns
        -------
        object or None
            For n = 4, an object with ``pairs(X)`` (shape ``(..., 2, 4)``),
            ``matrices(q)``, ``tangents(V, q)``, ``matrix_tangents(q, u)``,
            ``near(q, ref)`` and ``factor`` (4); None for other n.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SO
        >>> C = SO(4).isoclinic()
        >>> q = np.array([[0.6, 0.8, 0.0, 0.0], [0.0, 0.0, 0.6, 0.8]])   # (a, b)
        >>> X = C.matrices(q)
        >>> bool(np.allclose(X @ X.T, np.eye(4))), bool(np.allclose(C.near(C.pairs(X), q), q))
        (True, True)
        >>> SO(3).isoclinic() is None
        True
        """
        return IsoclinicCover() if self.n == 4 else None

    def tangent_basis(self, p: ArrayLike, d: int | None = None) -> NDArray[np.float64]:
        # p (E_ba - E_ab) / sqrt(2) for a < b
        n = self.n
        E = []
        for a in range(n):
            for b in range(a + 1, n):
                x = np.zeros((n, n))
                x[b, a], x[a, b] = 1.0 / np.sqrt(2.0), -1.0 / np.sqrt(2.0)
                E.append(x)
        return np.stack([np.asarray(p, dtype=float) @ x for x in E])

    # Lie-algebra maps ---------------------------------------------------------
    def _expm(self, omega):
        if self.n == 3:
            return _expm_so3(omega)
        if self.n == 2:
            a = omega[..., 1, 0]
            c, s = np.cos(a), np.sin(a)
            return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
        return _expm_skew(omega)

    def _logm(self, r):
        if self.n == 3:
            return _logm_so3(r)
        if self.n == 2:
            a = np.arctan2(r[..., 1, 0] - r[..., 0, 1], r[..., 0, 0] + r[..., 1, 1])
            a = np.where(a == -np.pi, np.pi, a)
            z = np.zeros_like(a)
            return np.stack([np.stack([z, -a], -1), np.stack([a, z], -1)], -2)
        return _logm_rotation(r)

    # Manifold interface ---------------------------------------------------------
    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, v) == "so3":
            return _kernels.manifold_op("so3", "exp", p, v)
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        m = np.swapaxes(p, -1, -2) @ v
        if self.n == 3:  # skew part of p^T v as a rotation vector, then Rodrigues
            w = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                                m[..., 1, 0] - m[..., 0, 1]], axis=-1)
            return p @ _rotation_matrices(w)
        return p @ self._expm(_skew(m))

    def transport(self, p: ArrayLike, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        r"""Parallel transport of `v` from :math:`T_p` to :math:`T_q` along the
        minimizing geodesic.

        With the bi-invariant metric the geodesic is :math:`p e^{tX}`,
        :math:`X = p^T \log_p q`, and transport conjugates the body velocity by
        :math:`e^{X/2}`: :math:`\mathrm{PT}(v) = p\,e^{X/2} (p^T v)\, e^{X/2}
        = m\, p^T v\, p^T m` with :math:`m = p\,e^{X/2}` the geodesic midpoint
        (one exp and one log; exact, an isometry of the tangent spaces)."""
        if _kernels.kind_for(self, p, q, v) == "so3":
            return _kernels.manifold_transport("so3", p, q, v)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        m = self.exp(p, 0.5 * self.log(p, q))
        pt = np.swapaxes(p, -1, -2)
        return m @ (pt @ v) @ (pt @ m)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "so3":
            return _kernels.manifold_op("so3", "log", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        if self.n == 3:  # p hat(w) has rows p_i x w
            w = _rotvec_from_matrix(np.swapaxes(p, -1, -2) @ q)
            return np.cross(p, w[..., None, :])
        v = p @ self._logm(np.swapaxes(p, -1, -2) @ q)
        if self.n > 3:  # logm leaves rounding noise at the identity: log(p, p) = 0 exactly
            v = np.where(np.all(p == q, axis=(-2, -1))[..., None, None], 0.0, v)
        return v

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if self.n > 3:
            return super().dist(p, q)
        if _kernels.kind_for(self, p, q) == "so3":
            return _kernels.manifold_op("so3", "dist", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        w = self._logm(np.swapaxes(p, -1, -2) @ q)
        return np.sqrt(np.sum(w * w, axis=(-2, -1)))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        p = np.asarray(p, dtype=float)
        if _kernels.kind_for(self, p) == "so3" and p.shape[-2:] == (3, 3) and np.ndim(atol) == 0:
            return _check_so3(p, atol)
        finite = np.all(np.isfinite(p), axis=(-2, -1))
        ps = np.where(finite[..., None, None], p, 0.0)
        err = np.max(np.abs(np.swapaxes(ps, -1, -2) @ ps - np.eye(self.n)), axis=(-2, -1))
        return finite & (err <= atol) & (np.linalg.det(ps) > 0)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Closest rotation in the Frobenius norm (polar factor with det fixed to +1)."""
        x = np.asarray(x, dtype=float)
        u, _, vt = np.linalg.svd(x)
        d = np.sign(np.linalg.det(u @ vt))
        d = np.where(d == 0, 1.0, d)
        u = np.concatenate([u[..., :-1], u[..., -1:] * d[..., None, None]], axis=-1)
        return u @ vt

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Haar-uniform random rotations (QR of a Gaussian matrix, signs fixed)."""
        rng = np.random.default_rng(rng)
        g = rng.standard_normal(_size_tuple(size) + self.point_shape)
        q, r = np.linalg.qr(g)
        q = q * np.sign(np.diagonal(r, axis1=-2, axis2=-1))[..., None, :]
        d = np.linalg.det(q)
        q[..., :, 0] *= d[..., None]
        return q

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        a = rng.standard_normal(p.shape)
        # (A - A^T)/2 has coordinate std 1 in the orthonormal basis (e_i e_j^T - e_j e_i^T)/sqrt(2).
        return scale * (p @ _skew(a))

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        return np.full(p.shape[:-2], np.sqrt(2.0) * np.pi)
