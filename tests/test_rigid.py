"""Rotations and poses along curves: angular rates against scipy's RotationSpline
and against finite differences of the rotations, Rotation output, SE(3) data."""

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

import manifit
from manifit import CountingManifold
from manifit.manifolds import SE3, SO, Euclidean, Quaternions, Sphere

ROT_MANIFOLDS = [SO(3), Quaternions(), SE3()]
ROT_IDS = ["SO3", "Quaternions", "SE3"]


def _data(M, r, p=None):
    """Data for `M` from Rotations `r` (and translations `p` on SE3)."""
    if isinstance(M, SE3):
        return (r, np.zeros((len(r), 3)) if p is None else p)
    return r


def _linear_end_angle(t, a=0.21, seed=0):
    """Angles of a cubic spline on knots `t` that is linear on the first and the
    last segment: theta(s) = a s + sum_j c_j (s - t_j)_+^3 over the inner knots,
    with sum c_j = sum c_j t_j = 0.  Its natural spline and its spline clamped to
    the end chords' slopes (RotationSpline's end conditions) are both itself."""
    inner = t[1:-1]
    c = scipy.linalg.null_space(np.vstack([np.ones_like(inner), inner])) @ \
        np.random.default_rng(seed).uniform(0.02, 0.04, len(inner) - 2)

    def theta(s, nu=0):
        d = np.maximum(np.asarray(s, float)[..., None] - inner, 0.0)
        if nu == 0:
            return a * s + (c * d ** 3).sum(-1)
        if nu == 1:
            return a + (3 * c * d ** 2).sum(-1)
        return (6 * c * d).sum(-1)
    return theta


T_UNEVEN = np.array([0.0, 0.7, 1.5, 2.6, 3.2, 4.5, 5.1])
AXIS = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
R0 = Rotation.from_rotvec([0.3, -1.1, 0.6])


# ------------------------------------------------------- the references first
def test_rotation_spline_is_clamped_to_the_end_chords():
    """The premise of the comparisons: about a fixed axis, manifit's interpolating
    spline is the natural spline of the angle, and RotationSpline the spline whose
    end rates are the end chords' slopes (not natural): they differ on general
    data and coincide on the data of `_linear_end_angle`."""
    th = np.array([0.1, 0.5, 0.2, 0.9, 1.3, 0.8, 0.6])
    r = R0 * Rotation.from_rotvec(np.outer(th, AXIS))
    s = np.linspace(T_UNEVEN[0], T_UNEVEN[-1], 201)
    h = np.diff(T_UNEVEN)
    angle = lambda rot: (R0.inv() * rot).as_rotvec() @ AXIS     # noqa: E731
    clamped = CubicSpline(T_UNEVEN, th, bc_type=((1, (th[1] - th[0]) / h[0]),
                                                 (1, (th[-1] - th[-2]) / h[-1])))
    natural = CubicSpline(T_UNEVEN, th, bc_type="natural")
    spl = RotationSpline(T_UNEVEN, r)
    np.testing.assert_allclose(angle(spl(s)), clamped(s), atol=1e-13)
    assert np.abs(angle(spl(s)) - natural(s)).max() > 1e-2
    for method in ["blend", "unrolled"]:
        curve = manifit.make_interp_spline(SO(3), T_UNEVEN, r, method=method)
        np.testing.assert_allclose(angle(curve.rotation(s)), natural(s), atol=1e-13)
    theta = _linear_end_angle(T_UNEVEN)
    th = theta(T_UNEVEN)
    np.testing.assert_allclose(CubicSpline(T_UNEVEN, th, bc_type="natural")(s), theta(s),
                               atol=1e-13)
    np.testing.assert_allclose(CubicSpline(T_UNEVEN, th, bc_type=(
        (1, (th[1] - th[0]) / h[0]), (1, (th[-1] - th[-2]) / h[-1])))(s), theta(s), atol=1e-13)


# ------------------------------------------------------------ RotationSpline
@pytest.mark.parametrize("M", ROT_MANIFOLDS, ids=ROT_IDS)
@pytest.mark.parametrize("method", ["blend", "unrolled"])
def test_rates_equal_rotation_spline(M, method):
    theta = _linear_end_angle(T_UNEVEN)
    r = R0 * Rotation.from_rotvec(np.outer(theta(T_UNEVEN), AXIS))
    spl = RotationSpline(T_UNEVEN, r)
    curve = manifit.make_interp_spline(M, T_UNEVEN, _data(M, r), method=method)
    s = np.linspace(T_UNEVEN[0], T_UNEVEN[-1], 157)
    assert np.all((curve.rotation(s).inv() * spl(s)).magnitude() < 1e-12)
    wb = curve.angular_velocity(s)
    np.testing.assert_allclose(wb, spl(s, 1), rtol=0, atol=1e-10)
    np.testing.assert_allclose(wb, np.outer(theta(s, 1), AXIS), rtol=0, atol=1e-10)
    ab = curve.angular_acceleration(s)
    np.testing.assert_allclose(ab, spl(s, 2), rtol=0, atol=1e-8)
    np.testing.assert_allclose(ab, np.outer(theta(s, 2), AXIS), rtol=0, atol=1e-8)
    # the space frame: R0 a, as the axis is fixed in the body
    np.testing.assert_allclose(curve.angular_velocity(s, "space"),
                               np.outer(theta(s, 1), R0.apply(AXIS)), atol=1e-10)
    np.testing.assert_allclose(curve.angular_acceleration(s, "space"),
                               np.outer(theta(s, 2), R0.apply(AXIS)), atol=1e-8)


def test_rates_are_the_natural_spline_of_the_angle():
    """General data about one axis: rates are the natural spline's derivatives."""
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.3, 1.2, 9))
    th = np.cumsum(rng.uniform(-0.3, 0.4, 9))
    ref = CubicSpline(t, th, bc_type="natural")
    curve = manifit.make_interp_spline(Quaternions(), t, Rotation.from_rotvec(np.outer(th, AXIS)))
    s = np.linspace(t[0], t[-1], 101)
    np.testing.assert_allclose(curve.angular_velocity(s) @ AXIS, ref(s, 1), atol=1e-10)
    np.testing.assert_allclose(curve.angular_acceleration(s) @ AXIS, ref(s, 2), atol=1e-8)


# ------------------------------------------------- general data: differences
def _fd_rates(curve, s, h=1e-3):
    """Body and space rates and accelerations from the rotations alone:
    phi(x) = log(R(s)^-1 R(s + x)) has phi'(0) = w_b and phi''(0) = dw_b/dt;
    psi(x) = log(R(s + x) R(s)^-1) likewise in space.  Fourth-order stencils."""
    R = curve.rotation(s)
    phi = {j: (R.inv() * curve.rotation(s + j * h)).as_rotvec() for j in (-2, -1, 1, 2)}
    psi = {j: (curve.rotation(s + j * h) * R.inv()).as_rotvec() for j in (-2, -1, 1, 2)}
    d1 = lambda f: (f[-2] - 8 * f[-1] + 8 * f[1] - f[2]) / (12 * h)            # noqa: E731
    d2 = lambda f: (-f[-2] + 16 * f[-1] + 16 * f[1] - f[2]) / (12 * h * h)    # noqa: E731
    return d1(phi), d1(psi), d2(phi), d2(psi)


@pytest.mark.parametrize("M", ROT_MANIFOLDS, ids=ROT_IDS)
@pytest.mark.parametrize("method", ["blend", "bezier", "bl2", "unrolled"])
def test_rates_against_differences_of_rotations(M, method):
    rng = np.random.default_rng(11)
    t = np.cumsum(rng.uniform(0.5, 1.5, 7))
    r = Rotation.from_rotvec(rng.normal(size=(7, 3)) * 0.5)
    curve = manifit.make_smoothing_spline(M, t, _data(M, r, rng.normal(size=(7, 3))),
                                          lam=0.1, method=method)
    s = t[:-1] + np.diff(t) * np.array([0.2, 0.5, 0.37, 0.8, 0.6, 0.45])   # inside segments
    wb, ws, ab, as_ = _fd_rates(curve, s)
    np.testing.assert_allclose(curve.angular_velocity(s), wb, atol=1e-9)
    np.testing.assert_allclose(curve.angular_velocity(s, "space"), ws, atol=1e-9)
    np.testing.assert_allclose(curve.angular_acceleration(s), ab, atol=2e-6)
    np.testing.assert_allclose(curve.angular_acceleration(s, "space"), as_, atol=2e-6)
    assert np.abs(ab).max() > 0.1                # not a trivially flat curve


@pytest.mark.parametrize("method", ["blend", "bl1", "tangent"])
def test_acceleration_accuracy_by_richardson(method):
    """Relative accuracy of the accelerations about 1e-8 (as documented)."""
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(0.5, 1.5, 7))
    r = Rotation.from_rotvec(rng.normal(size=(7, 3)) * 0.5)
    curve = manifit.make_smoothing_spline(SO(3), t, r, lam=0.1, method=method)
    s = t[:-1] + np.diff(t) * 0.37

    def fd(h):
        return (curve.angular_velocity(s + h) - curve.angular_velocity(s - h)) / (2 * h)
    ref = (4 * fd(1e-3) - fd(2e-3)) / 3
    scale = np.abs(ref).max()
    assert np.abs(curve.angular_acceleration(s) - ref).max() <= 1e-8 * scale


def test_manifolds_agree_and_rate_is_the_geodesic_angle():
    rng = np.random.default_rng(2)
    t = np.arange(6.0)
    r = Rotation.from_rotvec(rng.normal(size=(6, 3)) * 0.4)
    s = np.linspace(0, 5, 41)
    curves = [manifit.make_smoothing_spline(M, t, _data(M, r), lam=0.05) for M in ROT_MANIFOLDS]
    for c in curves[1:]:
        assert np.all((c.rotation(s).inv() * curves[0].rotation(s)).magnitude() < 1e-12)
        for f in ("angular_velocity", "angular_acceleration"):
            for frame in ("body", "space"):
                np.testing.assert_allclose(getattr(c, f)(s, frame), getattr(curves[0], f)(s, frame),
                                           atol=1e-8)
    # |w| is the rate of the angle; the Frobenius length of dR/ds is sqrt(2) times it
    w = np.linalg.norm(curves[0].angular_velocity(s), axis=-1)
    np.testing.assert_allclose(np.sqrt(2) * w, np.linalg.norm(curves[0](s, 1), axis=(-2, -1)),
                               rtol=1e-9)


def test_quaternion_sign_does_not_matter():
    rng = np.random.default_rng(4)
    t = np.arange(5.0)
    q = Rotation.from_rotvec(rng.normal(size=(5, 3)) * 0.4).as_quat()
    flipped = q * np.array([1, -1, 1, -1, -1])[:, None]
    a = manifit.make_interp_spline(Quaternions(), t, q)
    b = manifit.make_interp_spline(Quaternions(), t, flipped)
    s = np.linspace(0, 4, 17)
    np.testing.assert_allclose(a.angular_velocity(s), b.angular_velocity(s), atol=1e-10)
    np.testing.assert_allclose(a.angular_acceleration(s, "space"),
                               b.angular_acceleration(s, "space"), atol=1e-7)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_space_rate_is_rotated_body_rate(seed):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.3, 1.5, 5))
    r = Rotation.from_rotvec(rng.normal(size=(5, 3)) * rng.uniform(0.01, 0.6))
    curve = manifit.make_smoothing_spline(Quaternions(), t, r, lam=rng.uniform(0, 1))
    s = rng.uniform(t[0], t[-1], 9)
    R = curve.rotation(s)
    for f in (curve.angular_velocity, curve.angular_acceleration):
        body, space = f(s), f(s, "space")
        assert np.all(np.isfinite(body))
        np.testing.assert_allclose(space, R.apply(body), atol=1e-9)


@pytest.mark.parametrize("M", ROT_MANIFOLDS, ids=ROT_IDS)
def test_batch_equals_loop_and_shapes(M):
    rng = np.random.default_rng(8)
    t = np.arange(5.0)
    r = Rotation.from_rotvec(rng.normal(size=(5, 2, 3)) * 0.4)
    if isinstance(M, SE3):
        y = SE3.from_rotation_translation(r, 0.3 * rng.normal(size=(5, 2, 3)))
    elif isinstance(M, Quaternions):
        y = r.as_quat()
    else:
        y = r.as_matrix()
    curve = manifit.make_smoothing_spline(M, t, y, lam=0.1, method="blend")
    s = np.array([[0.3, 1.7, 4.0], [2.0, 2.5, 3.9]])
    w = curve.angular_velocity(s, "space")
    a = curve.angular_acceleration(s)
    assert w.shape == a.shape == (2, 3, 2, 3)
    assert curve.rotation(s).shape == (2, 3, 2)
    assert curve.angular_velocity(1.5).shape == (2, 3)
    for b in range(2):
        one = manifit.make_smoothing_spline(M, t, y[:, b], lam=0.1, method="blend")
        np.testing.assert_allclose(one.angular_velocity(s, "space"), w[:, :, b], atol=1e-12)
        np.testing.assert_allclose(one.angular_acceleration(s), a[:, :, b], atol=1e-12)


def test_counting_manifold_and_extrapolate():
    rng = np.random.default_rng(1)
    t = np.arange(4.0)
    r = Rotation.from_rotvec(rng.normal(size=(4, 3)) * 0.3)
    curve = manifit.make_interp_spline(CountingManifold(SO(3)), t, r.as_matrix())
    assert curve.angular_velocity(1.5).shape == (3,)
    with pytest.raises(ValueError, match="domain"):
        curve.angular_velocity(3.5)
    assert np.all(np.isfinite(curve.angular_velocity(3.5, extrapolate=True)))
    assert curve.rotation([0.0, 3.0]).approx_equal(r[[0, 3]], atol=1e-12).all()


def test_functions_equal_methods():
    t = np.arange(4.0)
    r = Rotation.from_rotvec(np.outer(t, [0.1, 0.2, 0.3]) + [0, 0.1, 0])
    curve = manifit.make_interp_spline(SE3(), t, (r, np.outer(0.3 * t ** 2, [1, 0, 0])))
    s = [0.5, 2.5]
    np.testing.assert_array_equal(manifit.angular_velocity(curve, s, "space"),
                                  curve.angular_velocity(s, frame="space"))
    np.testing.assert_array_equal(manifit.angular_acceleration(curve, s),
                                  curve.angular_acceleration(s))
    np.testing.assert_array_equal(manifit.translation(curve, s, 1), curve.translation(s, nu=1))
    np.testing.assert_allclose(curve.translation(s), np.outer(0.3 * np.square(s), [1, 0, 0]),
                               atol=0.06)   # a natural spline through 0.3 t^2
    np.testing.assert_allclose(curve.translation(s, 1), curve(s, 1)[:, :3, 3])
    np.testing.assert_allclose(curve.translation(s, 2), curve(s, 2)[:, :3, 3])
    np.testing.assert_allclose(curve.translation([0.0, 3.0]), [[0, 0, 0], [2.7, 0, 0]],
                               atol=1e-12)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("frame", ["world", "Body", None, 1])
def test_frame_must_be_body_or_space(frame):
    curve = manifit.make_interp_spline(SO(3), [0.0, 1.0], np.stack([np.eye(3)] * 2))
    with pytest.raises(ValueError, match='`frame` must be "body" or "space"'):
        curve.angular_velocity(0.5, frame)
    with pytest.raises(ValueError, match='`frame` must be "body" or "space"'):
        curve.angular_acceleration(0.5, frame)


@pytest.mark.parametrize("M, y", [
    (Sphere(2), np.eye(3)[:2]), (SO(4), np.stack([np.eye(4)] * 2)),
    (Euclidean(3), np.zeros((2, 3)))])
def test_other_manifolds_raise_type_error(M, y):
    curve = manifit.make_interp_spline(M, [0.0, 1.0], y)
    for f in ("angular_velocity", "angular_acceleration", "rotation", "translation"):
        with pytest.raises(TypeError, match=r"`curve` must lie on .*got a curve on " +
                           repr(M).replace("(", r"\(").replace(")", r"\)")):
            getattr(curve, f)(0.5)


def test_translation_needs_se3():
    curve = manifit.make_interp_spline(Quaternions(), [0.0, 1.0], Rotation.identity(2))
    with pytest.raises(TypeError, match=r"`curve` must lie on SE3\(\) for a translation"):
        curve.translation(0.5)


# --------------------------------------------------------------- SE(3) data
def test_se3_from_to_rotation_translation():
    rng = np.random.default_rng(0)
    r = Rotation.random(6, rng=1) if "rng" in Rotation.random.__code__.co_varnames \
        else Rotation.random(6, random_state=1)
    p = rng.normal(size=(6, 3))
    T = SE3.from_rotation_translation(r, p)
    assert T.shape == (6, 4, 4) and SE3().check_point(T).all()
    np.testing.assert_array_equal(SE3.from_rotation_translation(r.as_matrix(), p), T)
    R, q = SE3.to_rotation_translation(T)
    np.testing.assert_array_equal(R, r.as_matrix())
    np.testing.assert_array_equal(q, p)
    rot, _ = SE3.to_rotation_translation(T, as_rotation=True)
    assert isinstance(rot, Rotation) and rot.approx_equal(r, atol=1e-14).all()
    # broadcasting: one rotation, many translations
    assert SE3.from_rotation_translation(np.eye(3), p).shape == (6, 4, 4)
    assert SE3.from_rotation_translation(r[0], [1.0, 2.0, 3.0]).shape == (4, 4)


@pytest.mark.parametrize("r, p, err, match", [
    (np.eye(4), np.zeros(3), ValueError, r"`r` must be a scipy Rotation or have shape"),
    (np.eye(3), np.zeros(4), ValueError, r"`p` must have shape \(..., 3\)"),
    (np.stack([np.eye(3)] * 2), np.zeros((3, 3)), ValueError, "broadcastable batch shapes"),
    ("eye", np.zeros(3), TypeError, "`r` must be array_like"),
    (np.eye(3), [1j, 0, 0], TypeError, "`p` must be array_like")])
def test_se3_from_rotation_translation_errors(r, p, err, match):
    with pytest.raises(err, match=match):
        SE3.from_rotation_translation(r, p)


def test_se3_to_rotation_translation_errors():
    with pytest.raises(ValueError, match=r"`T` must have shape \(..., 4, 4\)"):
        SE3.to_rotation_translation(np.eye(3))
    with pytest.raises(TypeError, match="`as_rotation` must be a bool"):
        SE3.to_rotation_translation(np.eye(4), as_rotation="yes")


@pytest.mark.parametrize("as_matrix", [False, True])
def test_fitting_accepts_rotation_translation_pairs(as_matrix):
    rng = np.random.default_rng(6)
    t = np.arange(6.0)
    r = Rotation.from_rotvec(rng.normal(size=(6, 3)) * 0.3)
    p = rng.normal(size=(6, 3))
    T = SE3.from_rotation_translation(r, p)
    ref = manifit.make_smoothing_spline(SE3(), t, T, lam=0.2)
    got = manifit.make_smoothing_spline(SE3(), t, (r.as_matrix() if as_matrix else r, p), lam=0.2)
    s = np.linspace(0, 5, 11)
    np.testing.assert_array_equal(got(s), ref(s))
    unrolled = manifit.fit_unrolled(SE3(), t, (r, p), lam=0.2)
    np.testing.assert_allclose(unrolled(t), manifit.fit_unrolled(SE3(), t, T, lam=0.2)(t))


def test_pair_data_errors_and_other_tuples():
    r = Rotation.identity(3)
    with pytest.raises(ValueError, match=r"`y` must have shape \(n, \*batch, \*point_shape\)"):
        manifit.make_interp_spline(SE3(), [0.0, 1.0], (r, np.zeros((3, 3))))
    # a tuple of two 4 x 4 points is still two data points
    curve = manifit.make_interp_spline(SE3(), [0.0, 1.0], (np.eye(4), np.eye(4)))
    np.testing.assert_allclose(curve(0.5), np.eye(4))
    # on SO(3) a tuple of two rotation matrices is two data points
    curve = manifit.make_interp_spline(SO(3), [0.0, 1.0], (np.eye(3), np.eye(3)))
    np.testing.assert_allclose(curve(0.5), np.eye(3))


@pytest.mark.parametrize("M", ROT_MANIFOLDS, ids=ROT_IDS)
@pytest.mark.parametrize("scale", [0.0, 1e-7])
def test_still_and_near_still_rotations(M, scale):
    """No NaN at rest or for tiny motions; the rates scale with the motion."""
    t = np.arange(5.0)
    r = R0 * Rotation.from_rotvec(np.outer(scale * t, AXIS))
    curve = manifit.make_interp_spline(M, t, _data(M, r))
    s = np.linspace(0, 4, 9)
    w, a = curve.angular_velocity(s, "space"), curve.angular_acceleration(s)
    assert np.all(np.isfinite(w)) and np.all(np.isfinite(a))
    # rounding in the difference stencils: an absolute floor of about 1e-13 rad/s
    np.testing.assert_allclose(w, np.tile(scale * R0.apply(AXIS), (9, 1)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(a, 0.0, rtol=0, atol=1e-9)


def test_not_a_curve():
    spl = RotationSpline([0.0, 1.0], Rotation.identity(2))
    with pytest.raises(TypeError, match="`curve` must be a manifit curve; got RotationSpline"):
        manifit.angular_velocity(spl, 0.5)
    with pytest.raises(TypeError, match="`curve` must be a manifit curve"):
        manifit.translation(spl, 0.5)


def test_long_translations_do_not_warn():
    import warnings

    t = np.arange(4.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", manifit.CutLocusWarning)
        manifit.make_interp_spline(SE3(), t, (Rotation.identity(4), np.outer(t, [2.0, 0, 0])))
