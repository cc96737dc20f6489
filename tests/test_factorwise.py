"""Each factor on its own scale: ``lam=[lam_R, lam_p]`` on SE3 (and one lam per
factor of a Product) smooths rotation and translation separately, on one curve
object that evaluates, differentiates and saves the pose."""

import io
import warnings

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline as scipy_mss
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SE3, SO, Euclidean, Product, Sphere


def _angle_deg(a, b):
    return np.degrees((a.inv() * b).magnitude())


def _noisy_pose(seed, n=200):
    """A pose trajectory at 10 Hz, translation in mm: noise 0.01 rad and 5 mm."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.1
    R = Rotation.from_rotvec(np.column_stack([0.4 * np.sin(0.3 * t), 0.3 * np.sin(0.2 * t + 1),
                                              0.5 * np.sin(0.15 * t)]))
    P = 1000 * np.column_stack([np.sin(0.2 * t), np.cos(0.13 * t), 0.3 * np.sin(0.4 * t)])
    Rn = R * Rotation.from_rotvec(rng.normal(scale=0.01, size=(n, 3)))
    Pn = P + rng.normal(scale=5.0, size=(n, 3))
    return t, R, P, Rn, Pn


def _rms_errors(R_fit, P_fit, R, P):
    return (np.sqrt(np.mean(_angle_deg(R_fit, R) ** 2)),
            np.sqrt(np.mean(np.sum((P_fit - P) ** 2, axis=1))))


def _scipy_reference(t, Rn, Pn):
    """SciPy's GCV smoothing spline per translation column, and per component of the
    rotation vectors in the chart at the mean rotation (a rotation smoother)."""
    P = np.column_stack([scipy_mss(t, Pn[:, j])(t) for j in range(3)])
    mean = Rn.mean()
    v = (mean.inv() * Rn).as_rotvec()
    R = mean * Rotation.from_rotvec(np.column_stack([scipy_mss(t, v[:, j])(t) for j in range(3)]))
    return R, P


def test_per_factor_lam_none_smooths_each_scale():
    ours, ref, one = [], [], []
    for seed in range(4):
        t, R, P, Rn, Pn = _noisy_pose(seed)
        with warnings.catch_warnings():
            warnings.simplefilter("error", manifit.ManifitWarning)
            curve = manifit.make_smoothing_spline(SE3(), t, (Rn, Pn), lam=[None, None])
        assert isinstance(curve, manifit.FactorCurve) and len(curve.lam) == 2
        g = curve(t)
        err = _rms_errors(Rotation.from_matrix(g[:, :3, :3]), g[:, :3, 3], R, P)
        raw = _rms_errors(Rn, Pn, R, P)
        assert err[0] < 0.5 * raw[0] and err[1] < 0.5 * raw[1]        # both below the data's
        ours.append(err)
        ref.append(_rms_errors(*_scipy_reference(t, Rn, Pn), R, P))
        g1 = manifit.make_smoothing_spline(SE3(), t, (Rn, Pn))(t)        # one lam for both
        one.append(_rms_errors(Rotation.from_matrix(g1[:, :3, :3]), g1[:, :3, 3], R, P))
    ours, ref, one = (np.mean(a, axis=0) for a in (ours, ref, one))
    # no worse than SciPy per column + the rotation smoother (mean over the seeds; the
    # rotation's one lam against three per-component lams: within 5 %)
    assert ours[0] <= 1.05 * ref[0] and ours[1] <= 1.02 * ref[1]
    assert ours[0] < 0.92 * one[0]            # one lam for rad and mm under-smooths rotation


def test_factor_curve_equals_the_factors_fitted_apart():
    t, R, P, Rn, Pn = _noisy_pose(7, n=60)
    curve = manifit.make_smoothing_spline(SE3(), t, (Rn, Pn), lam=[0.5, None])
    rot = manifit.make_smoothing_spline(SO(3), t, Rn.as_matrix(), lam=0.5)
    tr = manifit.make_smoothing_spline(Euclidean(3), t, Pn)
    assert curve.lam == (0.5, tr.lam)
    s = np.linspace(t[0], t[-1], 97)
    for nu in (0, 1, 2):
        g = curve(s, nu=nu)
        np.testing.assert_array_equal(g[:, :3, :3], rot(s, nu=nu))
        np.testing.assert_array_equal(g[:, :3, 3], tr(s, nu=nu))
        np.testing.assert_array_equal(g[:, 3], np.broadcast_to([0, 0, 0, float(nu == 0)], (97, 4)))
    # (the SO(3) curve's rates come from the compiled pass, the pose's from its
    # velocity matrices: the same to rounding)
    np.testing.assert_allclose(curve.angular_velocity(s), rot.angular_velocity(s), rtol=0,
                               atol=1e-14)
    # curve files: the same curve back, checked factor by factor
    buf = io.BytesIO()
    manifit.save(curve, buf)
    back = manifit.load(io.BytesIO(buf.getvalue()))
    assert isinstance(back, manifit.FactorCurve) and back.lam == curve.lam
    np.testing.assert_array_equal(back(s, nu=1), curve(s, nu=1))


def test_product_factors_equal_scipy():
    """Euclidean factors: each is SciPy's smoothing spline with its lam (to 1e-10, the
    agreement of manifit's engine with SciPy on non-uniform times)."""
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0, 5, 30))
    a, b = rng.normal(size=(30, 1)), rng.normal(size=(30, 2))
    M = Product(Euclidean(1), Euclidean(2))
    curve = manifit.make_smoothing_spline(M, t, M.join([a, b]), lam=(1e-2, 3.0))
    s = np.linspace(t[0], t[-1], 50)
    got = M.split(curve(s))
    np.testing.assert_allclose(got[0], scipy_mss(t, a[:, 0], lam=1e-2)(s)[:, None], rtol=0,
                               atol=1e-10)
    np.testing.assert_allclose(got[1], scipy_mss(t, b, lam=3.0)(s), rtol=0, atol=1e-10)
    # batches and a sphere factor, unrolled
    M = Product(Sphere(2), Euclidean(2))
    y = M.join([Sphere(2).random_point(1, (30, 3)), rng.normal(size=(30, 3, 2))])
    curve = manifit.make_smoothing_spline(M, t, y, lam=[1e-2, None], method="unrolled")
    assert curve(s).shape == (50, 3, 5) and curve.batch_shape == (3,)


def test_per_factor_lam_errors():
    t = np.arange(6.0)
    g = SE3().random_point(0, 6)
    with pytest.raises(ValueError, match=r"`lam` must have one entry per factor of SE3\(\) "
                                         r"\(2: SO\(3\), Euclidean\(3\)\); got 3"):
        manifit.make_smoothing_spline(SE3(), t, g, lam=[1, 2, 3])
    with pytest.raises(ValueError, match=r"`lam\[1\]` must be >= 0; got lam\[1\] = -1.0"):
        manifit.make_smoothing_spline(SE3(), t, g, lam=[None, -1])
    with pytest.raises(TypeError, match=r"`lam\[0\]` must be a real number; got str"):
        manifit.make_smoothing_spline(SE3(), t, g, lam=["x", None])
    with pytest.raises(TypeError, match=r"`lam` must be one number: .* one by one .*  One lam "
                                        r"per factor needs a manifold with factors, SE3\(\) or "
                                        r"Product\(...\), not Sphere\(2\)\."):
        manifit.make_smoothing_spline(Sphere(2), t, Sphere(2).random_point(0, 6), lam=[1, 2])
    curve = manifit.make_smoothing_spline(SE3(), t, g, lam=[0.1, 0.1])
    with pytest.raises(AttributeError, match=r"factor_curves\[i\].tangent_vectors"):
        curve.tangent_vectors


def test_cli_per_factor_lam(tmp_path, capsys):
    import pathlib

    from manifit.apps.cli import main

    tum = pathlib.Path(__file__).parent / "data" / "tum_fr1_groundtruth.txt"
    assert main(["fit", str(tum), "--format", "tum", "--lam", "auto,auto", "-o",
                 str(tmp_path / "c.npz")]) == 0
    out = capsys.readouterr().out
    curve = manifit.load(tmp_path / "c.npz")
    assert isinstance(curve, manifit.FactorCurve)
    assert f"lam = ({curve.lam[0]:g}, {curve.lam[1]:g})" in out
    assert main(["eval", str(tmp_path / "c.npz"), "--rate", "20", "--rates", "space"]) == 0
    rows = capsys.readouterr().out.strip().splitlines()
    assert rows[0] == "timestamp,wx,wy,wz,vx,vy,vz" and len(rows) > 50
    assert main(["fit", str(tum), "--format", "tum", "--lam", "auto,1,2"]) == 2
    assert "one entry per factor of SE3()" in capsys.readouterr().err


@pytest.mark.parametrize("bc", ["not-a-knot", "clamped", "periodic"])
def test_per_factor_lam_takes_bc_type(bc):
    """Each factor fitted with the end conditions: the FactorCurve equals its factors
    fitted apart with the same bc_type, and reports it."""
    t, R, P, Rn, Pn = _noisy_pose(3, n=40)
    if bc == "periodic":
        Rn, Pn = Rotation.concatenate([Rn[:-1], Rn[:1]]), np.concatenate([Pn[:-1], Pn[:1]])
    curve = manifit.make_smoothing_spline(SE3(), t, (Rn, Pn), lam=[0.5, 0.1], bc_type=bc)
    rot = manifit.make_smoothing_spline(SO(3), t, Rn.as_matrix(), lam=0.5, bc_type=bc)
    tr = manifit.make_smoothing_spline(Euclidean(3), t, Pn, lam=0.1, bc_type=bc)
    assert curve.bc_type == rot.bc_type == tr.bc_type
    s = np.linspace(t[0], t[-1], 31)
    for nu in (0, 1):
        g = curve(s, nu=nu)
        np.testing.assert_allclose(g[:, :3, :3], rot(s, nu=nu), rtol=0, atol=1e-12)
        np.testing.assert_allclose(g[:, :3, 3], tr(s, nu=nu), rtol=0, atol=1e-9)
    if bc == "periodic":       # extrapolates periodically, as its factors do
        period = t[-1] - t[0]
        np.testing.assert_allclose(curve(s + period), curve(s), rtol=0, atol=1e-9)
    buf = io.BytesIO()
    manifit.save(curve, buf)
    buf.seek(0)
    assert manifit.load(buf).bc_type == curve.bc_type


def test_per_factor_lam_splits_given_end_velocities():
    """A uniform screw motion, interpolated with its end velocities given as
    tangent vectors of SE3: each factor takes its part and reproduces it."""
    t = np.linspace(0.0, 4.0, 9)
    om, vel = np.array([0.2, -0.1, 0.5]), np.array([1.0, 0.5, 0.0])
    R = Rotation.from_rotvec(np.outer(t, om)).as_matrix()
    g = SE3.from_rotation_translation(R, np.outer(t, vel))
    hat = np.array([[0, -om[2], om[1]], [om[2], 0, -om[0]], [-om[1], om[0], 0]])
    v = [np.zeros((4, 4)), np.zeros((4, 4))]
    for e, i in enumerate((0, -1)):
        v[e][:3, :3], v[e][:3, 3] = R[i] @ hat, vel
    curve = manifit.make_smoothing_spline(SE3(), t, g, lam=[0.0, 0.0],
                                          bc_type=((1, v[0]), [(1, v[1])]))
    assert curve.bc_type == ("first", "first")
    s = np.linspace(0.0, 4.0, 41)
    want = SE3.from_rotation_translation(Rotation.from_rotvec(np.outer(s, om)).as_matrix(),
                                         np.outer(s, vel))
    np.testing.assert_allclose(curve(s), want, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match=r"`bc_type\[0\]` must end in the shape of one point "
                                         r"of SE3\(\), \(4, 4\)"):
        manifit.make_smoothing_spline(SE3(), t, g, lam=[0.0, 0.0],
                                      bc_type=((1, om), "natural"))
    with pytest.raises(ValueError, match=r"`bc_type` must be 'natural' when `lam` is None"):
        manifit.make_smoothing_spline(SE3(), t, g, lam=[None, 0.0], bc_type="clamped")
