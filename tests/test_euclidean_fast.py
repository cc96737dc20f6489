"""The direct path of the blend on exactly Euclidean data (methods/blended/_euclidean.py):
the smoothing spline solved once and the blend's arrays built from its controls.
Against the general path (forced by a subclass of Euclidean), SciPy, the NumPy
path of the kernels, and through the lazy arrays, curve files, pickling, weights,
batches, lam = inf and nearly coincident times."""

import copy
import pickle
import warnings

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, make_smoothing_spline

import manifit
from manifit import kernels
from manifit.manifolds import Euclidean


class General(Euclidean):
    """Euclidean under another type: the general (per-reference lift) path."""


LAMS = [0.0, 1e-3, 1.0, 1e3, np.inf]


def _rel(a, b, floor=1e-300):
    """Largest difference relative to the largest entry of `b` (at least `floor`)."""
    a, b = np.asarray(a), np.asarray(b)
    scale = max(float(np.max(np.abs(b))), floor)
    return float(np.max(np.abs(a - b))) / scale


def _times(rng, n, spread=None):
    h = rng.uniform(0.5, 1.5, n - 1)
    if spread is not None:
        h[rng.integers(0, n - 1, 3)] /= spread
    return 10.0 + np.concatenate([[0.0], np.cumsum(h)])


def _pair(shape, t, y, w, lam):
    fast = manifit.make_smoothing_spline(Euclidean(*shape), t, y, w, lam=lam, method="blend")
    slow = manifit.make_smoothing_spline(General(*shape), t, y, w, lam=lam, method="blend")
    return fast, slow


@pytest.mark.parametrize("lam", LAMS)
@pytest.mark.parametrize("n", [2, 3, 5, 40])
def test_agrees_with_the_general_path(n, lam):
    rng = np.random.default_rng(n)
    t = _times(rng, n)
    y = rng.standard_normal((n, 3))
    w = rng.uniform(0.2, 3.0, n)
    fast, slow = _pair((3,), t, y, w, lam)
    assert type(fast) is manifit.BlendedCubicSpline and fast.method == "blend"
    assert fast.lam == slow.lam and fast.batch_shape == slow.batch_shape
    for name in ("tangent_vectors", "reference_index"):
        a, b = getattr(fast, name), getattr(slow, name)
        assert a.shape == b.shape and a.dtype == b.dtype and not a.flags.writeable
    assert np.array_equal(fast.reference_index, slow.reference_index)
    state_a, state_b = fast._state(), slow._state()
    assert set(state_a) == set(state_b)
    for key, val in state_b.items():
        if isinstance(val, np.ndarray) and val.dtype.kind == "f" and val.size:
            assert val.shape == state_a[key].shape, key
            assert _rel(state_a[key], val) <= 1e-12, key
    s = np.linspace(t[0] - 1.0, t[-1] + 1.0, 301)
    size = float(np.max(np.abs(y)))        # derivatives of a line: zero up to rounding
    for nu, tol in ((0, 1e-12), (1, 1e-11), (2, 1e-9)):
        assert _rel(fast(s, nu=nu, extrapolate=True), slow(s, nu=nu, extrapolate=True),
                    size) <= tol
    assert _rel(fast.control_points(n - 2), slow.control_points(n - 2)) <= 1e-12


@pytest.mark.parametrize("shape,batch", [((3,), (2,)), ((2, 2), ()), ((2,), (2, 3))])
@pytest.mark.parametrize("lam", [0.0, 0.5])
def test_batches_and_matrix_points(shape, batch, lam):
    rng = np.random.default_rng(7)
    n = 12
    t = _times(rng, n)
    y = rng.standard_normal((n,) + batch + shape)
    fast, slow = _pair(shape, t, y, None, lam)
    s = np.linspace(t[0], t[-1], 77)
    out = fast(s)
    assert out.shape == s.shape + batch + shape
    assert _rel(out, slow(s)) <= 1e-12
    assert _rel(fast.tangent_vectors, slow.tangent_vectors) <= 1e-12
    # every batch member is its own spline
    one = manifit.make_smoothing_spline(Euclidean(*shape), t, y.reshape((n, -1) + shape)[:, 0],
                                        lam=lam, method="blend")
    assert _rel(out.reshape((len(s), -1) + shape)[:, 0], one(s)) <= 1e-13


@pytest.mark.parametrize("lam", [0.0, 1e-2, 1.0, 30.0])
def test_scipy_agreement_with_weights(lam):
    rng = np.random.default_rng(3)
    n = 200
    t = _times(rng, n)
    y = rng.standard_normal((n, 3))
    w = rng.uniform(0.5, 2.0, n)
    s = np.linspace(t[0], t[-1], 1001)
    if lam == 0.0:
        ours = manifit.make_interp_spline(Euclidean(3), t, y, method="blend")
        ref = CubicSpline(t, y, bc_type="natural")
    else:
        ours = manifit.make_smoothing_spline(Euclidean(3), t, y, w, lam=lam, method="blend")
        ref = make_smoothing_spline(t, y, w, lam=lam)
    assert _rel(ours(s), ref(s)) <= 1e-10
    assert _rel(ours(s, nu=1), ref(s, nu=1)) <= 1e-9


def test_lam_inf_is_the_weighted_regression_line():
    rng = np.random.default_rng(4)
    n = 30
    t = _times(rng, n)
    y = rng.standard_normal((n, 2))
    w = rng.uniform(0.5, 2.0, n)
    curve = manifit.make_smoothing_spline(Euclidean(2), t, y, w, lam=np.inf, method="blend")
    s = np.linspace(t[0], t[-1], 50)
    for j in range(2):
        coef = np.polyfit(t, y[:, j], 1, w=np.sqrt(w))
        assert _rel(curve(s)[:, j], np.polyval(coef, s)) <= 1e-12


@pytest.mark.parametrize("spread", [1e2, 1e5])
@pytest.mark.parametrize("lam", [0.0, 1e-2, 1.0])
def test_nearly_coincident_times(spread, lam):
    rng = np.random.default_rng(5)
    n = 30
    t = _times(rng, n, spread)
    y = np.sin(t)[:, None] + 0.1 * rng.standard_normal((n, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.AccuracyWarning)
        fast, slow = _pair((1,), t, y, None, lam)
    s = np.linspace(t[0], t[-1], 501)
    assert _rel(fast(s), slow(s)) <= 1e-12 * spread
    assert _rel(fast.tangent_vectors, slow.tangent_vectors) <= 1e-12 * spread
    if lam == 0:
        assert _rel(fast(t), y) <= 1e-13 * max(1.0, spread * 1e-3)


def test_arrays_built_on_first_use_and_evaluation_unchanged(tmp_path):
    rng = np.random.default_rng(6)
    n = 25
    t = _times(rng, n)
    y = rng.standard_normal((n, 3))
    curve = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.1, method="blend")
    s = np.linspace(t[0] - 1, t[-1] + 1, 401)
    before = [curve(s, nu=nu, extrapolate=True) for nu in (0, 1, 2)]
    if kernels.kernels_enabled():
        assert "_tv" not in curve.__dict__ and "_left" not in curve.__dict__
    copied = pickle.loads(pickle.dumps(curve))
    shallow = copy.deepcopy(curve)
    assert curve.tangent_vectors.shape == (6 * (n - 2) + 8, 3)
    assert "_tv" in curve.__dict__ and "_left" in curve.__dict__
    for nu in (0, 1, 2):       # the arrays evaluate to the same bits as the controls
        assert np.array_equal(curve(s, nu=nu, extrapolate=True), before[nu])
        assert np.array_equal(copied(s, nu=nu, extrapolate=True), before[nu])
        assert np.array_equal(shallow(s, nu=nu, extrapolate=True), before[nu])
    assert np.array_equal(copied.tangent_vectors, curve.tangent_vectors)
    fresh = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.1, method="blend")
    manifit.save(fresh, tmp_path / "c.npz")                  # builds the arrays for the file
    back = manifit.load(tmp_path / "c.npz")
    assert "_euclid_x" not in back.__dict__
    for nu in (0, 1, 2):
        assert np.array_equal(back(s, nu=nu, extrapolate=True), before[nu])
    with pytest.raises(AttributeError):
        curve.no_such_attribute


def test_kernels_against_the_numpy_path():
    rng = np.random.default_rng(8)
    n = 60
    t = _times(rng, n)
    y = rng.standard_normal((n, 2, 3))
    s = np.linspace(t[0], t[-1], 333)
    for lam in (0.0, 0.3, 1e4):
        fast = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=lam, method="blend")
        old = kernels.set_kernels(False)
        try:
            ref = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=lam, method="blend")
            ref_s = ref(s)
            late = fast(s)                      # kernels switched off after the fit
        finally:
            kernels.set_kernels(old)
        assert "_euclid_x" not in ref.__dict__
        assert _rel(fast(s), ref_s) <= 1e-13
        assert np.array_equal(late, fast(s))
        assert _rel(fast.tangent_vectors, ref.tangent_vectors) <= 1e-13


def test_only_the_exact_type_takes_the_direct_path():
    rng = np.random.default_rng(9)
    t = _times(rng, 8)
    y = rng.standard_normal((8, 2))
    counted = manifit.CountingManifold(Euclidean(2))
    curve = manifit.make_smoothing_spline(counted, t, y, lam=0.1, method="blend")
    assert "_euclid_x" not in curve.__dict__
    assert counted.counts["log"] > 0
    sub = manifit.make_smoothing_spline(General(2), t, y, lam=0.1, method="blend")
    assert "_euclid_x" not in sub.__dict__


def test_overflow_is_a_clear_error():
    t = np.array([0.0, 1e-3, 2e-3, 1.0, 2.0])
    y = np.array([[0.0], [1e306], [-1e306], [0.0], [1e306]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", manifit.AccuracyWarning)
        for M in (Euclidean(1), General(1)):
            with pytest.raises(ValueError, match="floating-point range"):
                manifit.make_interp_spline(M, t, y, method="blend")


def test_unrolled_on_euclidean_matches_the_blend():
    rng = np.random.default_rng(10)
    n = 20
    t = _times(rng, n)
    y = rng.standard_normal((n, 3))
    s = np.linspace(t[0], t[-1], 101)
    for lam in (0.0, 0.2):
        blend = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=lam, method="blend")
        unrolled = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=lam, method="unrolled")
        assert _rel(unrolled(s), blend(s)) <= 1e-12


def test_parallel_evaluation_is_the_serial_one(tmp_path):
    rng = np.random.default_rng(11)
    n = 300
    t = _times(rng, n)
    y = rng.standard_normal((n, 3))
    curve = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.5, method="blend")
    s = np.linspace(t[0], t[-1], 100_003)
    many = curve(s)
    previous = kernels._STATE["threads"]
    kernels.set_kernels(threads=1)
    try:
        one = curve(s)
    finally:
        kernels._STATE["threads"] = previous
    assert np.array_equal(many, one)
    manifit.save(curve, tmp_path / "c.npz")      # evaluated from the arrays
    assert np.array_equal(manifit.load(tmp_path / "c.npz")(s), many)


def test_direct_call_is_the_general_call(tmp_path):
    rng = np.random.default_rng(12)
    n = 50
    t = _times(rng, n)
    y = rng.standard_normal((n, 2, 3))
    curve = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.2, method="blend")
    general = manifit.ManifoldCurve.__call__
    samples = [np.linspace(t[0], t[-1], 2001), rng.uniform(t[0], t[-1], (7, 9)), t,
               float(t[3]), [t[0], t[-1]], np.arange(11, 30), rng.permutation(t)]
    for s in samples:
        assert np.array_equal(curve(s), general(curve, s))
        assert np.shape(curve(s)) == np.shape(s) + (2, 3)
    far = np.linspace(t[0] - 5, t[-1] + 5, 301)
    assert np.array_equal(curve(far, extrapolate=True), general(curve, far, extrapolate=True))
    for bad in (far, [np.nan], [np.inf, 0.0]):          # the general messages
        with pytest.raises(ValueError) as direct:
            curve(bad)
        with pytest.raises(ValueError) as ref:
            general(curve, bad)
        assert str(direct.value) == str(ref.value)
    manifit.save(curve, tmp_path / "c.npz")
    back = manifit.load(tmp_path / "c.npz")
    assert np.array_equal(back(samples[0]), curve(samples[0]))
    assert np.array_equal(back(samples[0]), general(back, samples[0]))


@pytest.mark.parametrize("method", ["blend", "unrolled", "bezier", "bezier-midpoint", "tangent"])
def test_many_time_derivatives_equal_the_per_time_path(method):
    """At least one time per segment: the derivatives of the cubic segments by
    SciPy's PPoly; fewer: per time.  The two agree, batches, extrapolation and
    the shape of `s` included."""
    rng = np.random.default_rng(11)
    n = 12
    t = np.cumsum(rng.uniform(0.2, 1.5, n))
    y = rng.standard_normal((n, 2, 3))
    c = manifit.make_smoothing_spline(Euclidean(3), t, y, lam=0.1, method=method)
    s = np.concatenate([rng.uniform(t[0] - 1, t[-1] + 1, 40), t])
    for nu in (1, 2):
        many = c(s.reshape(-1, 2), nu, extrapolate=True)
        few = np.stack([c(s[i:i + 2], nu, extrapolate=True) for i in range(0, len(s), 2)])
        assert many.shape == (len(s) // 2, 2, 2, 3)
        assert _rel(many, few) <= 1e-11
    with pytest.raises(ValueError, match=r"domain .* s.flat\[2\]"):
        c(s, 1)
    bad = s.copy()
    bad[5] = np.nan
    with pytest.raises(ValueError, match=r"finite; s.flat\[5\] = nan"):
        c(bad, 2, extrapolate=True)


def test_many_time_derivatives_against_cubicspline():
    rng = np.random.default_rng(12)
    t = _times(rng, 300)
    y = rng.standard_normal((300, 3))
    ref = CubicSpline(t, y, bc_type="natural")
    c = manifit.make_interp_spline(Euclidean(3), t, y, method="blend")
    s = np.sort(rng.uniform(t[0], t[-1], 5000))
    for nu in (1, 2):
        assert _rel(c(s, nu), ref(s, nu)) <= 1e-9
