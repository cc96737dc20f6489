"""Shared helpers for the fitting tests."""

import numpy as np

from manifit.manifolds import SO, Sphere

ALL_METHODS = ["blend", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent"]
SCIPY_EQUAL = ["blend", "bezier", "bezier-midpoint", "tangent"]
C1_METHODS = ["blend", "bezier-midpoint", "bl1", "bl2", "tangent"]


def uneven_times(rng, n, lo=0.3, hi=1.7, start=None):
    start = rng.uniform(-3, 3) if start is None else start
    return start + np.concatenate([[0.0], np.cumsum(rng.uniform(lo, hi, n - 1))])


def noisy_geodesic(M, rng, n, length=1.5, noise=0.1, batch=()):
    """n points near a geodesic of the given length (the paper's Section 7.3 draw)."""
    p = M.random_point(rng, batch)
    v = M.random_tangent(p, rng)
    v = v * (length / M.norm(p, v)).reshape(np.shape(M.norm(p, v)) + (1,) * M.point_ndim)
    s = np.linspace(0, 1, n).reshape((n,) + (1,) * (len(batch) + M.point_ndim))
    pts = M.exp(np.broadcast_to(p, (n,) + p.shape), s * v)
    return M.exp(pts, M.random_tangent(pts, rng, noise))


def one_sided_velocities(curve, i):
    """Exact one-sided velocities at inner knot i (segment formulas at tau = 1 and 0)."""
    left = curve._fd_derivative(np.array([i - 1]), np.array([1.0]), 1)[0]
    right = curve._fd_derivative(np.array([i]), np.array([0.0]), 1)[0]
    return left, right


def rotation_about(axis, angle):
    from scipy.spatial.transform import Rotation

    axis = np.asarray(axis, float)
    return Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix()


MANIFOLDS_CURVED = {"S2": Sphere(2), "SO3": SO(3)}
