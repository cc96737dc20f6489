"""Bad input gets a clear error naming the argument (one test per branch)."""

import numpy as np
import pytest

import manifit
from manifit.manifolds import SO, Euclidean, Sphere

S2 = Sphere(2)
T = np.arange(4.0)
Y = S2.projection(np.random.default_rng(0).standard_normal((4, 3)))


def fit(**kw):
    args = dict(M=S2, t=T, y=Y, lam=0.1)
    args.update(kw)
    return manifit.make_smoothing_spline(args.pop("M"), args.pop("t"), args.pop("y"), **args)


@pytest.mark.parametrize("t, match", [
    ([0.0, 1.0, 1.0, 2.0], r"`t` must be strictly increasing; t\[1\] = 1.0 >= t\[2\] = 1.0"),
    ([0.0, 2.0, 1.0, 3.0], r"`t` must be strictly increasing; t\[1\] = 2.0 >= t\[2\] = 1.0"),
    ([0.0, np.nan, 1.0, 3.0], r"`t` must be finite; t\[1\] = nan"),
    ([0.0, 1.0, 2.0, np.inf], r"`t` must be finite; t\[3\] = inf"),
    ([[0.0, 1.0, 2.0, 3.0]], r"`t` must be 1-D"),
    ([0.0], r"`t` must have at least 2 entries"),
])
def test_bad_times(t, match):
    with pytest.raises(ValueError, match=match):
        fit(t=t, y=Y[: np.size(t)] if np.ndim(t) == 1 else Y)


def test_times_of_wrong_type():
    with pytest.raises(TypeError, match="`t` must be array_like of real numbers"):
        fit(t="0123")
    with pytest.raises(TypeError, match="`t` must be real"):
        fit(t=T + 1j)


def test_data_shape_mismatch():
    with pytest.raises(ValueError, match=r"`y` must have shape \(n, \*batch, \*point_shape\) = "
                                         r"\(4, \.\.\., 3\).*y.shape = \(3, 3\)"):
        fit(y=Y[:3])
    with pytest.raises(ValueError, match=r"y.shape = \(4, 2\)"):
        fit(y=Y[:, :2])


def test_data_not_finite_names_the_index():
    y = Y.copy()
    y[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"`y` must be finite; y\[2\] contains NaN or inf"):
        fit(y=y)
    yb = np.stack([Y, Y], axis=1)
    yb[3, 1, 0] = np.inf
    with pytest.raises(ValueError, match=r"y\[3, 1\] contains NaN or inf"):
        fit(y=yb)


def test_data_off_the_manifold():
    y = Y.copy()
    y[1] *= 1.01
    with pytest.raises(ValueError, match=r"`y` must lie on Sphere\(2\).*y\[1\] does not"):
        fit(y=y)
    R = np.stack([np.eye(3)] * 3)
    R[2] = np.diag([1.0, 1.0, -1.0])                 # orthogonal but det = -1
    with pytest.raises(ValueError, match=r"y\[2\] does not"):
        manifit.make_smoothing_spline(SO(3), [0, 1, 2], R, lam=0.0)


def test_data_of_wrong_type():
    with pytest.raises(TypeError, match="`y` must be array_like of real numbers"):
        fit(y=[["a", "b", "c"]] * 4)


@pytest.mark.parametrize("w, match", [
    ([1.0, 1.0, 0.0, 1.0], r"`w` must be finite and > 0; w\[2\] = 0.0"),
    ([1.0, -1.0, 1.0, 1.0], r"`w` must be finite and > 0; w\[1\] = -1.0"),
    ([1.0, 1.0, 1.0, np.nan], r"w\[3\] = nan"),
    ([1.0, 1.0], r"`w` must have shape \(4,\)"),
])
def test_bad_weights(w, match):
    with pytest.raises(ValueError, match=match):
        fit(w=w)


@pytest.mark.parametrize("lam, err, match", [
    (-1e-3, ValueError, r"`lam` must be >= 0; got lam = -0.001"),
    (np.nan, ValueError, r"`lam` must be >= 0; got lam = nan"),
    ("0.1", TypeError, r"`lam` must be a real number; got str"),
    ([0.1, 0.2], TypeError, r"`lam` must be one number: one lam serves every curve of a "
                            r"batch .* shape \(2,\)\.  Fit the curves .* one by one"),
    (np.array([[0.1, 0.2]]), TypeError, r"`lam` must be one number.*shape \(1, 2\)"),
    (True, TypeError, r"`lam` must be a real number; got bool"),
])
def test_bad_lam(lam, err, match):
    with pytest.raises(err, match=match):
        fit(lam=lam)


def test_lam_none_needs_five_points():
    with pytest.raises(ValueError, match=r"`t` must have at least 5 entries to choose `lam`"):
        fit(lam=None)


def test_bad_method():
    with pytest.raises(ValueError, match=r"`method` must be one of 'blend', .*got method = 'cubic'"):
        fit(method="cubic")
    with pytest.raises(TypeError, match=r"`method` must be a string"):
        fit(method=3)


def test_manifold_without_exp_log():
    with pytest.raises(TypeError, match=r"`M` must be a manifit Manifold or provide exp, log "
                                        r"and point_shape; 'object' lacks exp, log, point_shape"):
        fit(M=object())


def test_evaluation_outside_domain_and_bad_s():
    c = fit()
    with pytest.raises(ValueError, match=r"`s` must lie in the domain \[0.0, 3.0\].*s.flat\[1\] = 3.5"):
        c([1.0, 3.5])
    with pytest.raises(ValueError, match=r"`s` must lie in the domain"):
        c(-0.1, extrapolate=False)
    with pytest.raises(ValueError, match=r"`s` must be finite; s.flat\[0\] = nan"):
        c(np.nan)
    with pytest.raises(ValueError, match=r"`nu` must be 0, 1 or 2; got nu = 3"):
        c(1.0, nu=3)
    with pytest.raises(TypeError, match=r"`extrapolate` must be a bool or None"):
        c(1.0, extrapolate="yes")
    with pytest.raises(TypeError, match=r"`s` must be array_like of real numbers"):
        c("1.0")


def test_endpoint_fuzz_is_accepted():
    c = fit()
    out = c(3.0 + 1e-15)
    np.testing.assert_allclose(out, c(3.0), atol=1e-15)


def test_no_nan_in_output_for_valid_input():
    rng = np.random.default_rng(3)
    y = S2.projection(rng.standard_normal((6, 3)))     # spread data, far apart
    for method in manifit.METHODS:
        if method == "unwrap":
            continue
        c = manifit.make_smoothing_spline(S2, np.arange(6.0), y, lam=0.1, method=method)
        for nu in (0, 1, 2):
            assert np.all(np.isfinite(c(np.linspace(0, 5, 51), nu=nu)))


def test_euclidean_constructor_checks():
    with pytest.raises(ValueError, match="`shape` must have at least one dimension"):
        Euclidean()
    with pytest.raises(TypeError, match="`shape` must be integers"):
        Euclidean(2.5)
    with pytest.raises(ValueError, match="`n` must be >= 1"):
        Sphere(0)
    with pytest.raises(ValueError, match="`n` must be >= 2"):
        SO(1)
