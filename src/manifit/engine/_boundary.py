r"""End conditions of the cubic spline: SciPy's ``bc_type`` in the Euclidean engine.

The natural smoothing spline of :class:`~manifit.engine.SplineFactor` has zero
second derivatives at both ends.  :class:`BoundaryFactor` replaces these two
conditions by others — a given first derivative (``"clamped"``, ``(1, v)``), a
given second derivative (``(2, a)``), a continuous third derivative at the second
and second-to-last knots (``"not-a-knot"``), or periodicity (``"periodic"``) —
exactly as :class:`scipy.interpolate.CubicSpline` does at ``lam = 0``, and for
every ``0 <= lam < inf`` the minimiser of the smoothing objective over the
cubic splines with knots ``t`` that satisfy them.

Derivation
----------
A :math:`C^2` cubic spline with knots :math:`t_0 < \dots < t_n` is fixed by its
knot values :math:`g` and its two end second derivatives :math:`(\alpha, \beta)`:
:math:`f = f_{\mathrm{nat}}(g) + \alpha \varphi_0 + \beta \varphi_n`, with
:math:`f_{\mathrm{nat}}(g)` the natural interpolating spline of :math:`g` and
:math:`\varphi_0, \varphi_n` the splines with zero knot values and second
derivatives :math:`(1, 0)` and :math:`(0, 1)` at the ends.  Integrating by parts
(:math:`\varphi` vanishes at every knot and :math:`f_{\mathrm{nat}}'''` is constant
between knots, :math:`f_{\mathrm{nat}}'' = 0` at the ends),
:math:`\int f_{\mathrm{nat}}'' \varphi'' = 0`, so

.. math::

    \int f''^2 = g^T K g + (\alpha, \beta)\, G\, (\alpha, \beta)^T ,

with :math:`K = Q R^{-1} Q^T` (the natural roughness) and :math:`G` the Gram
matrix of :math:`\varphi_0'', \varphi_n''`.  Each end condition is one linear
equation :math:`E_r g + F_r (\alpha, \beta) = c_r` (periodicity two:
:math:`\alpha = \beta`, :math:`f'(t_0) = f'(t_n)`, and for ``lam > 0`` a third,
:math:`g_0 = g_n`).  The Lagrange conditions of
:math:`\min\ (y - g)^T W (y - g) + \mathrm{lam} \int f''^2` under these
:math:`m` equations give, with :math:`S` the natural smoother and
:math:`V = S W^{-1} E^T`,

.. math::

    g = S y - \mathrm{lam}\, V \nu, \qquad (\alpha, \beta) = -G^{-1} F^T \nu, \qquad
    \big(\mathrm{lam}\, E V + F G^{-1} F^T\big)\, \nu = E S y - c ,

so the spline with the new ends is the natural one plus a rank-:math:`m`
correction (:math:`m \le 3`): one natural solve of the :math:`m` columns of
:math:`W^{-1} E^T`, O(n).  The correction's weights decay exponentially away from
the two ends, like the natural weights away from the diagonal.  At ``lam = 0``,
:math:`S = I` and the equations reduce to those of ``CubicSpline``; at
``lam = inf`` the conditions generally cannot all hold and ``bc_type`` other than
``"natural"`` is refused.
"""

from __future__ import annotations

import numpy as np
from ._lapack import cho_solve_banded, cholesky_banded

from ._bands import _apply_q, _system_bands
from ._bezier import controls_from_knots
from ._factor import effective_lam

__all__ = ["BoundaryCondition", "BoundaryFactor", "END_KINDS"]

#: The conditions an end may carry (``"periodic"`` holds at both ends at once).
END_KINDS = ("natural", "first", "second", "not-a-knot", "periodic")
# Entries of the correction below this fraction of their largest are dropped
# (their effect is below the rounding of the correction itself).
_NEGLIGIBLE = 1e-17


class BoundaryCondition:
    """Checked end conditions of a fit (built by the input checks, not by hand).

    Parameters
    ----------
    kinds : (str, str)
        The condition at ``t[0]`` and at ``t[-1]``, each one of
        :data:`END_KINDS`: ``"natural"`` (zero second derivative),
        ``"first"`` (given first derivative, ``"clamped"`` when zero),
        ``"second"`` (given second derivative), ``"not-a-knot"``, ``"periodic"``
        (both ends).
    values : (ndarray or None, ndarray or None)
        The end vectors of ``"first"`` and ``"second"`` ends, of the data's
        shape ``y.shape[1:]`` (on a manifold: ambient tangent vectors at
        ``y[0]`` and ``y[-1]``); ``None`` for zero or for the other kinds.
    spelling : object
        The ``bc_type`` as the user wrote it (for messages).
    """

    def __init__(self, kinds, values=(None, None), spelling=None):
        self.kinds = tuple(kinds)
        self.values = tuple(values)
        self.spelling = spelling

    @property
    def periodic(self):
        return self.kinds[0] == "periodic"

    @property
    def has_values(self):
        """Whether an end carries a nonzero given derivative."""
        return any(v is not None for v in self.values)

    def __repr__(self):
        return f"BoundaryCondition({self.kinds!r}, spelling={self.spelling!r})"


class BoundaryFactor:
    r"""The cubic smoothing spline with the end conditions `kinds` (see the module
    notes): the natural spline and a rank-:math:`m` correction, computed once.

    Parameters
    ----------
    t, w : ndarray, shape (n+1,)
        Strictly increasing times and positive weights (validated by the caller).
    lam : float
        Roughness weight, ``0 <= lam < inf``.
    kinds : (str, str)
        The end conditions (:attr:`BoundaryCondition.kinds`), not both natural.
    factor : SplineFactor, optional
        The natural factorisation for ``(t, w, lam)`` if the caller has one (its
        solves are used); otherwise the natural knots come from
        :func:`manifit.engine.smoothing_knots` (compiled) and :attr:`factor` is
        built on first use.

    Attributes
    ----------
    Kg, Kgam : ndarray, shape (n+1, m)
        Knot values and second derivatives added per unit of ``nu``.
    A : ndarray, shape (n+1, m)
        ``nu = A^T y + N ends`` ...
    N : ndarray, shape (m, 2)
        ... with ``ends`` the values at ``t[0]`` and ``t[-1]`` (rows).
    C : ndarray, shape (2n+2, m)
        The Bézier controls added per unit of ``nu``: the weight matrix of the
        fit is ``W + C A^T`` and the controls of the end values ``B = C N``.
    support : ndarray of int
        The knots where ``Kg``, ``Kgam`` or ``A`` exceed 1e-17 of their largest
        entry (near the ends: about 30 knots at each for interpolation); they are
        zero elsewhere to rounding, and the solves touch these rows only.

    Notes
    -----
    Every row of ``A^T`` sums to zero (the conditions vanish on constants), so
    the rows of ``W + C A^T`` sum to one, like the natural weights: the
    correction lifts into any tangent space as the natural weights do.
    """

    def __init__(self, t, w, lam, kinds, factor=None):
        self._factor = factor
        self.kinds = tuple(kinds)
        h = np.diff(t)
        n = len(h)
        self.n, self.t, self.w, self.lam_given = n, t, w, float(lam)
        lam = self.lam = effective_lam(t, w, lam)
        if not np.isfinite(lam):
            raise ValueError(
                f"`lam` must be finite with `bc_type` other than 'natural' (the straight "
                f"line of lam = inf cannot meet the end conditions {self.kinds}); got "
                f"lam = {float(self.lam_given):g}.")
        a_rows, c_rows, value_of = _conditions(self.kinds, n, h, lam)
        m = len(a_rows)
        Aa = np.array(a_rows)                       # (m, n+1): on the knot values
        Cc = np.array(c_rows)                       # (m, n+1): on the second derivatives
        width = _start_width(h, w, lam)
        while True:
            whole = 2 * width + 8 >= n + 1
            blocks = [(0, n + 1)] if whole else [(0, width), (n + 1 - width, n + 1)]
            pieces = self._pieces(blocks, Aa, Cc, m)
            if pieces is not None:
                break
            width *= 2
        idx, E, gphi, V, Gz, G = pieces
        F = Cc[:, idx] @ gphi                       # (m, 2)
        GiFt = np.linalg.solve(G, F.T)              # G^{-1} F^T, (2, m)
        Ms = lam * (E @ V) + F @ GiFt
        scale = np.max(np.abs(Ms))
        if not (np.isfinite(scale) and scale > 0
                and np.linalg.cond(Ms) < 1e12):
            raise ValueError(
                f"`bc_type` {self.kinds} must determine the spline; the end conditions are "
                f"degenerate for these {n + 1} times (t[0] = {float(self.t[0])!r}, "
                f"t[-1] = {float(self.t[-1])!r}).")
        Msi = np.linalg.inv(Ms)
        # Every piece decays away from the ends: keep the rows where one matters.
        big = np.zeros(len(idx), dtype=bool)
        for part in (V, Gz, gphi):
            a = np.abs(part)
            big |= (a > _NEGLIGIBLE * np.maximum(a.max(axis=0), 1e-300)).any(axis=1)
        self.support = idx[big]
        self._Kg = -lam * V[big]
        self._Kgam = -lam * Gz[big] - gphi[big] @ GiFt
        self._A = (w[self.support, None] * V[big]) @ Msi.T
        N = np.zeros((m, 2))
        for r, e in enumerate(value_of):
            if e is not None:
                N[:, e] -= Msi[:, r]
        self.N = N
        self._C = None

    def _pieces(self, blocks, Aa, Cc, m):
        r"""The functionals ``E``, the splines :math:`\varphi` (second derivatives
        ``gphi``), the natural spline ``(V, Gz)`` of :math:`W^{-1} E^T` and the Gram
        matrix of :math:`\varphi''`, on the knots of `blocks` (``[(0, n+1)]``, or a
        window at each end, solved as a problem of its own: everything decays away
        from the ends, so a window changes the result by what is left at its inner
        edge).  Returns ``(idx, E, gphi, V, Gz, G)`` with ``idx`` the knots of the
        rows, or None when some piece is not negligible (below 1e-17 of its
        largest) at a window's inner edge.
        """
        t, w, n = self.t, self.w, self.n
        whole = len(blocks) == 1
        idx = np.concatenate([np.arange(lo, hi) for lo, hi in blocks])
        N = len(idx)
        E, gphi = np.empty((m, N)), np.zeros((N, 2))
        V, Gz = np.empty((N, m)), np.empty((N, m))
        G = np.zeros((2, 2))
        off = 0
        for lo, hi in blocks:
            nb, sl = hi - lo, slice(off, off + hi - lo)
            tb, wb = t[lo:hi], w[lo:hi]
            hb = np.diff(tb)
            gb = gphi[sl]
            gb[0, 0] = 1.0 if lo == 0 else 0.0
            gb[-1, 1] = 1.0 if hi == n + 1 else 0.0
            Eb = Aa[:, lo:hi]
            if nb >= 3:                            # one solve with R for both
                rhs = np.zeros((nb - 2, m + 2))
                rhs[:, :m] = Cc[:, lo + 1:hi - 1].T
                if lo == 0:
                    rhs[0, m] = -hb[0] / 6.0
                if hi == n + 1:
                    rhs[-1, m + 1] = -hb[-1] / 6.0
                chol = (self._factor.r_chol if whole and self._factor is not None else
                        cholesky_banded(_system_bands(hb, 1.0 / wb, 1.0, 0.0)[1:],
                                        check_finite=False))
                sol = cho_solve_banded((chol, False), rhs, check_finite=False)
                # E = a + Q R^{-1} c_inner: the functionals on the natural spline of g.
                Eb = Eb + _apply_q(hb, sol[:, :m], nb - 1).T
                gb[1:-1] = sol[:, m:]
            E[:, sl] = Eb
            G += _gram(hb, gb)
            Zb = Eb.T / wb[:, None]                # W^{-1} E^T
            if whole:
                V[sl], Gz[sl] = self._natural(Zb)
            else:
                from ._direct import smoothing_knots

                V[sl], Gz[sl] = smoothing_knots(tb, wb, self.lam, Zb)
            off += nb
        if not whole:
            k = blocks[0][1]                       # rows k-3 .. k+2: the two inner edges
            for part in (E.T, gphi, V, Gz):
                a = np.abs(part)
                top = np.maximum(a.max(axis=0), 1e-300)
                if np.any(a[k - 3:k + 3] > _NEGLIGIBLE * top):
                    return None
        return idx, E, gphi, V, Gz, G

    @property
    def factor(self):
        """The natural :class:`~manifit.engine.SplineFactor` (built on first use)."""
        if self._factor is None:
            from ._factor import SplineFactor

            self._factor = SplineFactor(self.t, self.w, self.lam_given)
        return self._factor

    def _natural(self, y):
        """Knot values and second derivatives of the natural spline of `y`."""
        if self._factor is not None:
            return self._factor.knots(y)
        from ._direct import smoothing_knots

        return smoothing_knots(self.t, self.w, self.lam_given, y)

    def _dense(self, part):
        out = np.zeros((self.n + 1, part.shape[1]))
        out[self.support] = part
        return out

    Kg = property(lambda self: self._dense(self._Kg))
    Kgam = property(lambda self: self._dense(self._Kgam))
    A = property(lambda self: self._dense(self._A))

    @property
    def C(self):
        """The Bézier controls (2n+2, m) added per unit of ``nu``."""
        if self._C is None:
            self._C = controls_from_knots(self.t, self.Kg, self.Kgam)
        return self._C

    # ---------------------------------------------------------------- solves
    def nu(self, y, ends=None):
        """The multipliers ``nu`` (m, k) for data `y` (n+1, k) and end values
        `ends` (2, k) or None.  ``A^T`` annihilates constants, so it is applied to
        ``y - y[0]`` (data far from the origin keep their digits)."""
        out = self._A.T @ (y[self.support] - y[:1])
        if ends is not None:
            out += self.N @ ends
        return out

    def correct(self, g, gam, y, ends=None):
        """The knots ``(g, gam)`` of the natural spline of `y` (n+1, k) made those
        with the end conditions, in place on the support rows (`g` only where
        ``lam > 0``: at ``lam = 0``, g = y is unchanged and may be `y` itself)."""
        nu = self.nu(y, ends)
        s = self.support
        if self.lam > 0:
            g[s] += self._Kg @ nu
        gam[s] += self._Kgam @ nu
        return g, gam

    def knots(self, y, ends=None):
        """Knot values and second derivatives (both ends included), (n+1, k) each."""
        g, gam = self._natural(y)       # fresh arrays (g may be y at lam = 0: kept)
        return self.correct(g, gam, y, ends)

    def controls(self, y, ends=None):
        """Bézier controls ``X`` (2n+2, k) of the spline of `y` with end values `ends`."""
        return controls_from_knots(self.t, *self.knots(y, ends))

    def weights(self):
        """Dense weights ``W + C A^T`` (rows summing to one), shape (2n+2, n+1)."""
        W = self.factor.weights() + self.C @ self.A.T
        rows = np.arange(W.shape[0])
        W[rows, np.argmax(np.abs(W), axis=1)] += 1.0 - W.sum(axis=1)
        return W

    def end_controls(self):
        """``B = C N`` (2n+2, 2): the controls per unit of the end values."""
        return self.C @ self.N


def _conditions(kinds, n, h, lam):
    """The rows ``(a, c)`` of each condition ``a . g + c . gamma = value`` (on the
    knot values and the second derivatives, both ends included) and which end's
    value (0, 1, or None for zero) it takes."""
    rows_a, rows_c, value_of = [], [], []

    def row():
        return np.zeros(n + 1), np.zeros(n + 1)

    def first(at):                       # f'(t_0) or f'(t_n)
        a, c = row()
        if at == 0:
            a[0], a[1] = -1.0 / h[0], 1.0 / h[0]
            c[0], c[1] = -h[0] / 3.0, -h[0] / 6.0
        else:
            a[n - 1], a[n] = -1.0 / h[-1], 1.0 / h[-1]
            c[n - 1], c[n] = h[-1] / 6.0, h[-1] / 3.0
        return a, c

    def second(at):
        a, c = row()
        c[0 if at == 0 else n] = 1.0
        return a, c

    def jump3(at):                       # f''' continuous at t_1 or t_{n-1}
        a, c = row()
        if at == 0:
            c[0], c[1], c[2] = 1.0 / h[0], -(1.0 / h[0] + 1.0 / h[1]), 1.0 / h[1]
        else:
            c[n], c[n - 1], c[n - 2] = 1.0 / h[-1], -(1.0 / h[-1] + 1.0 / h[-2]), 1.0 / h[-2]
        return a, c

    if kinds[0] == "periodic":
        a0, c0 = second(0)
        a1, c1 = second(1)
        rows_a.append(a0 - a1)
        rows_c.append(c0 - c1)
        a0, c0 = first(0)
        a1, c1 = first(1)
        rows_a.append(a0 - a1)
        rows_c.append(c0 - c1)
        value_of += [None, None]
        if lam > 0:                       # g_0 = g_n (at lam = 0, g = y closes)
            a, c = row()
            a[0], a[n] = 1.0, -1.0
            rows_a.append(a)
            rows_c.append(c)
            value_of.append(None)
        return rows_a, rows_c, value_of
    for end, kind in enumerate(kinds):
        a, c = {"natural": second, "second": second, "first": first,
                "not-a-knot": jump3}[kind](end)
        rows_a.append(a)
        rows_c.append(c)
        value_of.append(end if kind in ("first", "second") else None)
    return rows_a, rows_c, value_of


def _start_width(h, w, lam):
    """The first window at each end: the width of the natural weights
    (:class:`manifit.engine.WindowedWeights`) with a margin for 1e-17 (27 knots
    for interpolation, 47 equivalent-kernel lengths for smoothing), doubled by
    :class:`BoundaryFactor` where too small."""
    scale = (lam / np.mean(w)) ** 0.25 / np.mean(h) if lam > 0 else 0.0
    return int(1.3 * max(27.0, 47.0 * min(scale, 1e9))) + 8


def _gram(h, gam):
    r"""``G = Gamma^T R_f Gamma``: the Gram matrix of the piecewise linear second
    derivatives with knot values `gam` (n+1, k), ``R_f`` the full tridiagonal
    (``h_{i-1}/3 + h_i/3`` on the diagonal, ``h_i/6`` beside it)."""
    lo, hi = gam[:-1], gam[1:]
    hl, hh = h[:, None] * lo, h[:, None] * hi
    return (2.0 * (lo.T @ hl + hi.T @ hh) + lo.T @ hh + hi.T @ hl) / 6.0
