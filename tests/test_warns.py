"""Every warning a public function raises is named under its docstring's Warns.

Each public function that fits, selects or scores is run on data made to trigger
each of manifit's warnings: antipodal data (``CutLocusWarning``), directions going
twice round a great circle and the circle of the paper's Section 7.1
(``BranchWarning``), nearly coincident times (``AccuracyWarning``), and iterations
cut short (``UnrollingConvergenceWarning``; ``VariationalConvergenceWarning``, at
``lam = 0`` across a 1e-7 gap).
The manifit warnings each function raises must be exactly those its Warns section
names: none missing, none listed that it cannot raise here.
"""

import inspect
import re
import warnings

import numpy as np
import pytest

import manifit
from manifit.manifolds import Sphere


def _scenarios():
    t = np.arange(6.0)
    y = np.stack([np.cos(t / 3), np.sin(t / 3), 0.1 * np.cos(t)], -1)
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    far = y.copy()
    far[3] = -far[0]                                   # far apart, weights that matter
    near = y.copy()
    near[2] = -near[1]                                 # antipodal neighbours on the chain
    t2 = np.arange(20.0)
    a = 4 * np.pi * t2 / 19                            # twice round a great circle
    a1 = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
    return {
        "plain": (Sphere(2), t, y),
        "antipodal": (Sphere(2), t, far),
        "antipodal-neighbours": (Sphere(2), t, near),
        "twice-round": (Sphere(2), t2, np.stack([np.cos(a), np.sin(a), 0 * a], -1)),
        "coincident": (Sphere(2), np.array([0.0, 1e-10, 1.0, 2.0, 3.0, 4.0]), y),
        # interpolation across a 1e-7 gap: the default's iteration stops short
        "close": (Sphere(2), np.array([0.0, 1e-7, 1.0, 2.0, 3.0, 4.0]), y),
        "circle": (Sphere(1), np.arange(5.0), np.stack([np.cos(a1), np.sin(a1)], -1)),
    }


def _dask(func):
    da = pytest.importorskip("dask.array")

    def call(M, t, y, **kw):
        yy = da.from_array(y[:, None], chunks=(len(t), 1) + y.shape[1:])
        out = func(M, t, yy, **kw) if func is manifit.dask.fit else func(M, t, yy, t, **kw)
        return out.tangent_vectors if func is manifit.dask.fit else out.compute()
    return call


def _calls():
    """(public name, the function, calls(M, t, y) that exercise its options)."""
    import manifit.dask

    # Every method at a fixed lam; the searches of lam=None with the methods whose
    # search differs (the long variational searches only where they add a path).
    methods = list(manifit.METHODS)
    fits = [lambda M, t, y, m=m, lam=lam: manifit.make_smoothing_spline(M, t, y, lam=lam,
                                                                       method=m)
            for m in methods for lam in ((0.1, 0.0) if m == "variational" else (0.1, None))]
    searches = [("developed", m) for m in methods] + [("refit", "blend"), ("refit", "unrolled")]
    return [
        ("manifit.make_smoothing_spline", manifit.make_smoothing_spline, fits),
        ("manifit.make_interp_spline", manifit.make_interp_spline,
         [lambda M, t, y, m=m: manifit.make_interp_spline(M, t, y, method=m) for m in methods]),
        ("manifit.select_lam", manifit.select_lam,
         [lambda M, t, y, m=m, s=s: manifit.select_lam(M, t, y, method=m, lam_search=s)
          for s, m in searches]
         # the default's fits down to lam = 0 (where its iteration can stop short)
         + [lambda M, t, y: manifit.select_lam(M, t, y, lams=[0.0, 1.0])]),
        ("manifit.cross_validate", manifit.cross_validate,
         [lambda M, t, y, m=m, s=s: manifit.cross_validate(M, t, y, lams=[0.01, 1.0], method=m,
                                                           lam_search=s)
          for s, m in searches + [("refit", "variational")]]
         + [lambda M, t, y: manifit.cross_validate(M, t, y, lams=[0.0, 1.0])]),
        ("manifit.hat_diagonal", manifit.hat_diagonal,
         [lambda M, t, y: manifit.hat_diagonal(t, None, 0.1)]),
        ("manifit.fit_unrolled", manifit.fit_unrolled,
         [lambda M, t, y: manifit.fit_unrolled(M, t, y, lam=0.1),
          lambda M, t, y: manifit.fit_unrolled(M, t, y, lam=0.0),
          lambda M, t, y: manifit.fit_unrolled(M, t, y, lam=None),
          lambda M, t, y: manifit.fit_unrolled(M, t, y, lam=0.1, passes=None, tol=0.0)]),
        ("manifit.fit_variational", manifit.fit_variational,
         [lambda M, t, y: manifit.fit_variational(M, t, y, lam=0.1),
          lambda M, t, y: manifit.fit_variational(M, t, y, lam=0.1, max_iter=1),
          lambda M, t, y: manifit.fit_variational(M, t, y, lam=None)]),
        ("manifit.geodesic_regression", manifit.geodesic_regression,
         [lambda M, t, y: manifit.geodesic_regression(M, t, y),
          lambda M, t, y: manifit.geodesic_regression(M, t, y, max_iter=1)]),
        ("manifit.dask.fit", manifit.dask.fit,
         [lambda M, t, y, m=m, lam=lam: _dask(manifit.dask.fit)(M, t, y, lam=lam, method=m)
          for m, lam in (("blend", 0.1), ("variational", 0.1), ("variational", 0.0))]),
        ("manifit.dask.resample", manifit.dask.resample,
         [lambda M, t, y, m=m, lam=lam: _dask(manifit.dask.resample)(M, t, y, lam=lam, method=m)
          for m, lam in (("blend", None), ("variational", 0.1), ("variational", 0.0))]),
    ]


_WARNS = re.compile(r"^Warns\n-{3,}\n(.*?)(?:\n\n[A-Z][A-Za-z ]*\n-{3,}\n|\Z)", re.S | re.M)


def documented(func):
    """The warning classes named in the Warns section of `func`'s docstring."""
    m = _WARNS.search(inspect.getdoc(func) or "")
    if m is None:
        return set()
    names = set()
    for line in m.group(1).splitlines():
        if line and not line[0].isspace():
            names.update(n.strip() for n in line.split(","))
    return names


def raised(call, scenarios):
    names = set()
    for M, t, y in scenarios.values():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                call(M, t, y)
            except (ValueError, TypeError):     # the method refuses these data
                continue
        names.update(w.category.__name__ for w in caught
                     if issubclass(w.category, manifit.ManifitWarning))
    return names


@pytest.mark.parametrize("name, func, calls", _calls(), ids=lambda x: x if isinstance(x, str)
                         else "")
def test_warns_section_names_what_the_function_raises(name, func, calls):
    scenarios = _scenarios()
    got = set().union(*(raised(call, scenarios) for call in calls))
    doc = documented(func)
    classes = {n for n in doc if isinstance(getattr(manifit, n, None), type)}
    assert doc == classes, f"{name}: Warns names what is not a manifit warning: {doc - classes}"
    assert got <= doc, f"{name} raises {sorted(got - doc)} without a Warns entry"
    assert doc <= got, f"{name} documents {sorted(doc - got)}, not raised on these data"


def test_the_warns_parser():
    def f():
        """Do.

        Warns
        -----
        CutLocusWarning, BranchWarning
            As elsewhere.
        AccuracyWarning
            When it must.

        See Also
        --------
        g
        """
    assert documented(f) == {"CutLocusWarning", "BranchWarning", "AccuracyWarning"}
    assert documented(test_the_warns_parser) == set()
