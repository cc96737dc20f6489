"""Exact velocities (chain rule through the differentials of exp and log) and the
covariant acceleration from them, against references that do not use them:

* curves along a geodesic, traversed at constant speed (velocity known in closed
  form, acceleration zero), with segments of 1e-6 rad and of 1.4 rad;
* Richardson-extrapolated central differences of the curve points in ambient
  coordinates, projected to the tangent space (the covariant derivative of the
  embedded manifolds with the induced metric);
* the finite differences in normal coordinates of ``ManifoldCurve._fd_derivative``.
"""

import warnings
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import manifit
from manifit.manifolds import SE3, SO, SPD, Hyperbolic, Quaternions, Sphere
from manifit.methods import _derivatives

METHODS = ["blend", "unrolled", "tangent", "bezier", "bezier-midpoint", "bl1", "bl2"]
# the methods that are the natural smoothing spline on flat data (bl1, bl2 are not)
LINEAR_EXACT = ["blend", "unrolled", "tangent", "bezier", "bezier-midpoint"]
EMBEDDED = {"Sphere(2)": Sphere(2), "Sphere(4)": Sphere(4), "SO(3)": SO(3),
            "Quaternions": Quaternions()}


def _fit(M, t, y, method, lam=0.1):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.ManifitWarning)
        return manifit.make_smoothing_spline(M, t, y, lam=lam, method=method)


def _walk(M, rng, n, step):
    """n + 1 points of a random walk with geodesic steps of length `step`."""
    pts = [M.random_point(rng)]
    for _ in range(n):
        v = M.random_tangent(pts[-1], rng)
        pts.append(M.exp(pts[-1], v * (step / M.norm(pts[-1], v))))
    return np.array(pts)


def _times(rng, n):
    return np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 1.5, n))])


def _project(M, p, a):
    """Tangent projection at p in ambient coordinates (induced metric)."""
    if isinstance(M, SO):
        b = np.swapaxes(p, -1, -2) @ a
        return p @ (0.5 * (b - np.swapaxes(b, -1, -2)))
    return a - np.sum(p * a, axis=-1, keepdims=True) * p


def _richardson(curve, k, tau, nu, delta=0.05, levels=4):
    """d^nu/ds^nu of the curve's points in ambient coordinates: central
    differences of ``_eval`` with steps delta / 2^i, extrapolated in delta^2."""
    f = curve._eval
    table = []
    for i in range(levels):
        d = delta / 2 ** i
        up, dn = f(k, tau + d), f(k, tau - d)
        if nu == 1:
            table.append((up - dn) / (2 * d))
        else:
            table.append((up - 2 * f(k, tau) + dn) / (d * d))
    for j in range(1, levels):          # Neville tableau, error series in delta^2
        table = [(4 ** j * table[i + 1] - table[i]) / (4 ** j - 1)
                 for i in range(len(table) - 1)]
    h = curve._h[k].reshape((len(k),) + (1,) * (table[0].ndim - 1))
    return table[0] / h ** nu


def _inner_times(curve, rng, m=40):
    """Random (k, tau) with tau in [0.1, 0.9] (the Richardson stencils stay in the segment)."""
    k = rng.integers(0, curve.n_segments, m)
    return k, rng.uniform(0.1, 0.9, m)


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


# ------------------------------------------------------------ geodesic curves
def _geodesic_data(name, n, step):
    """Data along one geodesic with equal geodesic steps and equal times, and
    the unit tangent direction function of the geodesic at a point."""
    if name == "SO(3)":
        axis = np.array([1.0, 2.0, 2.0]) / 3.0
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        R0 = SO(3).exp(np.eye(3), np.array([[0, -0.3, 0.2], [0.3, 0, -0.1], [-0.2, 0.1, 0]]))
        # Frobenius metric: |R K| = sqrt(2), so a rotation by phi is a step of sqrt(2) phi
        phi = step / np.sqrt(2.0)
        y = np.array([R0 @ SO(3).exp(np.eye(3), i * phi * K) for i in range(n + 1)])
        return SO(3), y, lambda p: p @ K / np.sqrt(2.0)
    M = Sphere(2) if name == "Sphere(2)" else Quaternions()
    dim = 3 if name == "Sphere(2)" else 4
    e0, e1 = np.zeros(dim), np.zeros(dim)
    e0[0], e1[1] = 1.0, 1.0
    Q = np.linalg.qr(np.random.default_rng(7).standard_normal((dim, dim)))[0]
    a, b = Q @ e0, Q @ e1
    ang = step * np.arange(n + 1)
    y = np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b
    # unit tangent at p = cos a + sin b: -sin a + cos b
    return M, y, lambda p: (p @ b)[..., None] * a * -1.0 + (p @ a)[..., None] * b


@pytest.mark.parametrize("method", LINEAR_EXACT)
@pytest.mark.parametrize("name", ["Sphere(2)", "SO(3)", "Quaternions"])
@pytest.mark.parametrize("step", [1e-6, 0.4, 1.4])
def test_geodesic_speed_exact(name, method, step):
    """Data on a geodesic with equal steps: every method returns the geodesic at
    constant speed step / h (the smoothing spline of linear data is linear).
    The velocity is that vector to ~1e-12 relative, also on segments of 1e-6 rad
    (where differences of points lose the digits to the offset) and of 1.4 rad;
    the acceleration vanishes to the rounding of the velocities divided by the
    difference step.  On the short segments the
    lifted data themselves (logs of points 1e-6 apart) carry a relative error
    of eps / step, which bounds the agreement with the exact geodesic."""
    n = 2 if step > 1.0 else 6
    if name == "Quaternions":
        step = step / 2      # the whole walk within the injectivity radius pi / 2
    M, y, direction = _geodesic_data(name, n, step)
    t = 0.5 * np.arange(n + 1)                                    # h = 0.5
    curve = _fit(M, t, y, method)
    s = np.linspace(t[0], t[-1], 23)
    B = curve(s)
    speed = step / 0.5
    expected = speed * direction(B)
    v = curve(s, nu=1)
    assert np.all(np.isfinite(v))
    tol = 2e-12 + 2e-15 / step
    np.testing.assert_allclose(v, expected, rtol=0, atol=tol * speed)
    acc = curve(s, nu=2)
    assert np.all(np.isfinite(acc))
    # the difference of velocities divides their rounding by the step 2e-3 h
    assert np.abs(acc).max() <= 10 * tol * speed / (_derivatives.ACCEL_STEP * 0.5)


# -------------------------------------------------- independent references
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(EMBEDDED))
@pytest.mark.parametrize("step", [0.3, 1.2])
def test_velocity_against_richardson(name, method, step):
    """Exact velocities and accelerations agree with extrapolated differences of
    the points (accuracy of the reference ~1e-11 for nu=1, ~1e-9 for nu=2)."""
    rng = np.random.default_rng(zlib.crc32(f"{name}{method}{step}".encode()))
    M = EMBEDDED[name]
    y = _walk(M, rng, 6, step)
    curve = _fit(M, _times(rng, 6), y, method)
    k, tau = _inner_times(curve, rng)
    v = _derivatives.derivative(curve, k, tau, 1)
    assert _rel(v, _richardson(curve, k, tau, 1)) < 1e-9
    a = _derivatives.derivative(curve, k, tau, 2)
    ref = _project(M, curve._eval(k, tau), _richardson(curve, k, tau, 2))
    assert _rel(a, ref) < 1e-7


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("M", [Sphere(2), SO(3), Quaternions(), Hyperbolic(2), SE3(), SPD(3)],
                         ids=repr)
def test_agrees_with_normal_coordinate_differences(M, method):
    """The former finite differences (relative error ~1e-11 and ~1e-8) agree
    (away from the two ends of the domain, where their stencil of the blend
    straddles the held weight and is only first-order accurate)."""
    rng = np.random.default_rng(3)
    y = _walk(M, rng, 7, 0.3)
    curve = _fit(M, _times(rng, 7), y, method)
    s = np.linspace(curve.t[0], curve.t[-1], 41)[1:-1]
    _, k, tau = curve._locate(s, False)
    for nu, tol in ((1, 1e-9), (2, 3e-7)):
        exact = curve(s, nu=nu)
        fd = curve._fd_derivative(k, tau, nu)
        assert np.all(np.isfinite(exact))
        assert _rel(exact, fd) < tol, nu


@pytest.mark.parametrize("method", ["blend", "tangent", "bezier", "bl1", "bl2"])
def test_tiny_segments(method):
    """Segments of geodesic length 1e-6: the exact velocity keeps its digits
    (reference: extrapolated differences in normal coordinates at B(s), which
    are themselves only good to ~eps / (1e-6 * 0.006) ~ 2e-8 relative; the tight
    check at this scale is test_geodesic_speed_exact)."""
    rng = np.random.default_rng(11)
    M = Sphere(2)
    y = _walk(M, rng, 6, 1e-6)
    curve = _fit(M, _times(rng, 6), y, method)
    k, tau = _inner_times(curve, rng, 20)
    p = curve._eval(k, tau)
    table = []
    for i in range(4):
        d = 0.05 / 2 ** i
        table.append((M.log(p, curve._eval(k, tau + d)) - M.log(p, curve._eval(k, tau - d)))
                     / (2 * d))
    for j in range(1, 4):
        table = [(4 ** j * table[i + 1] - table[i]) / (4 ** j - 1) for i in range(len(table) - 1)]
    ref = table[0] / curve._h[k][:, None]
    v = curve._eval_derivative(k, tau, 1)
    assert _rel(v, ref) < 1e-7
    assert np.all(np.isfinite(curve._eval_derivative(k, tau, 2)))


def test_blend_weight_held_outside_domain():
    """Outside the domain the blend weight is held (w' = 0): the exact velocity
    follows the clamped formula that ``_eval`` evaluates."""
    rng = np.random.default_rng(5)
    M = Sphere(2)
    t = _times(rng, 4)
    curve = _fit(M, t, _walk(M, rng, 4, 0.5), "blend")
    for k, tau in ((0, -0.3), (3, 1.4)):
        kk, tt = np.array([k]), np.array([tau])
        v = _derivatives.derivative(curve, kk, tt, 1)
        np.testing.assert_allclose(v, _richardson(curve, kk, tt, 1, delta=0.02), atol=1e-9)
        a = _derivatives.derivative(curve, kk, tt, 2)
        ref = _project(M, curve._eval(kk, tt), _richardson(curve, kk, tt, 2, delta=0.02))
        np.testing.assert_allclose(a, ref, atol=1e-7)
    # the extrapolated curve is served by the exact derivative too
    s = np.array([t[0] - 0.2, t[-1] + 0.3])
    assert np.all(np.isfinite(curve(s, nu=1, extrapolate=True)))
    g = curve(s, nu=1, extrapolate="geodesic")
    np.testing.assert_allclose(M.norm(curve(s, extrapolate="geodesic"), g),
                               M.norm(curve(t[[0, -1]]), curve(t[[0, -1]], nu=1)), rtol=1e-9)


def test_batch_equals_loop():
    rng = np.random.default_rng(2)
    M = Sphere(2)
    ys = [_walk(M, rng, 5, 0.4) for _ in range(3)]
    t = _times(rng, 5)
    batch = _fit(M, t, np.stack(ys, axis=1), "blend")
    s = np.linspace(t[0], t[-1], 17)
    for nu in (1, 2):
        got = batch(s, nu=nu)
        for j, y in enumerate(ys):
            np.testing.assert_allclose(got[:, j], _fit(M, t, y, "blend")(s, nu=nu),
                                       rtol=1e-12, atol=1e-12)


def test_fallback_for_manifolds_without_differentials():
    """Manifolds without closed forms (a wrapper here) keep the finite differences."""
    rng = np.random.default_rng(4)
    M = Sphere(2)
    counted = manifit.CountingManifold(M)
    y = _walk(M, rng, 5, 0.4)
    t = _times(rng, 5)
    curve = _fit(counted, t, y, "blend")
    _, k, tau = curve._locate(np.array([t[1] + 0.1]), False)
    assert _derivatives.derivative(curve, k, tau, 1) is None
    np.testing.assert_allclose(curve(t[1] + 0.1, nu=1), _fit(M, t, y, "blend")(t[1] + 0.1, nu=1),
                               rtol=1e-9, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), step=st.sampled_from([1e-7, 1e-3, 0.5, 1.5]),
       method=st.sampled_from(METHODS))
def test_property_sphere_velocity(seed, step, method):
    """Random walks on S^2 at every scale: velocity tangent at B(s), finite, and
    equal to the finite differences in normal coordinates (within their
    rounding)."""
    rng = np.random.default_rng(seed)
    M = Sphere(2)
    y = _walk(M, rng, 5, step)
    curve = _fit(M, _times(rng, 5), y, method)
    k, tau = _inner_times(curve, rng, 10)
    p = curve._eval(k, tau)
    v = curve._eval_derivative(k, tau, 1)
    assert np.all(np.isfinite(v))
    scale = np.abs(v).max()
    assert np.abs(np.sum(p * v, axis=-1)).max() <= 1e-12 * max(scale, 1e-300)
    # the differences of points lose eps / (1e-3 * step) to rounding
    fd = curve._fd_derivative(k, tau, 1)
    assert np.abs(v - fd).max() <= (1e-8 + 1e-12 / step) * scale + 1e-300


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("M", [Sphere(2), Sphere(4), Quaternions(), SO(3), SE3(), Hyperbolic(2)],
                         ids=repr)
def test_acceleration_exact(M, method):
    """nu = 2 is the chain rule to second order (not a difference of velocities,
    whose error was about 1e-11): it agrees with the 50-digit truth
    (tests/_mpref.py) to 1e-13 of its size, inside the segments and beyond the
    ends of the domain."""
    import _mpref

    rng = np.random.default_rng(zlib.crc32(f"{M!r}{method}".encode()))
    y = _walk(M, rng, 5, 0.5)
    curve = _fit(M, _times(rng, 5), y, method)
    k, tau = _inner_times(curve, rng, 6)
    k = np.concatenate([k, [0, curve.n_segments - 1]])
    tau = np.concatenate([tau, [-0.4, 1.3]])
    a = _derivatives.derivative(curve, k, tau, 2)
    s = curve.t[k] + tau * curve._h[k]
    assert _rel(a, _mpref.reference(curve, s, 2)) < 1e-13
