"""Unit quaternions as rotations of R^3 (q and -q identified), and conversions."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kernels as _kernels
from ._base import Manifold
from ._linalg import _finite_or_zero, _require_point_shape
from ._jacobi import _dot
from ._so3 import _quat_from_matrix
from ._sphere import Sphere, SphereJacobi

__all__ = [
    "Quaternions",
    "quaternion_from_matrix",
    "matrix_from_quaternion",
    "from_rotation",
    "to_rotation",
]


def quaternion_from_matrix(r: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternions ``(x, y, z, w)`` of rotation matrices.

    Parameters
    ----------
    r : array_like, shape=[..., 3, 3]
        Rotation matrices.

    Returns
    -------
    q : ndarray, shape=[..., 4]
        Scalar-last quaternions (SciPy's convention) with ``w >= 0`` (at
        ``w == 0``, rotation angle pi, the first nonzero vector component is
        positive).  Shepperd's method: accurate for every angle.

    See Also
    --------
    matrix_from_quaternion, to_rotation

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import quaternion_from_matrix
    >>> quaternion_from_matrix(np.diag([1., -1., -1.]))   # pi about x
    array([1., 0., 0., 0.])
    """
    r = np.asarray(r, dtype=float)
    if r.ndim < 2 or r.shape[-2:] != (3, 3):
        raise ValueError(f"`r` must have shape (..., 3, 3); got r.shape = {r.shape}.")
    return _quat_from_matrix(r)


def matrix_from_quaternion(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices of quaternions ``(x, y, z, w)`` (normalised first).

    Parameters
    ----------
    q : array_like, shape=[..., 4]
        Nonzero scalar-last quaternions; ``q`` and ``-q`` give the same matrix.

    Returns
    -------
    r : ndarray, shape=[..., 3, 3]

    See Also
    --------
    quaternion_from_matrix : The scalar-last unit quaternions of rotation matrices.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import matrix_from_quaternion
    >>> s = np.sqrt(0.5)
    >>> np.round(matrix_from_quaternion([0., 0., s, s]), 12) + 0.0   # 90 deg about z
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    q = np.asarray(q, dtype=float)
    if q.ndim < 1 or q.shape[-1] != 4:
        raise ValueError(f"`q` must have shape (..., 4); got q.shape = {q.shape}.")
    q = q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))
    x, y, z, w = (q[..., i] for i in range(4))
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    return np.stack([
        np.stack([1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)], -1),
        np.stack([2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)], -1),
        np.stack([2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)], -1),
    ], -2)


def from_rotation(rot: Any, *, representation: str = "quaternion") -> NDArray[np.float64]:
    """Points of :class:`Quaternions` (or of ``SO(3)``) from a SciPy ``Rotation``.

    Parameters
    ----------
    rot : scipy.spatial.transform.Rotation
        One rotation or a stack of rotations.
    representation : {"quaternion", "matrix"}
        ``"quaternion"``: scalar-last unit quaternions, shape ``rot.shape + (4,)``,
        for :class:`Quaternions`; ``"matrix"``: rotation matrices, shape
        ``rot.shape + (3, 3)``, for ``SO(3)``.

    Returns
    -------
    ndarray

    See Also
    --------
    to_rotation : A ``Rotation`` from points.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import from_rotation
    >>> from_rotation(Rotation.from_rotvec([0., 0., 0.]))
    array([0., 0., 0., 1.])
    """
    if representation == "quaternion":
        return np.asarray(rot.as_quat(), dtype=float)
    if representation == "matrix":
        return np.asarray(rot.as_matrix(), dtype=float)
    raise ValueError(
        f'`representation` must be "quaternion" or "matrix"; got representation = {representation!r}.'
    )


def to_rotation(x: ArrayLike) -> Any:
    """A SciPy ``Rotation`` from quaternions (``[..., 4]``, scalar-last) or from
    rotation matrices (``[..., 3, 3]``).

    Stacks with more than one batch axis need a SciPy version whose
    ``Rotation`` supports N-d batches (1.17 does).

    Parameters
    ----------
    x : array_like, shape=[..., 4] or [..., 3, 3]
        Unit quaternions (scalar last) or rotation matrices.

    Returns
    -------
    scipy.spatial.transform.Rotation
        The rotations, with the batch shape of `x`.

    See Also
    --------
    from_rotation : Points from a SciPy ``Rotation`` (quaternions or matrices).

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import to_rotation
    >>> float(to_rotation(np.eye(3)).magnitude())
    0.0
    """
    from scipy.spatial.transform import Rotation

    x = np.asarray(x, dtype=float)
    if x.ndim >= 2 and x.shape[-2:] == (3, 3):
        return Rotation.from_matrix(x)
    if x.ndim >= 1 and x.shape[-1] == 4:
        return Rotation.from_quat(x)
    raise ValueError(f"`x` must have shape (..., 4) or (..., 3, 3); got x.shape = {x.shape}.")


def _nearest(p, q):
    """The representative of `q` (``q`` or ``-q``) nearest to `p`: flipped where
    ``<p, q> < 0``, kept at ``<p, q> = 0`` (the cut locus)."""
    s = np.sum(p * q, axis=-1, keepdims=True)
    return np.where(s < 0, -q, q)


class Quaternions(Manifold):
    r"""Rotations of R^3 as unit quaternions ``(x, y, z, w)``, ``q ~ -q``.

    Points are ``(4,)`` unit vectors in SciPy's scalar-last convention; ``q``
    and ``-q`` are the same rotation.  The metric is that of the unit sphere
    :math:`S^3` (tangent vectors at ``p`` are 4-vectors orthogonal to ``p``), so
    the manifold is the real projective space :math:`\mathbb{RP}^3 = S^3/\pm 1`:
    the distance is half the angle of the relative rotation
    :math:`R_1^{-1} R_2` (and ``1 / (2 sqrt(2))`` times SO(3)'s Frobenius
    distance).

    Notes
    -----
    * ``log_p(q)`` first replaces `q` by its representative nearest `p`
      (``-q`` where ``<p, q> < 0``) and then applies :class:`Sphere` (n = 3):
      ``log(p, q) == log(p, -q)``; ``dist`` likewise uses
      ``2 atan2(|q - p|, |q + p|)`` after the flip.
    * ``exp`` is the sphere exponential; it returns the representative reached
      by the geodesic (no sign normalisation), so that curves are continuous.
      The fitting functions first make the data continuous in sign
      (:meth:`sign_continuous`): fitted curves never jump ``q -> -q``.
    * The injectivity radius is pi/2 (rotation angle pi).  At the cut locus,
      ``<p, q> = 0`` exactly, both representatives are equally near; `q` is kept
      as given, and the log is the sphere log towards it.
    * ``log(p, p)`` is exactly zero; so is ``log(p, -p)``.

    See Also
    --------
    quaternion_from_matrix, matrix_from_quaternion, from_rotation, to_rotation

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import Quaternions
    >>> M = Quaternions()
    >>> p = np.array([0., 0., 0., 1.])                        # identity
    >>> q = np.array([0., 0., np.sin(0.5), np.cos(0.5)])      # 1 rad about z
    >>> bool(np.isclose(M.dist(p, q), 0.5)), bool(np.isclose(M.dist(p, -q), 0.5))
    (True, True)
    >>> np.allclose(M.log(p, q), M.log(p, -q))
    True
    """

    _sphere = Sphere(3)
    rotation_kind = "quat"
    kernel_kind = "quat"

    def __init__(self) -> None:
        self.point_shape = (4,)

    def __repr__(self):
        return "Quaternions()"

    @property
    def dim(self):
        return 3

    def jacobi(self):
        return QuaternionJacobi(self)

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, v) == "quat":
            return _kernels.manifold_op("quat", "exp", p, v)
        return self._sphere.exp(p, v)

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "quat":
            return _kernels.manifold_op("quat", "log", p, q)
        p = np.asarray(p, dtype=float)
        q = _nearest(p, np.asarray(q, dtype=float))
        return self._sphere.log(p, q)

    def transport(self, p: ArrayLike, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        r"""Parallel transport of `v` from :math:`T_p` to :math:`T_q` along the
        minimizing geodesic: the sphere's transport towards the representative
        :math:`\pm q` nearest to `p`, negated where that is :math:`-q` (the
        antipodal map, an isometry, has differential :math:`-1`)."""
        if _kernels.kind_for(self, p, q, v) == "quat":
            return _kernels.manifold_transport("quat", p, q, v)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        sgn = np.where(np.sum(p * q, axis=-1, keepdims=True) < 0, -1.0, 1.0)
        return sgn * self._sphere.transport(p, sgn * q, v)

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        return self._sphere.inner(p, u, v)

    def tangent_basis(self, p: ArrayLike, d: int | None = None) -> NDArray[np.float64]:
        r"""The sphere's closed form (Householder frames of :math:`p^\perp`)."""
        return self._sphere.tangent_basis(p)

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "quat":
            return _kernels.manifold_op("quat", "dist", p, q)
        p = np.asarray(p, dtype=float)
        return self._sphere.dist(p, _nearest(p, np.asarray(q, dtype=float)))

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is a finite unit 4-vector to within `atol`."""
        p = _require_point_shape(p, self.point_shape)
        finite, p = _finite_or_zero(p, 1)
        return finite & self._sphere.check_point(p, atol)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Normalise `x` (the sign is kept)."""
        return self._sphere.projection(x)

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Uniform on S^3, i.e. Haar-uniform rotations."""
        return self._sphere.random_point(rng, size)

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        return self._sphere.random_tangent(p, rng, scale)

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        return np.full(p.shape[:-1], 0.5 * np.pi)

    @staticmethod
    def sign_continuous(y: ArrayLike) -> NDArray[np.float64]:
        """Representatives of `y` (shape ``(n, ..., 4)``) each nearest the previous
        one along axis 0: ``y[i]`` is replaced by ``-y[i]`` where the running
        choice makes ``<y[i-1], y[i]> < 0``.  The same rotations; the fitting
        functions apply it to the data so that fitted curves are continuous in
        sign (no jump ``q -> -q`` at a knot).

        Parameters
        ----------
        y : array_like, shape (n, ..., 4)
            Unit quaternions, a sequence along axis 0.

        Returns
        -------
        ndarray, shape (n, ..., 4)
            ``y`` with signs flipped so that consecutive entries have
            ``<y[i-1], y[i]> >= 0`` (a copy; `y` itself when ``n < 2``).

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import Quaternions
        >>> q = np.array([[0., 0., 0., 1.], [0., 0., -0.1, -0.995], [0., 0., 0.2, 0.98]])
        >>> Quaternions.sign_continuous(q)[:, 3]
        array([1.   , 0.995, 0.98 ])
        """
        y = np.asarray(y, dtype=float)
        if len(y) < 2:
            return y
        dots = np.sum(y[1:] * y[:-1], axis=-1)
        flips = np.cumprod(np.where(dots < 0, -1.0, 1.0), axis=0)
        out = y.copy()
        out[1:] *= flips[..., None]
        return out


class QuaternionJacobi(SphereJacobi):
    """The sphere's differentials with the nearest representative of ``q``."""

    def log_jvp(self, p, q, dp, dq):
        flip = np.where(_dot(p, q) < 0, -1.0, 1.0)
        return super().log_jvp(p, flip * q, dp, None if dq is None else flip * dq)
