"""The special orthogonal group SO(n) with the bi-invariant Frobenius metric."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
import scipy.linalg

from .. import kernels as _kernels
from ._base import Manifold, _check_int, _size_tuple

__all__ = ["SO"]


def _skew(a):
    return 0.5 * (a - np.swapaxes(a, -1, -2))


def _hat3(w):
    z = np.zeros(w.shape[:-1])
    x, y, t = w[..., 0], w[..., 1], w[..., 2]
    return np.stack([np.stack([z, -t, y], -1),
                     np.stack([t, z, -x], -1),
                     np.stack([-y, x, z], -1)], -2)


def _vee3(a):
    return np.stack([a[..., 2, 1], a[..., 0, 2], a[..., 1, 0]], axis=-1)


def _rodrigues(w):
    """Rotation matrices exp(hat(w)) for rotation vectors w (..., 3), written entry by
    entry: R = cos(th) I + sinc(th) hat(w) + (1 - cos th)/th^2 w w^T, with
    (1 - cos th)/th^2 = sinc(th/2)^2 / 2 so that no branch is needed near 0."""
    th = np.sqrt(np.sum(w * w, axis=-1))
    a = np.sinc(th / np.pi)
    b = 0.5 * np.sinc(th / (2.0 * np.pi)) ** 2
    c = np.cos(th)
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    r = np.empty(w.shape[:-1] + (3, 3))
    bx, by, bz = b * x, b * y, b * z
    ax, ay, az = a * x, a * y, a * z
    r[..., 0, 0] = c + bx * x
    r[..., 1, 1] = c + by * y
    r[..., 2, 2] = c + bz * z
    r[..., 0, 1] = bx * y - az
    r[..., 1, 0] = bx * y + az
    r[..., 0, 2] = bx * z + ay
    r[..., 2, 0] = bx * z - ay
    r[..., 1, 2] = by * z - ax
    r[..., 2, 1] = by * z + ax
    return r


def _rotation_matrices(w):
    """exp(hat(w)) through scipy's compiled Rodrigues formula (about twice as fast
    as the NumPy one for large batches); elementwise, so a batch gives bit for bit
    the values of its members computed one by one."""
    w = np.asarray(w, dtype=float)
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(w.reshape(-1, 3)).as_matrix().reshape(w.shape[:-1] + (3, 3))


def _expm_so3(omega_hat):
    """Matrix exponential of skew matrices (Rodrigues)."""
    return _rodrigues(_vee3(omega_hat))


def _quat_from_matrix(r):
    """Unit quaternions (x, y, z, w), w >= 0, of rotation matrices (Shepperd's
    method: build the quaternion from the largest of trace and diagonal, which
    keeps it accurate for every angle, including angles near pi)."""
    r = np.asarray(r, dtype=float)
    r00, r11, r22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    tr = r00 + r11 + r22
    s21, s12 = r[..., 2, 1], r[..., 1, 2]
    s02, s20 = r[..., 0, 2], r[..., 2, 0]
    s10, s01 = r[..., 1, 0], r[..., 0, 1]
    choice = np.argmax(np.stack([r00, r11, r22, tr]), axis=0)
    c0, c1, c2 = choice == 0, choice == 1, choice == 2
    d01, d02, d12 = s01 + s10, s02 + s20, s12 + s21        # 4xy, 4xz, 4yz
    e0, e1, e2 = s21 - s12, s02 - s20, s10 - s01           # 4wx, 4wy, 4wz

    def pick(a0, a1, a2, a3):
        return np.where(c0, a0, np.where(c1, a1, np.where(c2, a2, a3)))

    q = np.stack([pick(1 - tr + 2 * r00, d01, d02, e0),
                  pick(d01, 1 - tr + 2 * r11, d12, e1),
                  pick(d02, d12, 1 - tr + 2 * r22, e2),
                  pick(e0, e1, e2, 1 + tr)], axis=-1)
    q = q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))
    # Canonical sign: w >= 0; at w == 0 (angle exactly pi) the first nonzero
    # component of the vector part is made positive.
    vec = q[..., :3]
    first = np.take_along_axis(vec, np.argmax(vec != 0, axis=-1)[..., None], -1)[..., 0]
    flip = (q[..., 3] < 0) | ((q[..., 3] == 0) & (first < 0))
    return np.where(flip[..., None], -q, q)


def _rotvec_from_matrix(r):
    """Principal rotation vectors (angle in [0, pi]) of rotation matrices."""
    q = _quat_from_matrix(r)
    vec, w = q[..., :3], q[..., 3]
    half = np.arctan2(np.sqrt(np.sum(vec * vec, axis=-1)), w)  # theta / 2 in [0, pi/2]
    # omega = vec * theta / sin(theta / 2) = 2 vec / sinc(half / pi)
    return vec * (2.0 / np.sinc(half / np.pi))[..., None]


def _logm_so3(r):
    """Principal logarithm of rotation matrices as skew matrices (angle in [0, pi])."""
    return _hat3(_rotvec_from_matrix(r))


def _check_so3(p, atol):
    """:meth:`SO.check_point` for n = 3 by the compiled kernel (one pass, no
    temporaries of the size of the data)."""
    from ..kernels import _points

    flat = np.ascontiguousarray(p).reshape(-1, 9)
    out = np.empty(len(flat), dtype=bool)
    _points.so3_check(flat, float(atol), out)
    return out.reshape(p.shape[:-2])[()]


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
    * n >= 4: ``scipy.linalg.expm`` (batched) and ``scipy.linalg.logm`` (one
      matrix at a time; this is the slow path).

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

    _kernel = "so"   # compiled kernels for this exact type and n = 3 (manifit.kernels)

    def __init__(self, n: int) -> None:
        self.n = n = _check_int(n, "n", 2)
        self.point_shape = (n, n)

    @property
    def dim(self):
        return self.n * (self.n - 1) // 2

    # Lie-algebra maps ---------------------------------------------------------
    def _expm(self, omega):
        if self.n == 3:
            return _expm_so3(omega)
        if self.n == 2:
            a = omega[..., 1, 0]
            c, s = np.cos(a), np.sin(a)
            return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
        return scipy.linalg.expm(omega)

    def _logm(self, r):
        if self.n == 3:
            return _logm_so3(r)
        if self.n == 2:
            a = np.arctan2(r[..., 1, 0] - r[..., 0, 1], r[..., 0, 0] + r[..., 1, 1])
            a = np.where(a == -np.pi, np.pi, a)
            z = np.zeros_like(a)
            return np.stack([np.stack([z, -a], -1), np.stack([a, z], -1)], -2)
        flat = r.reshape((-1,) + self.point_shape)
        out = np.empty_like(flat)
        for i, m in enumerate(flat):
            out[i] = np.real(scipy.linalg.logm(m))
        return _skew(out).reshape(r.shape)

    # Manifold interface ---------------------------------------------------------
    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind(self) == "so3":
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
        (one exp and one log; exact, an isometry of the tangent spaces).

        Parameters
        ----------
        p, q : array_like, shape (..., n, n)
            Rotations (broadcast).
        v : array_like, shape (..., n, n)
            Tangent vectors at `p` (leading axes broadcast against `p`).

        Returns
        -------
        ndarray
            The transported vectors, tangent at `q`.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SO
        >>> M = SO(3)
        >>> p, q = M.random_point(0), M.random_point(1)
        >>> v = M.random_tangent(p, 2)
        >>> u = M.transport(p, q, v)
        >>> bool(np.isclose(M.norm(q, u), M.norm(p, v)))            # an isometry
        True
        >>> bool(np.allclose(M.transport(p, q, M.log(p, q)), -M.log(q, p)))
        True
        """
        if _kernels.kind(self) == "so3":
            return _kernels.manifold_transport("so3", p, q, v)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        m = self.exp(p, 0.5 * self.log(p, q))
        pt = np.swapaxes(p, -1, -2)
        return m @ (pt @ v) @ (pt @ m)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind(self) == "so3":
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
        if _kernels.kind(self) == "so3":
            return _kernels.manifold_op("so3", "dist", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        w = self._logm(np.swapaxes(p, -1, -2) @ q)
        return np.sqrt(np.sum(w * w, axis=(-2, -1)))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        p = np.asarray(p, dtype=float)
        if _kernels.kind(self) == "so3" and p.shape[-2:] == (3, 3) and np.ndim(atol) == 0:
            return _check_so3(p, atol)
        finite = np.all(np.isfinite(p), axis=(-2, -1))
        ps = np.where(finite[..., None, None], p, 0.0)
        err = np.max(np.abs(np.swapaxes(ps, -1, -2) @ ps - np.eye(self.n)), axis=(-2, -1))
        return finite & (err <= atol) & (np.linalg.det(ps) > 0)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Closest rotation in the Frobenius norm (polar factor with det fixed to +1).

        Parameters
        ----------
        x : array_like, shape=[..., *point_shape]
            Ambient arrays.

        Returns
        -------
        ndarray, shape=[..., *point_shape]
            Points of the manifold.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SO
        >>> M = SO(3)
        >>> p = M.random_point(0)
        >>> q = M.projection(p + 1e-3 * np.random.default_rng(1).standard_normal(p.shape))
        >>> bool(M.check_point(q)), bool(M.dist(M.projection(p), p) < 1e-8)
        (True, True)
        """
        x = np.asarray(x, dtype=float)
        u, _, vt = np.linalg.svd(x)
        d = np.sign(np.linalg.det(u @ vt))
        d = np.where(d == 0, 1.0, d)
        u = np.concatenate([u[..., :-1], u[..., -1:] * d[..., None, None]], axis=-1)
        return u @ vt

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Haar-uniform random rotations (QR of a Gaussian matrix, signs fixed).

        Parameters
        ----------
        rng : {None, int, numpy.random.Generator}, optional
            Seed or generator, as for :func:`numpy.random.default_rng`.
        size : int or tuple of int, optional
            Batch shape (default ``()``: one point).

        Returns
        -------
        ndarray, shape=(*size, *point_shape)
            Random points of the manifold.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SO
        >>> M = SO(3)
        >>> p = M.random_point(0, size=3)
        >>> p.shape == (3,) + M.point_shape
        True
        >>> bool(M.check_point(p).all()), np.array_equal(M.random_point(0, size=3), p)
        (True, True)
        """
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
