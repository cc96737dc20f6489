r"""Each factor on its own scale: a curve on a product manifold (``SE3()``,
:class:`~manifit.manifolds.Product`) fitted factor by factor, each factor with
its own ``lam`` (``lam=[lam_R, lam_p]`` on ``SE3()``; ``None`` entries chosen by
cross-validation on that factor alone).

Why this is the fit of the product: the metrics of these manifolds are product
metrics, so exp, log and transport act factor by factor, and every method applies
its Euclidean weights to each coordinate of the lifted data.  With one ``lam``
the curve on the product is therefore the factors' curves side by side; with one
``lam`` per factor it still is, each factor smoothed on its own scale -- as a
roboticist smooths rotation (rad) and translation (m, mm, ...) separately -- and
one curve object evaluates, differentiates and saves the pose.

The objective: with :math:`B = (B_1, \dots, B_F)`,

.. math::

    \sum_f \Big[ \sum_i w_i\, d_f^2(B_f(t_i), y_{f,i})
    + \mathrm{lam}_f \int \Big\| \frac{D^2 B_f}{dt^2} \Big\|^2 dt \Big],

which separates into one smoothing problem per factor.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import curve_classes
from ._curve import ManifoldCurve, _readonly

__all__ = ["FactorCurve", "fit_factorwise", "check_lams", "split_bc_type"]


def check_lams(M, lam):
    """The per-factor lams of a sequence `lam` (entries float >= 0 or None)."""
    from .._validation import check_lam

    factors = getattr(M, "factors", None)
    if factors is None or not callable(getattr(M, "split", None)):
        try:
            check_lam(lam)
        except TypeError as exc:
            raise TypeError(f"{exc}  One lam per factor needs a manifold with factors, SE3() "
                            f"or Product(...), not {M!r}.") from None
    if len(lam) != len(factors):
        raise ValueError(f"`lam` must have one entry per factor of {M!r} ({len(factors)}: "
                         f"{', '.join(map(repr, factors))}); got {len(lam)}.")
    out = []
    for i, v in enumerate(lam):
        if v is None:
            out.append(None)
            continue
        try:
            out.append(check_lam(v))
        except (TypeError, ValueError) as exc:
            msg = str(exc).replace("`lam`", f"`lam[{i}]`", 1).replace("got lam =", f"got lam[{i}] =")
            raise type(exc)(msg) from None
    return out


def _is_order(x):
    return isinstance(x, numbers.Integral) and not isinstance(x, (bool, np.bool_))


def _split_end(M, e, i):
    """One end of `bc_type` for each factor of `M`: a name for all of them, an
    ``(order, value)`` pair with each factor's part of `value`."""
    if isinstance(e, (list, tuple)) and len(e) == 2 and _is_order(e[0]):
        v = np.asarray(e[1], dtype=float)
        ps = tuple(M.point_shape)
        if v.shape[v.ndim - len(ps):] != ps:
            raise ValueError(f"`bc_type[{i}]` must end in the shape of one point of {M!r}, "
                             f"{ps} (a tangent vector: each factor takes its part); got shape "
                             f"{v.shape}.")
        return [(e[0], part) for part in M.split(v)]
    if isinstance(e, list) and len(e) == 1:             # make_interp_spline's [(order, value)]
        return [[part] for part in _split_end(M, e[0], i)]
    return [e] * len(M.factors)


def split_bc_type(M, bc_type):
    """The end conditions `bc_type` of a fit on the product `M`, one per factor:
    names apply to every factor, a given end vector is split by ``M.split`` (each
    factor's fit checks its part)."""
    if not isinstance(bc_type, (list, tuple)) or len(bc_type) != 2:
        return [bc_type] * len(M.factors)
    start, end = (_split_end(M, e, i) for i, e in enumerate(bc_type))
    return list(zip(start, end))


def fit_factorwise(fit, M, t, y, w, lams, method, bc_type="natural", **kwargs):
    """A :class:`FactorCurve`: each factor of `M` fitted by `fit`
    (:func:`manifit.make_smoothing_spline`) with its own entry of `lams` and its
    part of the end conditions `bc_type` (checked times, data and weights)."""
    bcs = split_bc_type(M, bc_type)
    curves = [fit(F, t, yf, w, lam, method=method, bc_type=bc, **kwargs)
              for F, yf, lam, bc in zip(M.factors, M.split(y), lams, bcs)]
    batch = tuple(np.shape(y)[1:len(np.shape(y)) - len(M.point_shape)])
    return FactorCurve(M, curves, t, batch, method)


class FactorCurve(ManifoldCurve):
    """A curve on ``SE3()`` or a :class:`~manifit.manifolds.Product` whose factors
    were fitted each with its own ``lam`` (``make_smoothing_spline(SE3(), t, y,
    lam=[lam_R, lam_p])``).

    It evaluates as any curve, ``curve(s, nu=0, extrapolate=None)``, giving points
    (or tangent vectors) of the product assembled from its factor curves; the
    rates of :class:`~manifit.ManifoldCurve` (``angular_velocity``, ...) and the
    curve files work on it.

    Parameters
    ----------
    manifold : Manifold
        ``SE3()`` or a ``Product``: a manifold with ``factors``, ``split`` and ``join``.
    curves : list of ManifoldCurve
        The curve of each factor, fitted on the same times.
    t : array_like, shape (n,)
        The knots.
    batch_shape : tuple of int
        Shape of the batch of curves fitted at once.
    method : str
        The fitting method of the factor curves.

    Attributes
    ----------
    lam : tuple of float
        The smoothing parameter of each factor (chosen ones where ``None`` was given).
    factor_curves : tuple of ManifoldCurve
        The curve of each factor (``curve.factor_curves[0].lam_search`` shows how
        the first factor's ``lam`` was chosen).

    Examples
    --------
    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import SE3
    >>> t = np.arange(8.0)
    >>> r = Rotation.from_rotvec(np.outer(0.1 * t, [0, 0, 1]))
    >>> p = np.outer(t, [1000.0, 0, 0])                       # millimetres
    >>> curve = manifit.make_smoothing_spline(SE3(), t, (r, p), lam=[1e-2, 10.0])
    >>> curve.lam
    (0.01, 10.0)
    >>> curve(2.5).shape
    (4, 4)
    >>> np.round(curve.angular_velocity(2.5), 9) + 0.0        # geodesic data
    array([0. , 0. , 0.1])
    """

    method: str | None = None

    def __init__(self, manifold: Any, curves: list[ManifoldCurve], t: ArrayLike,
                 batch_shape: tuple[int, ...], method: str) -> None:
        self._manifold = manifold
        self._t = _readonly(t)
        self._h = np.diff(self._t)
        self._lam = None  # type: ignore[assignment]  # one per factor: see `lam`
        self._batch_shape = tuple(batch_shape)
        self._parts = tuple(curves)
        self.method = method

    @property
    def lam(self):  # type: ignore[override]
        """The smoothing parameters, one per factor."""
        return tuple(float(c.lam) for c in self._parts)

    @property
    def bc_type(self) -> tuple[str, str]:
        """The end conditions of the fit (those of the factor curves, which share
        them; see :attr:`manifit.ManifoldCurve.bc_type`)."""
        kinds = [c.bc_type for c in self._parts]
        return tuple(kinds[0][e] if all(k[e] == kinds[0][e] for k in kinds) else "first"
                     for e in range(2))  # type: ignore[return-value]

    @property
    def factor_curves(self) -> tuple[ManifoldCurve, ...]:
        """The curve of each factor."""
        return self._parts

    def __repr__(self):
        lams = ", ".join(f"{v:g}" for v in self.lam)
        return (f"<FactorCurve method={self.method!r} on {self._manifold!r}, {len(self._t)} "
                f"knots on [{self._t[0]:g}, {self._t[-1]:g}], lam=({lams}), "
                f"batch_shape={self._batch_shape}>")

    def __call__(self, s: ArrayLike, nu: int = 0,
                 extrapolate: bool | str | None = None) -> NDArray[np.float64]:
        """Evaluate the curve: the factor curves at `s`, assembled into points
        (``nu = 0``) or tangent vectors (``nu = 1, 2``) of the product.

        Parameters
        ----------
        s : array_like
            Evaluation times (``datetime64`` for a curve fitted to ``datetime64``).
        nu : {0, 1, 2}, optional
            Derivative order, as for every curve (:class:`manifit.ManifoldCurve`).
        extrapolate : bool or "geodesic", optional
            As for every curve (:class:`manifit.ManifoldCurve`).

        Returns
        -------
        ndarray, shape ``s.shape + batch_shape + manifold.point_shape``

        Examples
        --------
        >>> import numpy as np, manifit
        >>> from manifit.manifolds import SE3
        >>> g = SE3().random_point(0, 6)
        >>> curve = manifit.make_interp_spline(SE3(), np.arange(6.0), g)
        >>> pose = manifit.make_smoothing_spline(SE3(), np.arange(6.0), g, lam=[0.0, 0.0])
        >>> bool(np.allclose(pose(np.arange(6.0)), g))
        True
        """
        s = self._times(s)
        parts = [c(s, nu, extrapolate) for c in self._parts]
        return self._manifold.join(parts, tangent=bool(nu))

    def _control_points(self, i):
        return self._manifold.join([c.control_points(i) for c in self._parts])

    @property
    def tangent_vectors(self):
        """Not one array here: each factor curve has its own
        (``curve.factor_curves[i].tangent_vectors``)."""
        raise AttributeError("a FactorCurve stores one curve per factor: use "
                             "curve.factor_curves[i].tangent_vectors")

    @property
    def reference_index(self):
        raise AttributeError("a FactorCurve stores one curve per factor: use "
                             "curve.factor_curves[i].reference_index")

    # ------------------------------------------------------------ serialisation
    def _state(self):
        state = {"_t": np.array(self._t), "_h": np.array(self._h),
                 "_batch_shape": self._batch_shape, "method": str(self.method)}
        for key, val in self.__dict__.items():      # the time origin, the columns, ...
            if key not in _OWN and isinstance(val, (bool, int, float, str)):
                state[key] = val
        for i, c in enumerate(self._parts):
            state[f"f{i}/class"] = type(c).__name__
            for key, val in c._state().items():
                state[f"f{i}/{key}"] = val
        return state

    @classmethod
    def _from_state(cls, manifold, state):
        classes = curve_classes()
        curves = []
        for i, F in enumerate(manifold.factors):
            pre = f"f{i}/"
            sub = {k[len(pre):]: v for k, v in state.items() if k.startswith(pre)}
            part = classes[sub.pop("class")]
            curves.append(part._from_state(F, sub))
        obj = cls(manifold, curves, state["_t"], tuple(state["_batch_shape"]), state["method"])
        for key, val in state.items():
            if "/" not in key and key not in _OWN:
                obj.__dict__[key] = val
        return obj


_OWN = ("_manifold", "_parts", "_t", "_h", "_batch_shape", "method", "_lam")
