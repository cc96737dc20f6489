"""Curve files validated on load for every curve class: control points on the
manifold, shapes (``_knots`` / ``_velocities`` one element short), tangent vectors
tangent and of a size whose squared norm stays in floating-point range (relative to
the manifold's scale), while legitimate extremes (1e300 translations on SE3) load."""

import io
import json
import warnings

import numpy as np
import pytest

import manifit
from manifit.manifolds import SE3, SO, Euclidean, Sphere

_METHODS = ["blend", "bezier", "bezier-midpoint", "bl1", "bl2", "tangent", "unrolled",
            "variational"]


def _curve(method, M=Sphere(2)):
    rng = np.random.default_rng(4)
    y = M.projection(np.array([0, 0, 1.0]) + 0.3 * rng.standard_normal((6, 3))) \
        if isinstance(M, Sphere) else M.random_point(rng, 6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return manifit.make_smoothing_spline(M, np.arange(6.0), y, lam=0.1, method=method)


def _edited(curve, edit):
    """The curve file of `curve` with the state array edited by `edit(arrays)`."""
    buf = io.BytesIO()
    manifit.save(curve, buf)
    with np.load(io.BytesIO(buf.getvalue()), allow_pickle=False) as z:
        a = {k: z[k] for k in z.files}
    edit(a)
    man = json.loads(str(a["manifest"]))
    man["arrays"] = sorted(k[len("state/"):] for k in a if k.startswith("state/"))
    a["manifest"] = np.array(json.dumps(man))
    out = io.BytesIO()
    np.savez_compressed(out, **a)
    return io.BytesIO(out.getvalue())


@pytest.mark.parametrize("method", _METHODS)
def test_every_class_round_trips_and_refuses_scaled_points(method):
    curve = _curve(method)
    s = np.linspace(0, 5, 11)
    back = manifit.load(_edited(curve, lambda a: None))
    np.testing.assert_array_equal(back(s), curve(s))
    key = {"bezier": "state/_ctrl", "bezier-midpoint": "state/_ctrl", "tangent": "state/_ref",
           "variational": "state/_ctrl"}.get(method, "state/_d")

    def scale(a):
        a[key] = a[key] * 1.5
    with pytest.raises(manifit.CurveFileError, match=rf"has a point off Sphere\(2\) in "
                                                     rf"'{key}'"):
        manifit.load(_edited(curve, scale))


def test_variational_file_checked_as_its_class():
    curve = _curve("variational", SO(3))

    def scale(a):
        a["state/_ctrl"] = a["state/_ctrl"] * 1.5
    with pytest.raises(manifit.CurveFileError, match=r"has a point off SO\(3\) in 'state/_ctrl'"):
        manifit.load(_edited(curve, scale))
    for key in ("_knots", "_velocities"):
        def short(a, key=key):
            a["state/" + key] = a["state/" + key][:-1]
        with pytest.raises(manifit.CurveFileError, match=rf"'state/{key}' of shape \(5, 3, 3\), "
                                                         r"expected \(6, 3, 3\)"):
            manifit.load(_edited(curve, short))

    def untangent(a):
        a["state/_velocities"] = a["state/_velocities"] + np.eye(3)
    with pytest.raises(manifit.CurveFileError, match=r"'state/_velocities' that are not tangent"):
        manifit.load(_edited(curve, untangent))


@pytest.mark.parametrize("value", [1e300, 1e200])
def test_huge_tangent_vectors_are_refused(value):
    curve = _curve("blend")

    def huge(a):
        left = a["state/_left"]
        p = a["state/_d"][:-1, None]
        a["state/_left"] = left / np.linalg.norm(left, axis=-1, keepdims=True) * value \
            - np.sum(left / np.linalg.norm(left, axis=-1, keepdims=True) * value * p, -1,
                     keepdims=True) * p
    with pytest.raises(manifit.CurveFileError, match=r"'state/_left' (of ([\d.e+]+|inf) injectivity "
                                                     r"radii|that are not tangent)"):
        manifit.load(_edited(curve, huge))


def test_legitimate_extremes_load():
    """SE3 with translations of 1e300 (the translation block is Euclidean: no bound),
    Euclidean data of 1e200."""
    t = np.arange(6.0)
    rng = np.random.default_rng(0)
    g = SE3().random_point(rng, 6)
    g[:, :3, 3] *= 1e300
    for M, y in ((SE3(), g), (Euclidean(2), 1e200 * rng.standard_normal((6, 2)))):
        curve = manifit.make_smoothing_spline(M, t, y, lam=0.0, method="blend")
        buf = io.BytesIO()
        manifit.save(curve, buf)
        back = manifit.load(io.BytesIO(buf.getvalue()))
        np.testing.assert_array_equal(back(t), curve(t))
