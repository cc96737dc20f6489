"""Manifold specs and curve files: exact round trips, clear errors, no code from files."""

import json
import os
import zipfile

import numpy as np
import pytest

import manifit
from manifit import manifolds
from manifit.apps.io import FORMAT_VERSION, load, save
from manifit.apps.specs import available_specs, manifold_from_spec, spec_help, spec_of
from manifit.manifolds import SO, Euclidean, Sphere

METHODS = ["blend", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent"]

SPECS = ["euclidean:3", "euclidean:2,2", "sphere:1", "sphere:2", "so3", "so:4", "spd:3",
         "spd:2,metric=log-euclidean", "grassmann:5,2", "fixedrankpsd:10,2", "se3",
         "quaternions", "hyperbolic:2", "kendall:5,2", "product(sphere:2; euclidean:3)"]
_CLASS = {"spd": "SPD", "grassmann": "Grassmann", "fixedrankpsd": "FixedRankPSD",
          "se3": "SE3", "quaternions": "Quaternions", "hyperbolic": "Hyperbolic",
          "kendall": "Kendall", "product": "Product"}


def _needs(spec):
    name = spec.split(":")[0].split("(")[0]
    cls = _CLASS.get(name)
    if cls is not None and getattr(manifolds, cls, None) is None:
        pytest.skip(f"manifit.manifolds has no {cls} yet")


# ------------------------------------------------------------------- specs
@pytest.mark.parametrize("spec", SPECS)
def test_spec_round_trip(spec):
    _needs(spec)
    M = manifold_from_spec(spec)
    assert spec_of(M) == spec
    assert manifold_from_spec(spec_of(M)) == M


@pytest.mark.parametrize("alias, canonical", [
    ("SO3", "so3"), ("so:3", "so3"), ("circle", "sphere:1"), (" Sphere : 2 ", "sphere:2"),
    ("r:3", "euclidean:3"), ("so2", "so:2")])
def test_spec_aliases(alias, canonical):
    assert spec_of(manifold_from_spec(alias)) == canonical


@pytest.mark.parametrize("spec, match", [
    ("", "it is empty"), ("foo:3", "unknown name 'foo'"), ("sphere", "takes 1 integer"),
    ("sphere:a", "'a' is not an integer"), ("euclidean", "at least one size"),
    ("grassmann:5", "takes 2 integer"), ("sphere:0", "valid arguments for sphere"),
    ("grassmann:2,5", "valid arguments for grassmann"), ("circle:2", "takes no arguments"),
    ("spd:3,metric=bogus", "valid arguments for spd"), ("product(", "unbalanced parentheses"),
    ("product(sphere:2;)", "factors separated")])
def test_spec_errors_name_the_spec(spec, match):
    with pytest.raises(ValueError, match=match) as info:
        manifold_from_spec(spec)
    assert "spec" in str(info.value)


def test_spec_type_errors():
    with pytest.raises(TypeError, match="`spec` must be a string"):
        manifold_from_spec(3)
    assert manifold_from_spec(Sphere(2)) == Sphere(2)          # a manifold passes through


def test_spec_of_unnamed_manifold():
    class Flat:
        point_shape = (2,)

        def exp(self, p, v):
            return p + v

        def log(self, p, q):
            return q - p

    with pytest.raises(ValueError, match="`M` must be a manifold of manifit.manifolds"):
        spec_of(manifolds.as_manifold(Flat()))
    assert spec_of(manifit.CountingManifold(SO(3))) == "so3"


def test_spec_help_lists_every_family():
    text = spec_help()
    for syntax, _, _ in available_specs():
        assert syntax in text
    assert "so:N" in text and "sphere:N" in text


# ------------------------------------------------------------- curve files
def _data(M, rng, n=6, batch=(), scale=1.0):
    p = M.random_point(rng, batch)
    v = M.random_tangent(p, rng, scale)
    s = np.linspace(0, 1, n).reshape((n,) + (1,) * (len(batch) + M.point_ndim))
    return M.exp(np.broadcast_to(p, (n,) + p.shape), s * v)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("M", [Sphere(2), SO(3), Euclidean(2, 2)], ids=repr)
def test_save_load_exact(tmp_path, M, method):
    rng = np.random.default_rng(0)
    t = np.array([0.0, 0.7, 1.5, 2.0, 3.1, 4.0])
    curve = manifit.make_smoothing_spline(M, t, _data(M, rng), lam=0.05, method=method)
    path = tmp_path / "c.npz"
    save(curve, path)
    back = load(path)
    assert type(back) is type(curve) and back.method == curve.method
    assert back.lam == curve.lam and back.manifold == M
    assert np.array_equal(back.t, curve.t)
    assert np.array_equal(back.tangent_vectors, curve.tangent_vectors)
    assert np.array_equal(back.reference_index, curve.reference_index)
    s = np.linspace(-0.5, 4.5, 301)
    for nu in (0, 1, 2):
        assert np.array_equal(back(s, nu=nu, extrapolate=True), curve(s, nu=nu, extrapolate=True))
    assert np.array_equal(back.control_points(2), curve.control_points(2))


def test_save_load_exact_batch_and_unwrap(tmp_path):
    rng = np.random.default_rng(1)
    M = Sphere(2)
    t = np.arange(5.0)
    curve = manifit.make_smoothing_spline(M, t, _data(M, rng, 5, (2, 3)), lam=0.1, method="blend")
    save(curve, tmp_path / "b.npz")
    back = load(tmp_path / "b.npz")
    assert back.batch_shape == (2, 3)
    s = np.linspace(0, 4, 97)
    assert np.array_equal(back(s), curve(s))
    a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
    circ = manifit.make_smoothing_spline(Sphere(1), t, np.stack([np.cos(a), np.sin(a)], -1),
                                         lam=1e-8, method="unwrap")
    save(circ, tmp_path / "u.npz")
    back = load(tmp_path / "u.npz")
    assert np.array_equal(back(s, nu=2), circ(s, nu=2))
    assert np.array_equal(back.angles, circ.angles)


@pytest.mark.parametrize("spec", ["spd:2", "grassmann:4,2", "se3", "quaternions",
                                  "hyperbolic:2", "kendall:4,2", "fixedrankpsd:5,2"])
def test_save_load_other_manifolds(tmp_path, spec):
    _needs(spec)
    M = manifold_from_spec(spec)
    y = _data(M, np.random.default_rng(2), 5, scale=0.2)
    curve = manifit.make_smoothing_spline(M, np.arange(5.0), y, lam=0.1, method="blend")
    save(curve, tmp_path / "c.npz")
    s = np.linspace(0, 4, 41)
    assert np.array_equal(load(tmp_path / "c.npz")(s), curve(s))


def test_file_is_plain_npz_with_manifest(tmp_path):
    curve = manifit.make_smoothing_spline(SO(3), np.arange(4.0),
                                          _data(SO(3), np.random.default_rng(3), 4), lam=1e-3, method="blend")
    path = tmp_path / "curve.data"            # any name: no suffix is added
    save(curve, path)
    assert os.path.exists(path) and not os.path.exists(str(path) + ".npz")
    with np.load(path, allow_pickle=False) as z:
        man = json.loads(str(z["manifest"]))
        assert np.array_equal(z["t"], curve.t)
        assert all(f.startswith("state/") or f in ("manifest", "t") for f in z.files)
    assert man["format"] == "manifit-curve" and man["version"] == FORMAT_VERSION == 1
    assert man["manifold"] == "so3" and man["method"] == "blend"
    assert man["class"] == "BlendedCubicSpline" and man["lam"] == 1e-3


def test_load_with_manifold_override(tmp_path):
    M = Sphere(2)
    curve = manifit.make_smoothing_spline(M, np.arange(5.0), _data(M, np.random.default_rng(4), 5),
                                          lam=0.1, method="blend")
    save(curve, tmp_path / "c.npz")
    CM = manifit.CountingManifold(M)
    back = load(tmp_path / "c.npz", manifold=CM)
    CM.reset()
    back(np.linspace(0, 4, 10))
    assert CM.counts == {"exp": 30, "log": 10}


def _rewrite(path, out, edit_manifest=None, drop=None, extra=None):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if k != drop}
    if edit_manifest is not None:
        man = json.loads(str(arrays["manifest"]))
        edit_manifest(man)
        arrays["manifest"] = np.array(json.dumps(man))
    arrays.update(extra or {})
    with open(out, "wb") as f:
        np.savez(f, **arrays)
    return out


@pytest.fixture
def saved(tmp_path):
    M = Sphere(2)
    curve = manifit.make_smoothing_spline(M, np.arange(5.0), _data(M, np.random.default_rng(5), 5),
                                          lam=0.1, method="blend")
    save(curve, tmp_path / "good.npz")
    return tmp_path / "good.npz"


def test_newer_version_is_a_clear_error(saved, tmp_path):
    bad = _rewrite(saved, tmp_path / "new.npz",
                   lambda m: m.update(version=FORMAT_VERSION + 1, manifit_version="9.0"))
    with pytest.raises(ValueError, match=r"format version <= 1; .*has version 2 .*upgrade"):
        load(bad)


@pytest.mark.parametrize("case, match", [
    ("garbage", "is not an .npz archive"),
    ("truncated", "damaged or truncated"),
    ("npy", "is not an .npz archive"),
    ("no_manifest", "has no manifest"),
    ("bad_json", "unreadable manifest"),
    ("wrong_tag", "wrong format tag"),
    ("bad_version", "invalid format version"),
    ("unknown_class", "unknown curve class 'Evil'"),
    ("missing_array", "lacks the array 'state/_tv'"),
    ("unknown_manifold", "must name a manifold this installation provides"),
    ("inconsistent", "lacks the array 'state/_left'"),
    ("pickled", "dtype object"),
])
def test_damaged_files_are_clear_errors(saved, tmp_path, case, match):
    out = tmp_path / f"{case}.npz"
    if case == "garbage":
        out.write_bytes(b"not a curve at all")
    elif case == "truncated":
        out.write_bytes(saved.read_bytes()[:200])
    elif case == "npy":
        np.save(tmp_path / "a.npy", np.zeros(3))
        out = tmp_path / "a.npy"
    elif case == "no_manifest":
        _rewrite(saved, out, drop="manifest")
    elif case == "bad_json":
        _rewrite(saved, out, extra={"manifest": np.array("{not json")})
    elif case == "wrong_tag":
        _rewrite(saved, out, lambda m: m.update(format="other"))
    elif case == "bad_version":
        _rewrite(saved, out, lambda m: m.update(version="1"))
    elif case == "unknown_class":
        _rewrite(saved, out, lambda m: m.update({"class": "Evil"}))
    elif case == "missing_array":
        _rewrite(saved, out, drop="state/_tv")
    elif case == "unknown_manifold":
        _rewrite(saved, out, lambda m: m.update(manifold="torus:2"))
    elif case == "inconsistent":
        _rewrite(saved, out, lambda m: m.update(arrays=[a for a in m["arrays"] if a != "_left"]),
                 drop="state/_left")
    elif case == "pickled":
        _rewrite(saved, out, extra={"state/_tv": np.array([object()], dtype=object)})
    with pytest.raises(ValueError, match=match) as info:
        load(out)
    assert "`path` must" in str(info.value)


def test_pickled_payload_never_runs(saved, tmp_path):
    """An object array in the archive would need unpickling; load refuses it."""
    ran = tmp_path / "ran"

    class Boom:
        def __reduce__(self):
            return (open, (str(ran), "w"))

    out = _rewrite(saved, tmp_path / "evil.npz",
                   extra={"state/_tv": np.array([Boom()], dtype=object)})
    with pytest.raises(ValueError):
        load(out)
    assert not ran.exists()
    assert zipfile.is_zipfile(out)


def test_save_errors(tmp_path):
    with pytest.raises(TypeError, match="`curve` must be a manifit curve"):
        save(np.zeros(3), tmp_path / "x.npz")

    class Flat:
        point_shape = (2,)

        def exp(self, p, v):
            return p + v

        def log(self, p, q):
            return q - p

    c = manifit.make_smoothing_spline(Flat(), np.arange(3.0), np.zeros((3, 2)), lam=0.1, method="blend")
    with pytest.raises(ValueError, match="`curve` must lie on a manifold of manifit.manifolds"):
        save(c, tmp_path / "x.npz")
    assert not os.path.exists(tmp_path / "x.npz")


def test_load_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        load(tmp_path / "nope.npz")
