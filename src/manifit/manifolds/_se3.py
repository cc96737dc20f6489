"""Rigid motions SE(3) as 4 x 4 homogeneous matrices, with the product metric of
SO(3) and R^3."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kernels as _kernels
from ._base import Manifold, _size_tuple
from ._linalg import _finite_or_zero, _require_point_shape
from ._jacobi import Jacobi, _or_zero
from ._so import SO
from ._so3 import SO3Jacobi

__all__ = ["SE3"]

_SO3 = SO(3)


def _assemble(r, t):
    """Homogeneous matrices ``[[R, t], [0, 1]]`` from blocks."""
    shape = np.broadcast_shapes(r.shape[:-2], t.shape[:-1])
    out = np.zeros(shape + (4, 4))
    out[..., :3, :3] = r
    out[..., :3, 3] = t
    out[..., 3, 3] = 1.0
    return out


def _tangent(w, u):
    """Ambient tangent ``[[W, u], [0, 0]]`` from blocks."""
    shape = np.broadcast_shapes(w.shape[:-2], u.shape[:-1])
    out = np.zeros(shape + (4, 4))
    out[..., :3, :3] = w
    out[..., :3, 3] = u
    return out


def _float_array(x, name):
    if isinstance(x, (str, bytes)):
        raise TypeError(f"`{name}` must be array_like of real numbers; got {type(x).__name__}.")
    a = np.asarray(x)
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool) \
            or np.iscomplexobj(a):
        raise TypeError(f"`{name}` must be array_like of real numbers; got dtype {a.dtype}.")
    return a.astype(float, copy=False)


class SE3(Manifold):
    r"""Rigid motions of R^3 as homogeneous matrices ``[[R, t], [0, 1]]``.

    Points are ``(4, 4)`` arrays with ``R`` in SO(3) and ``t`` in R^3.  A tangent
    vector is stored as ``[[R Omega, u], [0, 0]]`` (``Omega`` skew, ``u`` in R^3).

    Notes
    -----
    * The metric is the **product metric** of SO(3) with the Frobenius metric of
      :class:`manifit.manifolds.SO` and of the Euclidean R^3, not the
      left-invariant metric of the group SE(3):
      :math:`\langle (W_1, u_1), (W_2, u_2)\rangle = \operatorname{tr}(W_1^T W_2) + u_1 \cdot u_2`,
      i.e. the Frobenius inner product of the 4 x 4 tangent arrays.  Its
      geodesics move the rotation along an SO(3) geodesic and the translation
      along a straight line, independently; ``exp`` and ``log`` act blockwise
      (``SO(3).exp`` on ``R``, ``t + u`` on the translation) and
      ``dist^2 = dist_SO3(R1, R2)^2 + |t2 - t1|^2``.
    * The rotation block uses SO(3)'s Rodrigues formula and quaternion-based
      logarithm, including its cut-locus choice at rotation angle pi.
    * The injectivity radius is that of SO(3), ``sqrt(2) pi``; the cut-locus check
      (:meth:`cut_locus_ratio`) measures the rotation block only.
    * The bottom row of every output is exactly ``(0, 0, 0, 1)`` for points and
      ``0`` for tangent vectors; ``log(P, P)`` is exactly zero.

    Examples
    --------
    >>> import numpy as np
    >>> from manifit.manifolds import SE3
    >>> M = SE3()
    >>> P = np.eye(4)
    >>> Q = np.eye(4); Q[:3, 3] = [3., 0., 4.]     # a pure translation
    >>> M.dist(P, Q)
    np.float64(5.0)
    >>> np.allclose(M.exp(P, M.log(P, Q)), Q)
    True
    """

    rotation_kind = "se3"
    kernel_kind = "se3"

    def __init__(self) -> None:
        self.point_shape = (4, 4)

    def __repr__(self):
        return "SE3()"

    @property
    def dim(self):
        return 6

    def jacobi(self):
        return SE3Jacobi(self)

    @property
    def factors(self) -> tuple[Manifold, Manifold]:
        """``(SO(3), Euclidean(3))``: the product metric's factors (rotation, translation)."""
        from ._euclidean import Euclidean

        return (_SO3, Euclidean(3))

    def split(self, x: ArrayLike) -> list[NDArray[np.float64]]:
        """The rotation blocks ``(..., 3, 3)`` and translations ``(..., 3)`` of
        poses or tangent vectors `x` (the parts on :attr:`factors`).

        Parameters
        ----------
        x : array_like, shape=[..., 4, 4]

        Returns
        -------
        list of ndarray

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SE3
        >>> r, p = SE3().split(np.eye(4))
        >>> r.shape, p
        ((3, 3), array([0., 0., 0.]))
        """
        x = np.asarray(x, dtype=float)
        return [np.array(x[..., :3, :3]), np.array(x[..., :3, 3])]

    def join(self, parts: Any, tangent: bool = False) -> NDArray[np.float64]:
        """Poses ``[[R, p], [0, 1]]`` from ``(R, p)`` (or tangent vectors ``[[W, u],
        [0, 0]]`` with `tangent`), batch axes broadcast: the inverse of :meth:`split`.

        Parameters
        ----------
        parts : (array_like, array_like)
            Rotation blocks ``(..., 3, 3)`` and translations ``(..., 3)``.
        tangent : bool, optional
            Whether the parts are the blocks of tangent vectors.

        Returns
        -------
        ndarray, shape=[..., 4, 4]

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SE3
        >>> SE3().join([np.eye(3), [1.0, 2.0, 3.0]])[:, 3]
        array([1., 2., 3., 1.])
        """
        r, p = (np.asarray(a, dtype=float) for a in parts)
        return _tangent(r, p) if tangent else _assemble(r, p)

    def exp(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, v) == "se3":
            return _kernels.manifold_op("se3", "exp", p, v)
        p = np.asarray(p, dtype=float)
        v = np.asarray(v, dtype=float)
        r = _SO3.exp(p[..., :3, :3], v[..., :3, :3])
        return _assemble(r, p[..., :3, 3] + v[..., :3, 3])

    def log(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "se3":
            return _kernels.manifold_op("se3", "log", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        w = _SO3.log(p[..., :3, :3], q[..., :3, :3])
        v = _tangent(w, q[..., :3, 3] - p[..., :3, 3])
        return np.where(np.all(p == q, axis=(-2, -1))[..., None, None], 0.0, v)

    def transport(self, p: ArrayLike, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        r"""Parallel transport of `v` from :math:`T_p` to :math:`T_q` along the
        minimizing geodesic: ``SO(3).transport`` of the rotation block, the
        translation block kept (the metric is the product one)."""
        if _kernels.kind_for(self, p, q, v) == "se3":
            return _kernels.manifold_transport("se3", p, q, v)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        w = _SO3.transport(p[..., :3, :3], q[..., :3, :3], v[..., :3, :3])
        return _tangent(w, v[..., :3, 3])

    def inner(self, p: ArrayLike, u: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        u = np.asarray(u, dtype=float)[..., :3, :]
        v = np.asarray(v, dtype=float)[..., :3, :]
        return np.sum(u * v, axis=(-2, -1))

    def dist(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
        if _kernels.kind_for(self, p, q) == "se3":
            return _kernels.manifold_op("se3", "dist", p, q)
        p = np.asarray(p, dtype=float)
        q = np.asarray(q, dtype=float)
        dr = _SO3.dist(p[..., :3, :3], q[..., :3, :3])
        dt = q[..., :3, 3] - p[..., :3, 3]
        d = np.sqrt(dr * dr + np.sum(dt * dt, axis=-1))
        return np.where(np.all(p == q, axis=(-2, -1)), 0.0, d)[()]

    def check_point(self, p: ArrayLike, atol: float = 1e-8) -> NDArray[np.bool_]:
        """True where `p` is finite, its rotation block is in SO(3) to within
        `atol` and its bottom row is ``(0, 0, 0, 1)`` to within `atol`."""
        p = _require_point_shape(p, self.point_shape)
        finite, p = _finite_or_zero(p, 2)
        row = np.max(np.abs(p[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])), axis=-1)
        return finite & _SO3.check_point(p[..., :3, :3], atol) & (row <= atol)

    def projection(self, x: ArrayLike) -> NDArray[np.float64]:
        """Nearest rotation for the rotation block (SO(3) projection), the
        translation kept, the bottom row reset to ``(0, 0, 0, 1)``."""
        x = np.asarray(x, dtype=float)
        return _assemble(_SO3.projection(x[..., :3, :3]), x[..., :3, 3])

    def random_point(self, rng: int | np.random.Generator | None = None,
                     size: int | tuple[int, ...] | None = ()) -> NDArray[np.float64]:
        """Haar-uniform rotation and standard Gaussian translation."""
        rng = np.random.default_rng(rng)
        size = _size_tuple(size)
        r = _SO3.random_point(rng, size)
        return _assemble(r, rng.standard_normal(size + (3,)))

    def random_tangent(self, p: ArrayLike, rng: int | np.random.Generator | None = None,
                       scale: float = 1.0) -> NDArray[np.float64]:
        rng = np.random.default_rng(rng)
        p = np.asarray(p, dtype=float)
        w = _SO3.random_tangent(p[..., :3, :3], rng, scale)
        return _tangent(w, scale * rng.standard_normal(p.shape[:-2] + (3,)))

    def injectivity_radius(self, p: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p, dtype=float)
        return np.full(p.shape[:-2], np.sqrt(2.0) * np.pi)

    def cut_locus_ratio(self, p: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
        """``|Omega|_F / (sqrt(2) pi)``: only the rotation block of a tangent vector
        can reach the cut locus (the translation is Euclidean)."""
        v = np.asarray(v, dtype=float)
        return np.sqrt(np.sum(v[..., :3, :3] ** 2, axis=(-2, -1))) / (np.sqrt(2.0) * np.pi)

    def compact_parts(self, p: ArrayLike) -> list[tuple[Manifold, NDArray[np.float64]]]:
        """``[(SO(3), R)]``: only the rotation block can reach a cut locus."""
        p = np.asarray(p, dtype=float)
        return [(_SO3, np.ascontiguousarray(p[..., :3, :3]))]

    # ------------------------------------------------------------ conversions
    @staticmethod
    def from_rotation_translation(r: ArrayLike, p: ArrayLike) -> NDArray[np.float64]:
        """Homogeneous matrices ``[[R, p], [0, 1]]`` from rotations and translations.

        Parameters
        ----------
        r : scipy.spatial.transform.Rotation or array_like, shape=[..., 3, 3]
            Rotations (a ``Rotation`` of any shape, or rotation matrices; matrices
            are taken as given, not orthonormalised).
        p : array_like, shape=[..., 3]
            Translations; the batch shapes of `r` and `p` broadcast.

        Returns
        -------
        ndarray, shape=[..., 4, 4]

        See Also
        --------
        to_rotation_translation : The rotations and translations of poses, as SciPy and arrays.

        Notes
        -----
        The fitting functions accept the pair ``(r, p)`` directly as data on
        ``SE3()``: ``make_smoothing_spline(SE3(), t, (r, p))``.

        Examples
        --------
        >>> import numpy as np
        >>> from scipy.spatial.transform import Rotation
        >>> from manifit.manifolds import SE3
        >>> T = SE3.from_rotation_translation(Rotation.from_rotvec([[0, 0, np.pi / 2]]),
        ...                                   [[1.0, 2.0, 3.0]])
        >>> T.shape
        (1, 4, 4)
        >>> np.round(T[0], 12) + 0.0
        array([[ 0., -1.,  0.,  1.],
               [ 1.,  0.,  0.,  2.],
               [ 0.,  0.,  1.,  3.],
               [ 0.,  0.,  0.,  1.]])
        """
        from scipy.spatial.transform import Rotation

        if isinstance(r, Rotation):
            r = np.asarray(r.as_matrix(), dtype=float)
        else:
            r = _float_array(r, "r")
            if r.ndim < 2 or r.shape[-2:] != (3, 3):
                raise ValueError(f"`r` must be a scipy Rotation or have shape (..., 3, 3); "
                                 f"got r.shape = {r.shape}.")
        p = _float_array(p, "p")
        if p.ndim < 1 or p.shape[-1] != 3:
            raise ValueError(f"`p` must have shape (..., 3); got p.shape = {p.shape}.")
        try:
            np.broadcast_shapes(r.shape[:-2], p.shape[:-1])
        except ValueError:
            raise ValueError(f"`r` and `p` must have broadcastable batch shapes; got "
                             f"r.shape = {r.shape} and p.shape = {p.shape}.") from None
        return _assemble(r, p)

    @staticmethod
    def to_rotation_translation(T: ArrayLike, *,
                                as_rotation: bool = False) -> tuple[Any, NDArray[np.float64]]:
        """Rotations and translations of homogeneous matrices.

        Parameters
        ----------
        T : array_like, shape=[..., 4, 4]
            Points of ``SE3()``.
        as_rotation : bool, optional
            If True, the rotations are returned as a
            :class:`scipy.spatial.transform.Rotation` (of shape ``T.shape[:-2]``)
            instead of matrices; each block must then be a rotation (to within
            1e-6), not orthonormalised silently.

        Returns
        -------
        r : ndarray, shape=[..., 3, 3], or Rotation
        p : ndarray, shape=[..., 3]

        See Also
        --------
        from_rotation_translation : Poses from rotations and translations.

        Examples
        --------
        >>> import numpy as np
        >>> from manifit.manifolds import SE3
        >>> T = np.eye(4); T[:3, 3] = [1.0, 2.0, 3.0]
        >>> r, p = SE3.to_rotation_translation(T, as_rotation=True)
        >>> float(r.magnitude()), p
        (0.0, array([1., 2., 3.]))
        """
        T = _float_array(T, "T")
        if T.ndim < 2 or T.shape[-2:] != (4, 4):
            raise ValueError(f"`T` must have shape (..., 4, 4); got T.shape = {T.shape}.")
        if not isinstance(as_rotation, (bool, np.bool_)):
            raise TypeError(f"`as_rotation` must be a bool; got {type(as_rotation).__name__}.")
        r, p = np.array(T[..., :3, :3]), np.array(T[..., :3, 3])
        if as_rotation:
            from scipy.spatial.transform import Rotation

            ok = np.asarray(_SO3.check_point(r, atol=1e-6))
            if not ok.all():
                i = np.unravel_index(int(np.argmax(~ok.ravel())), ok.shape) if ok.ndim else ()
                at = f"T[{', '.join(map(str, i))}]" if i else "T"
                raise ValueError(f"`T` must hold rotation blocks (R^T R = I, det R = 1 to within "
                                 f"1e-6) to give a Rotation; {at}[:3, :3] is not one (project "
                                 f"it first: SE3().projection(T)).")
            r = Rotation.from_matrix(r)
        return r, p


class SE3Jacobi(Jacobi):
    """SO(3)'s differentials on the rotation block, the identity on the translation."""

    _so3 = SO3Jacobi(SO(3))

    @staticmethod
    def _split(x):
        return (None, None) if x is None else (x[..., :3, :3], x[..., :3, 3])

    @staticmethod
    def _join(r, t):
        out = np.zeros(np.broadcast_shapes(r.shape[:-2], t.shape[:-1]) + (4, 4))
        out[..., :3, :3] = r
        out[..., :3, 3] = t
        return out

    def acceleration(self, p, v, a):
        """SO(3)'s on the rotation block; the translation's ambient derivative."""
        out = np.zeros_like(a)
        out[..., :3, :3] = self._so3.acceleration(p[..., :3, :3], None, a[..., :3, :3])
        out[..., :3, 3] = a[..., :3, 3]
        return out

    def exp_jvp(self, p, v, dp, dv):
        (rp, tp), (rv, _) = self._split(p), self._split(v)
        (dr, dt), (dvr, dvt) = self._split(dp), self._split(dv)
        _, drq = self._so3.exp_jvp(rp, rv, dr, dvr)
        q = self.M.exp(p, v)
        return q, self._join(drq, _or_zero(dt) + _or_zero(dvt) + 0.0 * tp)

    def log_jvp(self, p, q, dp, dq):
        (rp, tp), (rq, _) = self._split(p), self._split(q)
        (dr, dt), (dqr, dqt) = self._split(dp), self._split(dq)
        _, dw = self._so3.log_jvp(rp, rq, dr, dqr)
        return self.M.log(p, q), self._join(dw, _or_zero(dqt) - _or_zero(dt) + 0.0 * tp)
