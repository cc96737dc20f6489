r"""SO(3) in closed form: the maps of rotation vectors and matrices, the
differentials of exp and log (:class:`SO3Jacobi`) and the Jacobi fields of
geodesic regression (:class:`SO3Model`), for :class:`~manifit.manifolds.SO`
with n = 3 and :class:`~manifit.manifolds.SE3` (its rotation block).

With the Frobenius metric, ``exp_X(X hat(w)) = X Exp(w)``, so that the Frobenius
norm is sqrt(2) times the angle while the maps themselves carry no factor; the
differentials are body perturbations and the right/left Jacobians,
``d Log(R)[R hat(b)] = J_r^{-1} b``, ``d Exp(w)[dw] = Exp(w) hat(J_r(w) dw)``
(T. D. Barfoot, "State estimation for robotics" (2017), Section 7.1).
"""

from __future__ import annotations

import sys

import numpy as np

from ._jacobi import Jacobi, _series

__all__: list[str] = []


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
    as the NumPy one for large batches) where scipy.spatial is imported already, by
    :func:`_rodrigues` otherwise (importing scipy.spatial costs about 0.5 s, more than
    a small fit); elementwise, so a batch gives bit for bit the values of its members
    computed one by one."""
    w = np.asarray(w, dtype=float)
    module = sys.modules.get("scipy.spatial.transform")
    if module is None:
        return _rodrigues(w)
    return module.Rotation.from_rotvec(w.reshape(-1, 3)).as_matrix().reshape(
        w.shape[:-1] + (3, 3))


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

    from ..kernels import writable

    flat = writable(p).reshape(-1, 9)
    out = np.empty(len(flat), dtype=bool)
    _points.so3_check(flat, float(atol), out)
    return out.reshape(p.shape[:-2])[()]


# ------------------------------------------------------------------ differentials
def _axial(a):
    """Rotation vectors of the skew part of 3 x 3 matrices."""
    return 0.5 * np.stack([a[..., 2, 1] - a[..., 1, 2], a[..., 0, 2] - a[..., 2, 0],
                           a[..., 1, 0] - a[..., 0, 1]], axis=-1)


def _angle(w):
    return np.sqrt(np.sum(w * w, axis=-1))[..., None]


def _jr(w, dw):
    r"""``J_r(w) dw = dw - (1 - cos th)/th^2 w x dw + (th - sin th)/th^3 w x (w x dw)``."""
    th = _angle(w)
    a = 0.5 * np.sinc(th / (2 * np.pi)) ** 2
    b = _series(th, lambda x: (x - np.sin(x)) / x ** 3, (1 / 6, -1 / 120, 1 / 5040))
    wx = np.cross(w, dw)
    return dw - a * wx + b * np.cross(w, wx)


def _jr_inv(w, b):
    r"""``J_r(w)^{-1} b = b + w x b / 2 + (1/th^2 - (1 + cos th)/(2 th sin th)) w x (w x b)``."""
    th = _angle(w)
    beta = _series(th, lambda x: 1 / x ** 2 - (1 + np.cos(x)) / (2 * x * np.sin(x)),
                   (1 / 12, 1 / 720, 1 / 30240))
    wb = np.cross(w, b)
    return b + 0.5 * wb + beta * np.cross(w, wb)


def _body(p, dp):
    return None if dp is None else _axial(np.swapaxes(p, -1, -2) @ dp)


def _skew3(a):
    return 0.5 * (a - np.swapaxes(a, -1, -2))


class SO3Jacobi(Jacobi):
    """Differentials of exp and log on SO(3) (body perturbations, the right and
    left Jacobians)."""

    def acceleration(self, p, v, a):
        """The tangent part ``p skew(p^T a)`` (the bi-invariant metric is the ambient one)."""
        return p @ _skew3(np.swapaxes(p, -1, -2) @ a)

    def exp_jvp(self, p, v, dp, dv):
        w = _axial(np.swapaxes(p, -1, -2) @ v)
        R = _rodrigues(w)
        q = p @ R
        b = 0.0
        if dp is not None:
            a = _body(p, dp)
            b = b + (a[..., None, :] @ R)[..., 0, :]                   # R^T a
        m = 0.0
        if dp is not None:
            m = m + np.swapaxes(dp, -1, -2) @ v
        if dv is not None:
            m = m + np.swapaxes(p, -1, -2) @ dv
        if dp is not None or dv is not None:
            b = b + _jr(w, _axial(m))
        else:
            b = np.zeros_like(w)
        return q, q @ _hat3(b)

    def log_jvp(self, p, q, dp, dq):
        z = _rotvec_from_matrix(np.swapaxes(p, -1, -2) @ q)
        v = p @ _hat3(z)
        a, b = _body(p, dp), _body(q, dq)
        dz = 0.0
        if b is not None:
            dz = dz + _jr_inv(z, b)
        if a is not None:
            dz = dz - _jr_inv(-z, a)                                   # J_l^{-1}(z) a
        dz = dz + np.zeros_like(z)
        dv = p @ _hat3(dz)
        if a is not None:
            dv = dv + p @ (_hat3(a) @ _hat3(z))
        return v, dv


# ---------------------------------------------------------- geodesic regression
def _right_jacobian(x):
    r"""Right Jacobian of SO(3), :math:`\sum_k (-\mathrm{ad}_x)^k/(k+1)!`:
    ``I - (1 - cos th)/th^2 [x] + (th - sin th)/th^3 [x]^2`` (series below 1e-3)."""
    th = np.sqrt(np.sum(x * x, axis=-1))[..., None, None]
    X = _hat3(x)
    a = 0.5 * np.sinc(th / (2 * np.pi)) ** 2
    small = th < 1e-3
    ths = np.where(small, 1.0, th)
    b = np.where(small, 1.0 / 6.0 - th * th / 120.0, (ths - np.sin(ths)) / ths ** 3)
    return np.eye(3) - a * X + b * (X @ X)


class SO3Model:
    r"""Geodesic regression on SO(3) with the Frobenius metric (bi-invariant): with
    :math:`\Omega = p^T v`, :math:`\gamma(\tau) = p \exp(\tau\Omega)`, and in the
    body frame at :math:`\gamma(\tau)` the direction :math:`(p\hat a, p\hat b)` maps
    to :math:`R(\tau\omega)^T a + \tau J_r(\tau\omega)(b - \tfrac12 a \times \omega)`,
    where :math:`J_r` is the right Jacobian and the term :math:`-\tfrac12 a\times\omega`
    comes from transporting `v` (:math:`\mathrm{PT}(p\Omega) = p'\,\mathrm{Ad}_{\exp(-A/2)}\Omega`).
    """

    def __init__(self, M):
        self.M = M

    def basis(self, p):
        return self.M.tangent_basis(p)

    def columns(self, p, v, tau, E, gam):
        om = _axial(np.swapaxes(p, -1, -2) @ v)                       # (B, 3)
        a = _axial(np.swapaxes(p, -1, -2)[None] @ E)                  # (d, B, 3)
        x = tau.reshape(-1, 1, 1) * om[None]                          # (n+1, B, 3)
        Rt = np.swapaxes(_rodrigues(x), -1, -2)[:, None]              # (n+1, 1, B, 3, 3)
        Jr = _right_jacobian(x)[:, None]
        s = tau.reshape(-1, 1, 1, 1)
        da = ((Rt @ a[None, ..., None])[..., 0]
              - 0.5 * s * (Jr @ np.cross(a, om[None])[None, ..., None])[..., 0])
        db = s * (Jr @ a[None, ..., None])[..., 0]
        body = np.concatenate([da, db], axis=1)                       # (n+1, 2d, B, 3)
        return gam[:, None] @ _hat3(body)

    def update(self, p, v, xi, eta):
        A = _axial(np.swapaxes(p, -1, -2) @ xi)
        W = np.swapaxes(p, -1, -2) @ (v + eta)
        p1 = p @ _rodrigues(A)
        half = _rodrigues(-0.5 * A)
        return p1, p1 @ (half @ W @ np.swapaxes(half, -1, -2))
