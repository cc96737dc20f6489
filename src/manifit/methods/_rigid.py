r"""Rotations and rigid motions along fitted curves: angular rates, ``Rotation``
objects, translations, and the ``(rotation, translation)`` data of SE(3).

The curves of :mod:`manifit` give points and tangent vectors in ambient
coordinates (``curve(s, nu=1)`` on ``SO(3)`` is the 3 x 3 matrix
:math:`\dot R`).  The functions here turn them into the quantities of
mechanics, in rad/s and rad/s^2, for curves on ``SO(3)``, ``Quaternions()`` and
``SE3()``:

* body angular velocity :math:`\omega_b = (R^T \dot R)^\vee`, space angular
  velocity :math:`\omega_s = R\,\omega_b = (\dot R R^T)^\vee`;
* angular accelerations :math:`\dot\omega_b` and
  :math:`\dot\omega_s = R\,\dot\omega_b` (the term :math:`\dot R\,\omega_b =
  R(\omega_b \times \omega_b)` vanishes).

The body frame is the one of :class:`scipy.spatial.transform.RotationSpline`
(``spline(s, 1)`` and ``spline(s, 2)``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["angular_velocity", "angular_acceleration", "rotation", "translation"]

_FRAMES = ("body", "space")


def _rotation_kind(M):
    """``"so3"``, ``"quat"`` or ``"se3"`` for the manifolds whose points are
    rotations or rigid motions (``M.rotation_kind``), else None."""
    return M.rotation_kind


def _require_kind(curve, what):
    if not isinstance(curve, RigidMotionMixin):
        raise TypeError(f"`curve` must be a manifit curve; got {type(curve).__name__}.")
    kind = _rotation_kind(curve.manifold)
    if kind is None:
        raise TypeError(f"`curve` must lie on SO(3), Quaternions() or SE3() for {what}; "
                        f"got a curve on {curve.manifold!r}.")
    return kind


def _check_frame(frame):
    if not isinstance(frame, str) or frame not in _FRAMES:
        raise ValueError(f'`frame` must be "body" or "space"; got frame = {frame!r}.')
    return frame


def _vee(a):
    """Axial vectors of (nearly) skew 3 x 3 matrices (their skew part)."""
    return 0.5 * np.stack([a[..., 2, 1] - a[..., 1, 2], a[..., 0, 2] - a[..., 2, 0],
                           a[..., 1, 0] - a[..., 0, 1]], axis=-1)


def _quat_body(q, u):
    r"""``2 vec(q^* \otimes u)`` for quaternions ``(x, y, z, w)``: the body rate of
    ``q`` with velocity ``u`` (Hamilton product, SciPy's convention)."""
    v, w = q[..., :3], q[..., 3:]
    uv, uw = u[..., :3], u[..., 3:]
    return 2.0 * (w * uv - uw * v - np.cross(v, uv))


def _body_vector(kind, p, u):
    """The body-frame axial vector of a tangent vector `u` at `p` (R^T U on SO(3))."""
    if kind == "quat":
        return _quat_body(p, u)
    if kind == "se3":
        p, u = p[..., :3, :3], u[..., :3, :3]
    return _vee(np.swapaxes(p, -1, -2) @ u)


def _from_body(kind, p, x):
    r"""The tangent vector at `p` of the body angular velocity `x` (..., 3): the
    inverse of :func:`_body_vector`, ``R hat(x)`` on SO(3) and
    ``q \otimes (x, 0) / 2`` on quaternions ``(x, y, z, w)``."""
    x = np.asarray(x, dtype=float)
    if kind == "quat":
        v, w = p[..., :3], p[..., 3:]
        return 0.5 * np.concatenate([w * x + np.cross(v, x), -np.sum(v * x, axis=-1,
                                                                     keepdims=True)], axis=-1)
    zero = np.zeros(x.shape[:-1])
    hat = np.stack([np.stack([zero, -x[..., 2], x[..., 1]], -1),
                    np.stack([x[..., 2], zero, -x[..., 0]], -1),
                    np.stack([-x[..., 1], x[..., 0], zero], -1)], -2)
    return p @ hat


def _to_space(kind, p, x):
    """``R x`` for body vectors `x` at points `p`."""
    if kind == "quat":
        from ..manifolds import matrix_from_quaternion

        r = matrix_from_quaternion(p)
    else:
        r = p[..., :3, :3]
    return np.einsum("...ij,...j->...i", r, x)


def _compiled_rates(curve, s, frame, extrapolate):
    """The angular velocities from one compiled pass (the times located, the
    exact velocity jets of the curve's family turned into rates, nothing else
    stored), or None where there is no such kernel (then ``curve(s, 1)``)."""
    if extrapolate is None and curve.bc_type[0] == "periodic":
        extrapolate = "periodic"
    if isinstance(extrapolate, str) and extrapolate == "periodic":
        s, extrapolate = curve._wrap(s), False
    if not (extrapolate is None or isinstance(extrapolate, (bool, np.bool_))) \
            or 0 in curve.batch_shape:
        return None       # "geodesic", a bad value (raised below), an empty batch
    return curve._fused(s, bool(extrapolate), frame)


def _rate(curve, s, nu, frame, extrapolate, what):
    kind = _require_kind(curve, what)
    frame = _check_frame(frame)
    from ..kernels import LAZY_EVAL_MAX, small_on_numpy, work_size

    # a small evaluation before the kernels are loaded: the NumPy path
    size = work_size(s) * max(1, int(np.prod(curve.batch_shape))) * 9 * (1 + nu)
    with small_on_numpy(size, LAZY_EVAL_MAX):
        return _rate_values(curve, s, nu, frame, extrapolate, kind)


def _rate_values(curve, s, nu, frame, extrapolate, kind):
    if nu == 1 and kind != "se3":
        out = _compiled_rates(curve, s, frame, extrapolate)
        if out is not None:
            return out
    p = curve(s, 0, extrapolate)
    x = _body_vector(kind, p, curve(s, nu, extrapolate))
    return x if frame == "body" else _to_space(kind, p, x)


def angular_velocity(curve: Any, s: ArrayLike, frame: str = "body",
                     extrapolate: bool | None = None) -> NDArray[np.float64]:
    r"""Angular velocity of a curve of rotations or rigid motions, in rad/s.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SO(3)``, ``Quaternions()`` or ``SE3()`` (the rotation block).
    s : array_like
        Evaluation times (seconds, or ``datetime64`` for a curve fitted to
        ``datetime64`` times).
    frame : {"body", "space"}, optional
        ``"body"`` (default): :math:`\omega_b = (R^T \dot R)^\vee`, the rate in
        the rotating frame, as ``RotationSpline(t, r)(s, 1)`` gives it;
        ``"space"``: :math:`\omega_s = R\,\omega_b = (\dot R R^T)^\vee`.
    extrapolate : bool, optional
        As for ``curve(s, extrapolate=...)``.

    Returns
    -------
    ndarray, shape ``s.shape + curve.batch_shape + (3,)``
        The angular velocity; its norm is the rate of the rotation angle (the
        geodesic angle of SO(3), not the Frobenius length of ``curve(s, 1)``).

    See Also
    --------
    angular_acceleration, rotation

    Notes
    -----
    On ``Quaternions()`` (scalar-last unit quaternions, SciPy's Hamilton
    convention) :math:`\omega_b = 2\,\mathrm{vec}(q^* \otimes \dot q)`, which
    holds for both signs of ``q``.  On ``SO(3)`` and ``Quaternions()`` with the
    compiled kernels on, the rates of every method with a kernel come from one
    compiled pass over the times (no 3 x 3 velocity matrix is formed; the same
    values as the NumPy path to about 1e-15 relative); otherwise from ``curve(s, nu=1)`` (exact up to rounding
    where the manifold has closed-form differentials, else central differences
    in normal coordinates with a relative error of about 1e-11, see
    :class:`ManifoldCurve`).  Data that are all one rotation give rates of
    exactly zero.

    Examples
    --------
    A rotation about z at 0.5 rad/s:

    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import SO
    >>> t = np.arange(4.0)
    >>> r = Rotation.from_rotvec(np.outer(0.5 * t, [0, 0, 1]))
    >>> curve = manifit.make_interp_spline(SO(3), t, r)
    >>> np.round(manifit.angular_velocity(curve, 1.5), 9) + 0.0
    array([0. , 0. , 0.5])
    """
    return _rate(curve, s, 1, frame, extrapolate, "an angular velocity")


def angular_acceleration(curve: Any, s: ArrayLike, frame: str = "body",
                         extrapolate: bool | None = None) -> NDArray[np.float64]:
    r"""Angular acceleration of a curve of rotations or rigid motions, in rad/s^2.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SO(3)``, ``Quaternions()`` or ``SE3()`` (the rotation block).
    s : array_like
        Evaluation times.
    frame : {"body", "space"}, optional
        ``"body"`` (default): :math:`\dot\omega_b`, as
        ``RotationSpline(t, r)(s, 2)`` gives it; ``"space"``:
        :math:`\dot\omega_s = R\,\dot\omega_b` (the term
        :math:`\dot R\,\omega_b = R(\omega_b \times \omega_b)` vanishes).
    extrapolate : bool, optional
        As for ``curve(s, extrapolate=...)``.

    Returns
    -------
    ndarray, shape ``s.shape + curve.batch_shape + (3,)``

    See Also
    --------
    angular_velocity

    Notes
    -----
    The covariant acceleration ``curve(s, nu=2)`` gives it directly: on SO(3)
    with its bi-invariant metric, :math:`D_t(R\,\hat\omega_b) = R\,\hat{\dot\omega}_b`
    (the connection term :math:`\tfrac12 [\hat\omega_b, \hat\omega_b]` is zero);
    on the unit quaternions, the tangential part of :math:`\ddot q` is
    :math:`\tfrac12\, q \otimes \dot\omega_b` (the normal part is
    :math:`-\tfrac14 |\omega|^2 q`).  ``curve(s, nu=2)`` has a relative error of
    about 1e-8, and so has the result.

    Examples
    --------
    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import Quaternions
    >>> t = np.array([0.0, 1.0, 2.0, 3.0])
    >>> angle = np.array([0.0, 0.2, 0.7, 1.2])
    >>> r = Rotation.from_rotvec(np.outer(angle, [1, 0, 0]))
    >>> curve = manifit.make_interp_spline(Quaternions(), t, r)
    >>> s = [0.5, 1.0, 2.5]
    >>> acc = manifit.angular_acceleration(curve, s)

    About a fixed axis, the curve is the natural cubic spline of the angle:

    >>> from scipy.interpolate import CubicSpline
    >>> bool(np.allclose(acc, np.outer(CubicSpline(t, angle, bc_type="natural")(s, 2),
    ...                                [1, 0, 0]), atol=1e-7))
    True
    """
    return _rate(curve, s, 2, frame, extrapolate, "an angular acceleration")


def rotation(curve: Any, s: ArrayLike, extrapolate: bool | None = None) -> Any:
    """The rotations of a curve as a :class:`scipy.spatial.transform.Rotation`.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SO(3)``, ``Quaternions()`` or ``SE3()`` (the rotation block).
    s : array_like
        Evaluation times.
    extrapolate : bool, optional
        As for ``curve(s, extrapolate=...)``.

    Returns
    -------
    scipy.spatial.transform.Rotation
        Of shape ``s.shape + curve.batch_shape`` (more than one axis needs a
        SciPy whose ``Rotation`` has N-d batches, 1.17 and later).

    Examples
    --------
    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import SO
    >>> r = Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.4], [0, 0, 0.8]])
    >>> curve = manifit.make_interp_spline(SO(3), [0.0, 1.0, 2.0], r)
    >>> round(float(manifit.rotation(curve, 0.5).magnitude()), 9)
    0.2
    """
    from scipy.spatial.transform import Rotation

    kind = _require_kind(curve, "a rotation")
    p = curve(s, 0, extrapolate)
    if kind == "quat":
        return Rotation.from_quat(p)
    return Rotation.from_matrix(p[..., :3, :3])


def translation(curve: Any, s: ArrayLike, nu: int = 0,
                extrapolate: bool | None = None) -> NDArray[np.float64]:
    """The translation of a curve on ``SE3()``, or its derivatives.

    Parameters
    ----------
    curve : ManifoldCurve
        A curve on ``SE3()``.
    s : array_like
        Evaluation times.
    nu : {0, 1, 2}, optional
        0: the position; 1: its velocity; 2: its acceleration (the translation
        part of the product metric of ``SE3()`` is Euclidean, so these are the
        plain time derivatives).
    extrapolate : bool, optional
        As for ``curve(s, extrapolate=...)``.

    Returns
    -------
    ndarray, shape ``s.shape + curve.batch_shape + (3,)``

    Examples
    --------
    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import SE3
    >>> t = np.arange(4.0)
    >>> p = np.outer(t, [0.5, 1.0, 0.0])
    >>> curve = manifit.make_interp_spline(SE3(), t, (Rotation.identity(4), p))
    >>> np.round(manifit.translation(curve, [0.5, 2.5]), 12) + 0.0
    array([[0.25, 0.5 , 0.  ],
           [1.25, 2.5 , 0.  ]])
    >>> np.round(manifit.translation(curve, 1.0, nu=1), 9) + 0.0
    array([0.5, 1. , 0. ])
    """
    if _require_kind(curve, "a translation") != "se3":
        raise TypeError(f"`curve` must lie on SE3() for a translation; got a curve on "
                        f"{curve.manifold!r}.")
    return curve(s, nu, extrapolate)[..., :3, 3]


# ------------------------------------------------------------------ SE(3) data


class RigidMotionMixin:
    """Rates and conversions of curves on SO(3), ``Quaternions()`` and ``SE3()``;
    a base of :class:`~manifit.ManifoldCurve` (the methods raise ``TypeError`` on
    other manifolds)."""

    def angular_velocity(self, s: ArrayLike, frame: str = "body",
                         extrapolate: bool | None = None) -> NDArray[np.float64]:
        """Angular velocity in rad/s on SO(3), Quaternions() or SE3(); see
        :func:`manifit.angular_velocity`.

        Parameters
        ----------
        s : array_like
            Evaluation times.
        frame : {"body", "space"}, optional
            Coordinates of the result.
        extrapolate : bool, optional
            Evaluate outside the data times (see ``ManifoldCurve.__call__``).

        Returns
        -------
        ndarray, shape ``s.shape + batch_shape + (3,)``

        Examples
        --------
        >>> import numpy as np
        >>> import manifit
        >>> from manifit.manifolds import SO
        >>> from scipy.spatial.transform import Rotation
        >>> t = np.arange(4.0)
        >>> y = Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 0.5])).as_matrix()   # 0.5 rad/s about z
        >>> curve = manifit.make_interp_spline(SO(3), t, y)
        >>> curve.angular_velocity([0.5, 1.5]).round(6)
        array([[0. , 0. , 0.5],
               [0. , 0. , 0.5]])
        """
        return angular_velocity(self, s, frame, extrapolate)

    def angular_acceleration(self, s: ArrayLike, frame: str = "body",
                             extrapolate: bool | None = None) -> NDArray[np.float64]:
        """Angular acceleration in rad/s^2 on SO(3), Quaternions() or SE3(); see
        :func:`manifit.angular_acceleration`.

        Parameters
        ----------
        s : array_like
            Evaluation times.
        frame : {"body", "space"}, optional
            Coordinates of the result.
        extrapolate : bool, optional
            Evaluate outside the data times (see ``ManifoldCurve.__call__``).

        Returns
        -------
        ndarray, shape ``s.shape + batch_shape + (3,)``

        Examples
        --------
        >>> import numpy as np
        >>> import manifit
        >>> from manifit.manifolds import SO
        >>> from scipy.spatial.transform import Rotation
        >>> t = np.arange(4.0)
        >>> y = Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 0.5])).as_matrix()   # 0.5 rad/s about z
        >>> curve = manifit.make_interp_spline(SO(3), t, y)
        >>> bool(np.allclose(curve.angular_acceleration([0.5, 1.5]), 0.0, atol=1e-9))
        True
        """
        return angular_acceleration(self, s, frame, extrapolate)

    def rotation(self, s: ArrayLike, extrapolate: bool | None = None) -> Any:
        """A scipy ``Rotation`` on SO(3), Quaternions() or SE3(); see :func:`manifit.rotation`.

        Parameters
        ----------
        s : array_like
            Evaluation times.
        extrapolate : bool, optional
            Evaluate outside the data times (see ``ManifoldCurve.__call__``).

        Returns
        -------
        scipy.spatial.transform.Rotation

        Examples
        --------
        >>> import numpy as np
        >>> import manifit
        >>> from manifit.manifolds import SO
        >>> from scipy.spatial.transform import Rotation
        >>> t = np.arange(4.0)
        >>> y = Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 0.5])).as_matrix()   # 0.5 rad/s about z
        >>> curve = manifit.make_interp_spline(SO(3), t, y)
        >>> curve.rotation([1.0]).as_rotvec().round(6)
        array([[0. , 0. , 0.5]])
        """
        return rotation(self, s, extrapolate)

    def translation(self, s: ArrayLike, nu: int = 0,
                    extrapolate: bool | None = None) -> NDArray[np.float64]:
        """Translations (or their derivatives) on SE3(); see :func:`manifit.translation`.

        Parameters
        ----------
        s : array_like
            Evaluation times.
        nu : {0, 1, 2}, optional
            Derivative order.
        extrapolate : bool, optional
            Evaluate outside the data times (see ``ManifoldCurve.__call__``).

        Returns
        -------
        ndarray, shape ``s.shape + batch_shape + (3,)``

        Examples
        --------
        >>> import numpy as np
        >>> import manifit
        >>> from manifit.manifolds import SE3
        >>> t = np.arange(4.0)
        >>> y = SE3.from_rotation_translation(np.broadcast_to(np.eye(3), (4, 3, 3)),
        ...                                   np.outer(t, [1.0, 0.0, 0.0]))
        >>> curve = manifit.make_interp_spline(SE3(), t, y)
        >>> curve.translation([1.5], nu=1).round(6)
        array([[1., 0., 0.]])
        """
        return translation(self, s, nu, extrapolate)
