"""The numbers that the demo and the reproduction both report, defined once."""

from __future__ import annotations

import numpy as np

__all__ = ["max_distance", "path_distance", "max_speed_difference", "plane_claims",
           "rotation_angle", "angular_speed", "blend_halves", "circle_claims", "so3_claims",
           "se3_example", "se3_claims", "sphere_claims", "spd_claims"]


def max_distance(curve, ref, s):
    """``max_s |B(s) - B*(s)|``, the Euclidean norm of the difference at the same
    times (not its largest component)."""
    d = np.asarray(curve(s)) - np.asarray(ref(s))
    return float(np.max(np.sqrt(np.sum(d.reshape(len(s), -1) ** 2, axis=1))))


def path_distance(curve, ref, s, num=20001):
    """Largest distance from a point ``B(s)`` to the path of `ref` (sampled at
    `num` times): how far apart the two paths are, whatever their speeds."""
    from scipy.spatial import cKDTree

    lo, hi = float(np.min(s)), float(np.max(s))
    r = np.asarray(ref(np.linspace(lo, hi, num)))
    return float(np.max(cKDTree(r.reshape(num, -1)).query(
        np.asarray(curve(s)).reshape(len(s), -1))[0]))


def max_speed_difference(curve, ref, s):
    """``max_s | |B'(s)| - |B*'(s)| |``."""
    def speed(c):
        v = np.asarray(c(s, nu=1) if c is curve else c(s, 1))
        return np.sqrt(np.sum(v.reshape(len(s), -1) ** 2, axis=1))

    return float(np.max(np.abs(speed(curve) - speed(ref))))


def plane_claims(seed=0, lam=0.01, methods=("bezier", "bezier-midpoint", "blend", "bl1", "bl2",
                                            "tangent")):
    """The numbers behind the R^2 figure (Section 7.2, Fig. 13), per method:
    ``same_times`` (:func:`max_distance` to SciPy's spline), ``path`` (:func:`path_distance`
    to SciPy's path), ``speed`` (:func:`max_speed_difference`) and ``half_times`` (the
    distance at t = k/2)."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    from .._api import make_smoothing_spline
    from ..manifolds import Euclidean
    from .data import plane_example

    t, y = plane_example(seed)
    ref = scipy_spline(t, y, lam=lam)
    s = np.linspace(t[0], t[-1], 1001)
    half = np.arange(t[0], t[-1] + 1e-9, 0.5)
    out = {}
    for m in methods:
        c = make_smoothing_spline(Euclidean(2), t, y, lam=lam, method=m)
        out[m] = {"same_times": max_distance(c, ref, s), "path": path_distance(c, ref, s),
                  "speed": max_speed_difference(c, ref, s),
                  "half_times": max_distance(c, ref, half)}
    return out


# ------------------------------------------------- the claims of the demo figures
def _fit(M, t, y, lam, method="blend"):
    from .._api import make_smoothing_spline

    return make_smoothing_spline(M, t, y, lam=lam, method=method)


def rotation_angle(p, q):
    """Angle (radians) of the rotation ``p^T q`` between rotation matrices `p` and `q`
    (the rotation blocks of poses), shape ``p.shape[:-2]``.  The geodesic distance
    of ``SO(3)`` is ``sqrt(2)`` times this angle."""
    p, q = np.asarray(p)[..., :3, :3], np.asarray(q)[..., :3, :3]
    c = (np.einsum("...ij,...ij->...", p, q) - 1.0) / 2.0
    return np.arccos(np.clip(c, -1.0, 1.0))


def angular_speed(curve, s):
    """``|omega(s)|`` (radians per unit time) of a curve of rotations or poses:
    ``|dR/dt|_F / sqrt(2)``."""
    dR = np.asarray(curve(s, nu=1))[..., :3, :3]
    return np.sqrt(0.5 * np.sum(dR ** 2, axis=(-1, -2)))


def blend_halves(curve, s):
    """The two curves L(s), R(s) whose geodesic average is the blended spline (Fig. 11b)."""
    from ._core import _bezier_tangent

    M = curve.manifold
    _, k, tau = curve._locate(s, False)
    L = M.exp(curve._d[k], _bezier_tangent(curve._left, k, tau))
    R = M.exp(curve._d[k + 1], _bezier_tangent(curve._right, k, tau))
    return L, R


def circle_claims(lam=1e-8, methods=("bezier", "bezier-midpoint", "blend", "bl1", "bl2",
                                     "tangent", "unwrap")):
    """The numbers behind the circle figure (Example 4.5, Figs. 5 and 11), per method:
    ``miss`` (degrees from each datum, shape (5,)), ``winding`` (total angle turned,
    degrees), ``reversals`` (sign changes of the angular velocity) and ``acc`` (the
    paper's acceleration metric); and ``"LR"``, the largest angle between blend's
    curves L and R on each segment (degrees)."""
    from .._diagnostics import acceleration_norm
    from ..manifolds import Sphere
    from .data import circle_example

    t, y = circle_example()
    M = Sphere(1)
    s = np.linspace(t[0], t[-1], 4001)
    out = {}
    for m in methods:
        c = _fit(M, t, y, lam, m)
        b = c(s)
        a = np.degrees(np.unwrap(np.arctan2(b[:, 1], b[:, 0])))
        v = np.diff(a)
        v = v[np.abs(v) > 1e-9]
        out[m] = {"miss": np.degrees(M.dist(c(t), y)), "winding": float(a[-1] - a[0]),
                  "reversals": int(np.sum(np.diff(np.sign(v)) != 0)),
                  "acc": float(acceleration_norm(c, 100))}
    L, R = blend_halves(_fit(M, t, y, lam, "blend"), s)
    g = np.degrees(M.dist(L, R))
    k = np.minimum(np.searchsorted(t, s, side="right") - 1, len(t) - 2)
    out["LR"] = np.array([g[k == i].max() for i in range(len(t) - 1)])
    return out


def so3_claims(lam=0.3):
    """The numbers behind the SO(3) frames figure, in degrees: ``fit_data`` (angle
    between fit and datum at each data time), ``fit_truth`` and ``data_truth`` (the
    same to the noise-free attitudes), ``speed`` (min and max angular speed of the
    fit, degrees per unit time; ``speed_s`` at the times ``s``)."""
    from ..manifolds import SO
    from .data import rotation_example

    t, y, truth = rotation_example()
    c = _fit(SO(3), t, y, lam)
    s = np.linspace(t[0], t[-1], 901)
    w = np.degrees(angular_speed(c, s))
    return {"t": t, "fit_data": np.degrees(rotation_angle(c(t), y)),
            "fit_truth": np.degrees(rotation_angle(c(t), truth(t))),
            "data_truth": np.degrees(rotation_angle(y, truth(t))),
            "speed": (float(w.min()), float(w.max())), "s": s, "speed_s": w}


def se3_example(rng=3):
    """A camera circling an object: eight noisy poses in SE(3) at t = 0..7 (seeded).

    The camera sits at ``(1.2 cos 0.3t, 1.2 sin 0.3t, 0.1 t)`` with its z axis
    towards the origin and its x axis horizontal; each datum turns the attitude by
    a rotation vector of ``N(0, 0.05^2 I_3)`` and moves the position by
    ``N(0, 0.05^2 I_3)``.

    Returns
    -------
    t : ndarray, shape (8,)
    y : ndarray, shape (8, 4, 4)
    truth : callable
        ``truth(s)``, the noise-free poses, shape ``(len(s), 4, 4)``.
    """
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(rng)
    t = np.arange(8.0)

    def truth(s):
        s = np.asarray(s, dtype=float)
        pos = np.stack([1.2 * np.cos(0.3 * s), 1.2 * np.sin(0.3 * s), 0.1 * s], -1)
        z = -pos / np.linalg.norm(pos, axis=-1, keepdims=True)
        x = np.cross([0.0, 0.0, 1.0], z)
        x /= np.linalg.norm(x, axis=-1, keepdims=True)
        P = np.zeros(s.shape + (4, 4))
        P[..., :3, :3] = np.stack([x, np.cross(z, x), z], -1)
        P[..., :3, 3] = pos
        P[..., 3, 3] = 1.0
        return P

    y = truth(t)
    y[:, :3, :3] = y[:, :3, :3] @ Rotation.from_rotvec(
        0.05 * rng.standard_normal((len(t), 3))).as_matrix()
    y[:, :3, 3] += 0.05 * rng.standard_normal((len(t), 3))
    return t, y, truth


def se3_claims(lam=0.05):
    """The numbers behind the SE(3) frames figure: ``pos_data`` and ``rot_data``
    (position distance and attitude angle in degrees between fit and datum at each
    data time), ``pos_truth`` and ``pos_data_truth`` (fit and data to the noise-free
    positions) and ``look`` (largest angle, degrees, between the fitted camera's z
    axis and the direction to the origin, along the whole curve; ``look_s`` at the
    times ``s``)."""
    from ..manifolds import SE3

    t, y, truth = se3_example()
    c = _fit(SE3(), t, y, lam)
    b, s = c(t), np.linspace(t[0], t[-1], 701)
    P = c(s)
    to0 = -P[:, :3, 3] / np.linalg.norm(P[:, :3, 3], axis=-1, keepdims=True)
    look = np.degrees(np.arccos(np.clip(np.sum(P[:, :3, 2] * to0, -1), -1, 1)))
    pos = lambda p: p[:, :3, 3]  # noqa: E731
    return {"t": t, "pos_data": np.linalg.norm(pos(b) - pos(y), axis=-1),
            "rot_data": np.degrees(rotation_angle(b, y)),
            "pos_truth": np.linalg.norm(pos(b) - pos(truth(t)), axis=-1),
            "pos_data_truth": np.linalg.norm(pos(y) - pos(truth(t)), axis=-1),
            "look": float(look.max()), "s": s, "look_s": look}


def sphere_claims(lams=(1e-4, 1e-2, 1.0)):
    """The numbers behind the S^2 figure, per lam: ``fit`` (max d(B(t_i), y_i)) and
    ``energy`` (the integral of |B''|^2)."""
    from .._diagnostics import mean_squared_acceleration
    from ..manifolds import Sphere
    from .data import sphere_example

    t, y = sphere_example()
    out = {}
    for lam in lams:
        c = _fit(Sphere(2), t, y, lam, "bezier")
        out[lam] = {"fit": float(np.max(Sphere(2).dist(c(t), y))),
                    "energy": float(mean_squared_acceleration(c, 4001))}
    return out


def spd_claims(lam=0.1):
    """The numbers behind the SPD(2) ellipses figure: ``fit_data``, ``fit_truth`` and
    ``data_truth`` (affine-invariant distances at the data times), ``ratio`` (min and
    max ratio of the fitted tensors' eigenvalues) and ``turn`` (how far the fitted
    major axis turns, degrees, over the times where the ratio exceeds 1.5)."""
    from ..manifolds import SPD
    from .data import spd_example

    t, y, truth = spd_example()
    M = SPD(2)
    c = _fit(M, t, y, lam)
    s = np.linspace(t[0], t[-1], 801)
    ev, U = np.linalg.eigh(c(s))
    ratio = ev[:, 1] / ev[:, 0]
    phi = np.unwrap(2.0 * np.arctan2(U[:, 1, 1], U[:, 0, 1])) / 2.0   # axis: period pi
    keep = ratio > 1.5
    turn = np.degrees(phi[keep].max() - phi[keep].min()) if keep.any() else 0.0
    return {"t": t, "fit_data": M.dist(c(t), y), "fit_truth": M.dist(c(t), truth(t)),
            "data_truth": M.dist(y, truth(t)), "ratio": (float(ratio.min()), float(ratio.max())),
            "turn": float(turn)}
