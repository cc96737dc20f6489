r"""How ``method="variational"`` is solved: the start, the structure of the manifold,
the iteration (see :func:`manifit.fit_variational`).

* **Flat spaces**: the minimiser of (1) in :math:`\mathbb R^m` is the cubic smoothing
  spline, solved by the engine (a start that Gauss–Newton confirms in one step).
* **Products** (``SE3``, :class:`~manifit.manifolds.Product`): with the product
  metric every geodesic, logarithm and squared distance splits factor by factor,
  and so does objective (1) and its discrete form: each factor is fitted on its own
  and the controls joined.
* **SO(3)**: the Frobenius metric is 8 times the metric of the unit quaternions
  (the rotation angle is twice the quaternion angle, the Frobenius norm
  :math:`\sqrt2` times the angle), and its geodesics are the quaternion great
  circles to the nearer representative: the same minimiser, solved as a
  quaternion problem with the compiled kernels and turned back into matrices.
* **The start**: the unrolled blended spline's knot values and velocities.  Where
  its chain continued an edge past the cut locus (the long way round a closed
  geodesic), that is one reading of the data among two: the curve is also fitted
  from the short reading (the data with central differences of their principal
  logarithms), and the lower objective is kept, curve by curve.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._warnings import ManifitWarning
from ._variational_lm import Problem
from ._variational_solver import levenberg_marquardt

__all__ = ["solve", "START_UNROLLED_MAX"]

#: Largest number of data for which the iteration starts from the unrolled spline
#: (a linear-time fit; beyond, the data start keeps the memory bounded).
START_UNROLLED_MAX = 1_000_000
#: Fits of at most this many data (times x batch) take the NumPy path while the
#: compiled linearisation of their manifold is neither compiled in this process
#: nor in numba's disk cache: compiling it costs tens of seconds on a first use,
#: the NumPy path of such a fit well under a few seconds.
NUMPY_MAX = 256


def _ex(a, nd):
    a = np.asarray(a)
    return a.reshape(a.shape + (1,) * nd)


def hermite_points(M, t, p, v):
    """``r_i = exp(p_i, h_i v_i/3)`` (i < n), ``r_n = exp(p_n, -h_{n-1} v_n/3)``."""
    h = np.diff(t)
    a = np.concatenate([h, [-h[-1]]]) / 3.0
    return M.exp(p, _ex(a, p.ndim - 1) * v)


def velocities(M, t, p, r):
    """The knot velocities ``v_i = 3 log(p_i, r_i) / h_i`` of :func:`hermite_points`."""
    h = np.diff(t)
    a = 3.0 / np.concatenate([h, [-h[-1]]])
    return _ex(a, p.ndim - 1) * M.log(p, r)


def start_data(M, t, y):
    """Knots at the data, velocities by geodesic central differences (linear cost)."""
    nd = y.ndim - 1
    fwd = M.log(y[:-1], y[1:]) / _ex(np.diff(t), nd)              # (n, ...) at y[:-1]
    bwd = -M.log(y[1:], y[:-1]) / _ex(np.diff(t), nd)             # (n, ...) at y[1:]
    v = np.empty_like(y)
    v[0], v[-1] = fwd[0], bwd[-1]
    v[1:-1] = 0.5 * (fwd[1:] + bwd[:-1])
    return y.copy(), v


def start_unrolled(M, t, y, w, lam):
    """The unrolled spline's knot values and velocities, and which curves of the batch
    had an edge continued past the cut locus (shape ``y.shape[1:-point_ndim]``)."""
    from .blended import unrolled_spline

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ManifitWarning)
        c = unrolled_spline(M, t, y, w, lam)
    cont = np.asarray(c.continued_edges, dtype=bool)
    return c(t), c(t, nu=1), cont.any(axis=0) if cont.size else np.zeros(cont.shape[1:], bool)


def _iterate(M, t, yf, w, lam, p0, v0, max_iter):
    """``(prob, p, r, info)`` of the iteration from knots `p0` with velocities `v0`."""
    fixed = lam == 0
    if fixed:
        p0 = yf.copy()
    r0 = hermite_points(M, t, p0, v0)
    prob = Problem(M, t, yf, w, 1.0 if fixed else lam, fixed)
    p, r, info = levenberg_marquardt(prob, p0, r0, max_iter=max_iter)
    return prob, p, r, info


def _flat_minimiser(M, t, yf, w, lam, g, dg):
    """``(prob, p, r, info)`` of the smoothing spline with knot values `g` and slopes
    `dg` (rows of ``yf.reshape(n+1, -1)``): the exact minimiser in R^m, reported
    without a step or a linearisation.  Its objective is in closed form: the
    discrete one is exact on cubics (Gauss rule, central second differences), and
    the second derivative of each Hermite segment is linear, ``a`` to ``b``, with
    ``int |c''|^2 = h (|a|^2 + a.b + |b|^2) / 3``; its gradient is zero (a computed
    one would be rounding, and overflow with the objective for data near 1e300)."""
    fixed = lam == 0
    N = len(t)
    h = np.diff(t)[:, None, None]
    y = yf.reshape(N, yf.shape[1], int(np.prod(yf.shape[2:], dtype=np.int64)))
    gv, dv = g.reshape(y.shape), dg.reshape(y.shape)
    if fixed:
        gv = y
    with np.errstate(over="ignore", invalid="ignore"):
        d = (gv[1:] - gv[:-1]) / h
        a = (6 * d - 4 * dv[:-1] - 2 * dv[1:]) / h
        b = (-6 * d + 2 * dv[:-1] + 4 * dv[1:]) / h
        rough = np.sum(h * (a * a + a * b + b * b), axis=(0, 2)) / 3
        E = rough if fixed else lam * rough + np.sum(
            np.asarray(w, dtype=float)[:, None, None] * (y - gv) ** 2, axis=(0, 2))
    p, v = gv.reshape(yf.shape).copy(), dv.reshape(yf.shape)
    prob = Problem(M, t, yf, w, 1.0 if fixed else lam, fixed)
    zero = np.zeros(E.shape)
    info = {"objective": E, "gradient": zero, "gradient_norm": zero,
            "iterations": np.zeros(E.shape, dtype=int), "newton": np.zeros(E.shape, dtype=int),
            "converged": np.ones(E.shape, dtype=bool)}
    return prob, p, hermite_points(M, t, p, v), info


def _keep_lower(first, second, sel):
    """Per curve of the batch (the curves `sel` of `first` were refitted as `second`),
    the solution of lower objective."""
    prob, p, r, info = first
    _, p2, r2, info2 = second
    better = np.zeros(len(sel), dtype=bool)
    better[sel] = info2["objective"] < info["objective"][sel]
    idx = np.flatnonzero(sel)
    take = idx[better[sel]]
    if take.size:
        p, r = p.copy(), r.copy()
        p[:, take] = p2[:, better[sel]]
        r[:, take] = r2[:, better[sel]]
        info = {k: np.array(v, copy=True) for k, v in info.items()}
        for k in info:
            info[k][take] = info2[k][better[sel]]
    return prob, p, r, info


def solve(M, t, yf, w, lam, start=None, max_iter=100):
    """``(prob, p, r, info)``: the minimiser for data `yf` (shape ``(n+1, B, *ps)``) on a
    manifold without product structure (see :func:`split_solve` for the others)."""
    N = len(t)
    if M.is_flat and start is None:
        # the minimiser in R^m is the cubic smoothing spline: solved by the engine,
        # better conditioned than Gauss-Newton on the squared system
        from ..engine import smoothing_knots
        from ..engine._factor import knot_slopes

        g, gam = smoothing_knots(t, w, lam, yf.reshape(N, -1))
        return _flat_minimiser(M, t, yf, w, lam, g, knot_slopes(np.diff(t), g, gam))
    if start is None:
        start = "unrolled" if N <= START_UNROLLED_MAX else "data"
    cont = None
    if isinstance(start, str):
        if start not in ("unrolled", "data"):
            raise ValueError(f"`start` must be 'unrolled', 'data' or a tuple; got {start!r}.")
        if start == "unrolled":
            p0, v0, cont = start_unrolled(M, t, yf, w, lam)
        else:
            p0, v0 = start_data(M, t, yf)
    else:
        cont = getattr(start, "cont", None)
        p0, v0 = (np.asarray(a, dtype=float) for a in start)
    p0, v0 = p0.reshape(yf.shape), v0.reshape(yf.shape)
    out = _iterate(M, t, yf, w, lam, p0, v0, max_iter)
    if cont is not None and cont.any():
        # the unrolled chain went the long way round somewhere: the short way too
        sel = np.asarray(cont).reshape(-1)
        sub = yf[:, sel]
        p1, v1 = start_data(M, t, sub)
        out = _keep_lower(out, _iterate(M, t, sub, w, lam, p1, v1, max_iter), sel)
    return out


# ----------------------------------------------------------------- SO(3) as quaternions
def _qmul(a, b):
    """Hamilton products of quaternions ``(x, y, z, w)`` (broadcast)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def _conj(q):
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


class _QuaternionView:
    """SO(3) (Frobenius metric) solved on the unit quaternions: 8 times their metric,
    the same geodesics (see the module notes)."""

    factor = 8.0
    own_start = False          # starts from the unrolled spline on SO(3) itself

    def __init__(self):
        from ..manifolds import Quaternions

        self.Q = Quaternions()

    def points(self, R):
        from ..manifolds._quaternion import quaternion_from_matrix

        q = quaternion_from_matrix(R)
        return self.Q.sign_continuous(q)

    def near(self, q, ref):
        """Representatives of `q` nearest `ref`."""
        return np.where(np.sum(q * ref, axis=-1, keepdims=True) < 0, -q, q)

    def tangents(self, R, V, q):
        """SO(3) tangents ``V = R hat(omega)`` at `R` to quaternion tangents at `q`
        (``u = q (omega / 2, 0)``)."""
        m = np.swapaxes(R, -1, -2) @ V
        om = 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                             m[..., 1, 0] - m[..., 0, 1]], axis=-1)
        return _qmul(q, np.concatenate([0.5 * om, np.zeros(om.shape[:-1] + (1,))], axis=-1))

    def matrices(self, q):
        from ..manifolds._quaternion import matrix_from_quaternion

        return matrix_from_quaternion(q)

    @staticmethod
    def merge(info):
        """Per-curve `info`: one quaternion curve a rotation curve."""
        return info

    def matrix_tangents(self, q, u):
        """Quaternion tangents `u` at `q` to ``R hat(omega)``, ``omega = 2 vec(q^-1 u)``."""
        om = 2.0 * _qmul(_conj(q), u)[..., :3]
        R = self.matrices(q)
        x, y, z = np.moveaxis(om, -1, 0)
        zero = np.zeros_like(x)
        hat = np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1),
                        np.stack([-y, x, zero], -1)], axis=-2)
        return R @ hat


def quaternion_view(M):
    """The quaternion view of `M` (SO(3), the class itself), or None.  On the
    compiled path and on the NumPy path alike: the controls come back as
    matrices of unit quaternions, on the group to rounding whatever the
    rounding of the data."""
    if M.rotation_kind != "so3" or M.kernel_kind != "so3":
        return None
    return _QuaternionView()


class _PairView:
    """SO(4) solved on :math:`S^3 \\times S^3`, its double cover
    (:mod:`manifit.manifolds._so4`): the pairs ``(a, b)`` of a batch of B rotations
    as 2B points of ``Sphere(3)`` (the a's, then the b's), two problems that the
    product metric keeps apart; the fit starts on the spheres themselves."""

    own_start = True

    def __init__(self, cover):
        from ..manifolds import Sphere

        self.C, self.Q, self.factor = cover, Sphere(3), cover.factor

    @staticmethod
    def _stack(q):                  # (..., B, 2, 4) -> (..., 2B, 4)
        return np.concatenate([q[..., 0, :], q[..., 1, :]], axis=-2)

    @staticmethod
    def _unstack(x):                # (..., 2B, 4) -> (..., B, 2, 4)
        B = x.shape[-2] // 2
        return np.stack([x[..., :B, :], x[..., B:, :]], axis=-2)

    def points(self, R):
        """The pairs of data `R` (``(n+1, B, 4, 4)``), their signs continuous in time."""
        return self._stack(self.C.continuous(self.C.pairs(R), axis=0))

    def near(self, q, ref):
        return self._stack(self.C.near(self._unstack(q), self._unstack(ref)))

    def tangents(self, R, V, q):
        return self._stack(self.C.tangents(V, self._unstack(q)))

    def matrices(self, q):
        return self.C.matrices(self._unstack(q))

    def matrix_tangents(self, q, u):
        return self.C.matrix_tangents(self._unstack(q), self._unstack(u))

    @staticmethod
    def merge(info):
        """Per-curve `info` of the 2B sphere curves for the B rotations."""
        B = len(np.atleast_1d(info["objective"])) // 2
        pair = {k: np.asarray(v).reshape(2, B) for k, v in info.items()}
        return {"objective": pair["objective"].sum(axis=0),
                "gradient": pair["gradient"].max(axis=0),
                "gradient_norm": np.hypot(*pair["gradient_norm"]),
                "iterations": pair["iterations"].max(axis=0),
                "newton": pair["newton"].max(axis=0),
                "converged": pair["converged"].all(axis=0)}


def pair_view(M):
    """The view of `M` on pairs of unit quaternions (SO(4), whose ``isoclinic()``
    gives its double cover), or None."""
    cover = getattr(M, "isoclinic", None)
    cover = cover() if callable(cover) else None
    return None if cover is None else _PairView(cover)


def _with_scores(prob, p, r, info, scores, factor=1.0):
    """`info` with ``"score_parts"`` (:func:`~._variational_cv.score_parts`, squared
    residuals scaled by the metric `factor`) where `scores` asks for them."""
    if scores:
        from ._variational_cv import score_parts

        parts = score_parts(prob, p, r)
        parts[[0, 3]] *= factor
        info = dict(info)
        info["score_parts"] = parts
    return info


def solve_on_view(M, view, t, y, w, lam, start, max_iter, scores=False):
    """:func:`solve` of rotation data `y` (``(n+1, B, n, n)``) on the points of a
    `view` (SO(3) on the unit quaternions, SO(4) on pairs of them):
    ``(controls, knots, velocities, info)`` back in matrices."""
    yq = view.points(y)
    if isinstance(start, tuple):
        p0 = view.near(view.points(np.asarray(start[0], dtype=float)), yq)
        start = (p0, view.tangents(np.asarray(start[0], dtype=float),
                                   np.asarray(start[1], dtype=float), p0))
    elif view.own_start:
        pass                        # the spheres' own start (the unrolled chain there)
    elif start in (None, "unrolled") and len(t) <= START_UNROLLED_MAX:
        # the unrolled start on SO(3) itself (its compiled chain), read as quaternions
        P0, V0, cont = start_unrolled(M, t, y, w, lam)
        p0 = view.near(view.points(P0), yq)
        start = _StartWithChoice(p0, view.tangents(P0, V0, p0), cont)
    prob, p, r, info = solve(view.Q, t, yq, w, lam, start, max_iter)
    info = view.merge(info)
    info = _with_scores(prob, p, r, dict(info), scores, view.factor)
    info["objective"] = view.factor * info["objective"]
    ctrl = prob.controls(p, r)
    return (view.matrices(ctrl), view.matrices(p),
            view.matrix_tangents(p, velocities(view.Q, t, p, r)), info)


class _StartWithChoice(tuple):
    """A start ``(knots, velocities)`` that also says which curves came from a
    continued chain (see :func:`solve`)."""

    def __new__(cls, p0, v0, cont):
        obj = super().__new__(cls, (p0, v0))
        obj.cont = cont
        return obj


# ---------------------------------------------------------------------- products
class _Parts:
    """The factors of a product metric: ``(factors, split, join)`` for points and
    tangent vectors alike (the same blocks)."""

    def __init__(self, factors, split, join):
        self.factors, self.split, self.join = factors, split, join


def _se3_split(x):
    return [x[..., :3, :3], x[..., :3, 3]]


def _se3_joiner(homogeneous):
    def join(parts):
        R, v = parts
        out = np.zeros(R.shape[:-2] + (4, 4))
        out[..., :3, :3] = R
        out[..., :3, 3] = v
        if homogeneous:
            out[..., 3, 3] = 1.0
        return out
    return join


def product_parts(M):
    """``(parts, point join, tangent join)`` of `M` with a product metric (SE3: SO(3) x
    R^3; :class:`~manifit.manifolds.Product`: its factors), or None."""
    if M.rotation_kind == "se3":
        from ..manifolds import SO, Euclidean

        return (_Parts((SO(3), Euclidean(3)), _se3_split, _se3_joiner(True)),
                _se3_joiner(False))
    factors = getattr(M, "factors", None)
    if factors and callable(getattr(M, "split", None)) and callable(getattr(M, "join", None)):
        return _Parts(tuple(factors), M.split, M.join), M.join
    return None


def kernels_ready(M):
    """Whether the compiled variational linearisation that a fit on `M` would use is
    compiled or cached (True where there is none to compile)."""
    from ..kernels import kind, variational_ready
    from ..manifolds import Quaternions

    pp = product_parts(M)
    if pp is not None:
        return all(kernels_ready(F) for F in pp[0].factors)
    if quaternion_view(M) is not None:
        return kernels_ready(Quaternions())
    pv = pair_view(M)
    if pv is not None:
        return kernels_ready(pv.Q)
    return kind(M) not in ("sphere", "quat") or variational_ready(M)


def fit_small_aware(M, t, yf, w, lam, start=None, max_iter=100, scores=False):
    """:func:`fit_parts`, on the NumPy path for a small problem (at most
    :data:`NUMPY_MAX` data) while its kernels are not compiled or cached."""
    if yf.shape[0] * yf.shape[1] <= NUMPY_MAX and not kernels_ready(M):
        from ..kernels import numpy_path

        with numpy_path():
            return fit_parts(M, t, yf, w, lam, start, max_iter, scores)
    return fit_parts(M, t, yf, w, lam, start, max_iter, scores)


def fit_parts(M, t, yf, w, lam, start=None, max_iter=100, scores=False):
    """``(controls (n, 4, B, *ps), knots, velocities (n+1, B, *ps), info)`` of the
    minimiser for data `yf` (shape ``(n+1, B, *ps)``) on any manifold: factor by
    factor on products, on the quaternions for SO(3), else :func:`solve`.  With
    `scores`, ``info["score_parts"]`` holds the parts of the exact criteria
    (:func:`~._variational_cv.score_parts`, summed over factors)."""
    pp = product_parts(M)
    if pp is not None:
        parts, join_tangent = pp
        subs = parts.split(yf)
        starts = ([None] * len(subs) if not isinstance(start, tuple)
                  else list(zip(parts.split(np.asarray(start[0])),
                                parts.split(np.asarray(start[1])))))
        if isinstance(start, str):
            starts = [start] * len(subs)
        outs = [fit_parts(F, t, y_f, w, lam, s_f, max_iter, scores)
                for F, y_f, s_f in zip(parts.factors, subs, starts)]
        info = {"objective": sum(o[3]["objective"] for o in outs),
                "gradient": np.max([o[3]["gradient"] for o in outs], axis=0),
                "iterations": np.max([o[3]["iterations"] for o in outs], axis=0),
                "converged": np.all([o[3]["converged"] for o in outs], axis=0)}
        if scores:
            info["score_parts"] = np.sum([o[3]["score_parts"] for o in outs], axis=0)
        return (parts.join([o[0] for o in outs]), parts.join([o[1] for o in outs]),
                join_tangent([o[2] for o in outs]), info)
    view = quaternion_view(M) or (None if scores else pair_view(M))
    if view is not None:
        return solve_on_view(M, view, t, yf, w, lam, start, max_iter, scores)
    prob, p, r, info = solve(M, t, yf, w, lam, start, max_iter)
    info = _with_scores(prob, p, r, info, scores)
    return prob.controls(p, r), p, velocities(M, t, p, r), info
