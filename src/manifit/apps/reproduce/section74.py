"""Section 7.4 of the paper: wind-field covariances on FixedRankPSD (Figs. 4, 12, 15)."""

from __future__ import annotations

import os
import warnings

import numpy as np

from ..._api import make_smoothing_spline
from ..._warnings import CutLocusWarning
from ..data import wind_field_factors
from ..demo import PAPER_NAMES, Table, _COLORS, _STYLES
from ._common import _FIVE, Section, _Progress, _figure, _save

__all__ = []


def _psd_sq_diff(Y, Z):
    """||Y Y^T - Z Z^T||_F^2 for factors (..., p, q), without forming p x p matrices
    and without cancellation: with W = Z Q (Q the orthogonal Procrustes factor, so
    W W^T = Z Z^T), D = Y - W and S = Y + W,
    Y Y^T - W W^T = (D S^T + S D^T) / 2, whose squared norm is
    (tr(D^T D S^T S) + tr((S^T D)^2)) / 2."""
    mT = lambda a: np.swapaxes(a, -1, -2)  # noqa: E731
    u, _, vt = np.linalg.svd(mT(Z) @ Y)
    W = Z @ (u @ vt)
    D, S = Y - W, Y + W
    StD = mT(S) @ D
    return 0.5 * (np.sum((mT(D) @ D) * (mT(S) @ S), axis=(-2, -1))
                  + np.sum(StD * mT(StD), axis=(-2, -1)))


def _psd_sq_norm(Y):
    G = np.swapaxes(Y, -1, -2) @ Y
    return np.sum(G * G, axis=(-2, -1))


def _mse_db(C, B):
    num = float(np.sum(_psd_sq_diff(C, B)))
    den = float(np.sum(_psd_sq_norm(C)))
    return 10.0 * np.log10(max(num / den, 1e-300))


def _noisy_factor(Y, sigma, rng, rank):
    """Rank-`rank` PSD factor nearest to ``Y Y^T + sigma (N + N^T)/sqrt 2``, and the
    squared Frobenius norm of the noise before the projection."""
    p = Y.shape[0]
    N = rng.standard_normal((p, p))
    E = (sigma / np.sqrt(2.0)) * (N + N.T)
    S = Y @ Y.T + E
    if p <= 600:
        w, U = np.linalg.eigh(S)
        w, U = w[-rank:], U[:, -rank:]
    else:
        from scipy.sparse.linalg import eigsh

        w, U = eigsh(S, k=rank, which="LA", v0=np.ones(p))
    return U * np.sqrt(np.maximum(w, 0.0)), float(np.sum(E * E))


def _claims_74(mse, lams):
    """The measured verdict on the paper's Fig. 15 claims, in words."""
    tr_c = {m: mse[("clean", m)][0] for m in _FIVE}
    va_c = {m: mse[("clean", m)][1] for m in _FIVE}
    va_n = {m: mse[("noisy", m)][1] for m in _FIVE}
    tr_n = {m: mse[("noisy", m)][0] for m in _FIVE}
    falls = all(np.all(np.diff(v) <= 1e-6) for v in tr_c.values())
    best = {m: lams[int(np.argmin(v))] for m, v in va_n.items()}
    best_db = {m: float(v.min()) for m, v in va_n.items()}
    order = sorted(_FIVE, key=lambda m: best_db[m])
    level = float(np.mean([v[-1] for v in tr_n.values()]))
    gain = {m: float(v[-1] - v.min()) for m, v in va_n.items()}
    return (
        "Fig. 15 claims against the stand-in: (a) without noise the training error "
        + ("falls monotonically" if falls else "does not fall monotonically")
        + f" as λ grows (to {min(v[-1] for v in tr_c.values()):.0f} dB: interpolation) and the "
        f"validation error levels off at {min(v[-1] for v in va_c.values()):.1f} to "
        f"{max(v[-1] for v in va_c.values()):.1f} dB (the left-out data cannot be recovered "
        f"exactly); (b) with noise the training error levels off at {level:.1f} dB (the noise "
        "left after the rank projection) and the validation error is smallest at λ = "
        + ", ".join(f"{best[m]:g} ({PAPER_NAMES[m]})" for m in _FIVE)
        + f" (paper: λ ≈ 100), {min(gain.values()):.1f} to {max(gain.values()):.1f} dB below "
        "its value at the largest λ; (c) ranking by best validation error: "
        + " < ".join(f"{PAPER_NAMES[m]} ({best_db[m]:.1f} dB)" for m in order)
        + " (paper: all similar, BL-I and TS slightly less accurate).")


def _wind_data(sec, cls, quick, seed):
    """The stand-in's factors, scaled so that the paper's noise is -9 dB on the
    training set, and the split of the angles (Section 7.4)."""
    grid, rank = ((12, 10), 20) if quick else ((42, 36), 20)
    p = 2 * grid[0] * grid[1]
    theta, G = wind_field_factors(33, grid, rank, rng=seed)
    M = cls(p, rank)
    train = np.arange(0, 31, 3)                        # theta_1, theta_4, ..., theta_31
    valid = np.setdiff1d(np.arange(31), train)         # the 20 others inside [theta_1, theta_31]
    sigma = 0.05
    # One common scale so that the noise 0.05 N is -9 dB on the training set, as in the paper.
    target = len(train) * sigma ** 2 * (p * p + p) / 10 ** -0.9
    G = G * (target / float(np.sum(_psd_sq_norm(G[train])))) ** 0.25
    sec.notes.append(
        f"Data: `manifit.apps.data.wind_field_factors` (seed {seed}): a divergence-free Gaussian "
        f"random wind field on a {grid[0]} x {grid[1]} grid (p = {p} values: u then v at every "
        f"grid point) made of {rank} Fourier modes whose wave vectors rotate with the "
        "prevailing wind θ_i = (i-1)π/64, i = 1..33, with a turbulent amplitude spectrum; its "
        f"covariance C(θ) = G Gᵀ has rank {rank}. The original data of [13] are not public. "
        "The factors are scaled by one common constant so that the paper's noise 0.05 N "
        "amounts to -9 dB on the training set, as the paper reports." +
        (" (--quick: a smaller grid than the paper's 3024 values.)" if quick else ""))
    return M, G, train, valid, sigma, rank


def _interpolation_errors(M, G, odd, methods, bar):
    """Figs. 4 and 12: relative interpolation errors of C_1, C_3, ..., C_33 at
    lam = 1e-8, and the margin of Theorem 4.3 for Def. 4.1."""
    t = np.arange(len(odd), dtype=float)
    radius = np.asarray(M.injectivity_radius(G))
    errs, margin = {}, None
    for m in methods:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CutLocusWarning)
            c = make_smoothing_spline(M, t, G[odd], lam=1e-8, method=m)
        b = c(t)
        errs[m] = np.sqrt(_psd_sq_diff(G[odd], b) / _psd_sq_norm(G[odd]))
        if m == "bezier-midpoint":
            tv, ref = c.tangent_vectors, c.reference_index
            nrm = np.asarray(M.norm(G[odd][ref], tv))
            margin = np.array([nrm[ref == i].max() for i in range(len(odd))]) / (
                radius[odd] / 2)
        bar.update()
    return errs, margin


def _interpolation_report(sec, errs, margin, odd, methods, sv):
    """The table and the note of Figs. 4 and 12."""
    failed = errs["bezier-midpoint"] > 1e3 * np.median(
        np.concatenate([errs[m] for m in _FIVE])) + 1e-6
    rows = []
    for k, i in enumerate(odd):
        rows.append([f"C_{i + 1}", float(sv[i, -1]), float(margin[k])] +
                    [float(errs[m][k]) for m in methods])
    sec.tables.append(Table(
        "Figs. 4 and 12: relative interpolation error ||C_i - B(θ_i)||_F / ||C_i||_F, "
        "lam = 1e-8",
        ["point", "inj. radius σ_min(Y_i)", "max ||x̃_i|| / (r_i/2)"] +
        [PAPER_NAMES[m] for m in methods], rows,
        note="Theorem 4.3 guarantees interpolation for Def. 4.1 when ||x̃_i|| < r/2 "
             "(column 3 < 1); r_i = M.injectivity_radius(d_i) = σ_min of the factor."))
    if failed.any():
        sec.notes.append(
            "Def. 4.1 fails to interpolate at " + ", ".join(
                f"C_{odd[k] + 1}" for k in np.flatnonzero(failed)) +
            " (error several orders of magnitude above the others), as in the paper's "
            "Fig. 4 (C_13 there).")
    else:
        sec.notes.append(
            "Def. 4.1's interpolation failure is **not triggered** by this stand-in: every "
            "method, Def. 4.1 included, interpolates C_1, C_3, ..., C_33 to about "
            f"{max(float(e.max()) for e in errs.values()):.1e}. The sufficient condition of "
            "Theorem 4.3 is nevertheless violated by a factor "
            f"{float(margin.min()):.0f}-{float(margin.max()):.0f} (column 3): the data are "
            "close to the boundary of S₊(p, q) (σ_min ≈ "
            f"{float(sv[odd, -1].min()):.1e}), but the condition is far from necessary. "
            "The paper's failure at C_13 depends on its data, which we cannot reproduce.")
    sec.numbers.update(interp_error={m: float(e.max()) for m, e in errs.items()},
                       failed=bool(failed.any()), margin=(float(margin.min()),
                                                          float(margin.max())))


def _fig15_mse(M, G, train, valid, sigma, rank, lams_paper, seed, bar):
    """Fig. 15: training and validation MSE (dB) against the paper's λ, without and
    with noise; also the noise level before and after the rank projection."""
    rng = np.random.default_rng([seed, 74])
    noisy, noise_sq = [], 0.0
    for i in train:
        z, e = _noisy_factor(G[i], sigma, rng, rank)
        noisy.append(z)
        noise_sq += e
    noisy = np.array(noisy)
    raw_db = 10 * np.log10(noise_sq / float(np.sum(_psd_sq_norm(G[train]))))
    proj_db = _mse_db(G[train], noisy)
    tt = np.arange(len(train), dtype=float)
    tv_ = valid / 3.0
    mse = {}
    for noise, data in (("clean", G[train]), ("noisy", noisy)):
        for m in _FIVE:
            tr, va = [], []
            for lp in lams_paper:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", CutLocusWarning)
                    c = make_smoothing_spline(M, tt, data, lam=1.0 / lp, method=m)
                tr.append(_mse_db(G[train], c(tt)))
                va.append(_mse_db(G[valid], c(tv_)))
            mse[(noise, m)] = (np.array(tr), np.array(va))
            bar.update()
    return mse, raw_db, proj_db


def _fig15_report(sec, mse, lams_paper, rank, raw_db, proj_db):
    rows = []
    for noise in ("clean", "noisy"):
        for m in _FIVE:
            tr, va = mse[(noise, m)]
            k = int(np.argmin(va))
            rows.append([noise, PAPER_NAMES[m], tr[0], tr[-1], va[0], va[-1], float(va[k]),
                         f"{lams_paper[k]:g}"])
    sec.tables.append(Table(
        "Fig. 15: MSE (dB) on the training and validation sets against the paper's λ "
        f"(lam = 1/λ), λ from {lams_paper[0]:g} to {lams_paper[-1]:g}",
        ["data", "method", "train, smallest λ", "train, largest λ", "valid., smallest λ",
         "valid., largest λ", "best valid.", "best λ"], rows,
        note=f"Training set: θ_1, θ_4, ..., θ_31 (11 points, fitted at t = 0..10); validation: "
             f"the 20 other angles inside [θ_1, θ_31]. Noise: C + 0.05 (N + Nᵀ)/√2 with "
             f"N_lm ~ N(0, 1) (symmetrised to stay in the PSD cone), then the nearest rank-{rank} "
             f"PSD matrix; the noise is {raw_db:.1f} dB before that projection (paper: about "
             f"-9 dB) and {proj_db:.1f} dB after it."))
    sec.notes.append(_claims_74(mse, lams_paper))
    sec.numbers.update(mse={f"{k[0]}:{k[1]}": (v[0].tolist(), v[1].tolist())
                            for k, v in mse.items()},
                       lams_paper=lams_paper.tolist(), noise_db=(raw_db, proj_db))


def _write_csv_74(sec, out_dir, mse, lams_paper):
    import csv

    path = os.path.join(out_dir, "7.4_mse.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["data", "method", "paper_lambda", "train_mse_db", "valid_mse_db"])
        for (noise, m), (tr, va) in mse.items():
            for k, lp in enumerate(lams_paper):
                w.writerow([noise, m, repr(float(lp)), repr(float(tr[k])),
                            repr(float(va[k]))])
    sec.files += [path, sec.tables[0].csv(os.path.join(out_dir, "7.4_interpolation.csv"))]


def _figure_74(sec, out_dir, errs, odd, methods, mse, lams_paper):
    """Figs. 4/12 (interpolation errors) and 15 (MSE against λ) in one picture."""
    fig = _figure(10.5, 4.4)
    left, right = fig.subfigures(1, 2, width_ratios=[1, 2])
    ax = left.add_subplot()
    for m in methods:
        ax.semilogy(odd + 1, np.maximum(errs[m], 1e-17), marker="o", color=_COLORS[m],
                    linestyle=_STYLES[m], label=PAPER_NAMES[m], markersize=3)
    ax.set(xlabel="data point $i$ ($C_i$)", ylabel="relative interpolation error",
           title="Figs. 4/12: lam = 1e-8")
    left.legend(fontsize="x-small", loc="outside lower center", ncol=2)
    for k, noise in enumerate(("clean", "noisy")):
        ax = right.add_subplot(1, 2, 1 + k)
        for m in _FIVE:
            tr, va = mse[(noise, m)]
            ax.semilogx(lams_paper, tr, color=_COLORS[m], linestyle="-",
                        label=f"{PAPER_NAMES[m]} train")
            ax.semilogx(lams_paper, va, color=_COLORS[m], linestyle="--",
                        label=f"{PAPER_NAMES[m]} valid.")
        ax.set(xlabel=r"paper's $\lambda$ (= 1/lam)", ylabel="MSE (dB)",
               title=f"Fig. 15{'ab'[k]}: {'without' if k == 0 else 'with'} noise")
    right.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=5,
                 fontsize="x-small", title="Fig. 15: train solid, validation dashed")
    sec.files.append(_save(fig, os.path.join(out_dir, "7.4_fig4_12_15_wind.png")))


def section_74(out_dir=None, figures=True, quick=False, progress=True, seed=0,
               manifold_cls=None):
    """Section 7.4 (and Figs. 4, 12, 15): the synthetic wind field on FixedRankPSD."""
    from ... import manifolds

    sec = Section("7.4", "Section 7.4 and Figs. 4, 12, 15: wind-field covariances (synthetic "
                         "stand-in)")
    cls = manifold_cls or getattr(manifolds, "FixedRankPSD", None)
    if cls is None:
        sec.notes.append(
            "**Skipped**: this installation's `manifit.manifolds` has no `FixedRankPSD` (the "
            "manifold S₊(p, q) of the paper's Section 4.3), so the wind-field example cannot "
            "run. It runs as soon as that manifold is available.")
        sec.numbers["skipped"] = True
        return sec
    M, G, train, valid, sigma, rank = _wind_data(sec, cls, quick, seed)
    sv = np.linalg.svd(G, compute_uv=False)
    odd = np.arange(0, 33, 2)                          # Figs. 4 and 12: C_1, C_3, ..., C_33
    methods = ("bezier-midpoint",) + _FIVE
    lams_paper = np.logspace(-2, 8, 6 if quick else 11)
    bar = _Progress(len(methods) + 2 * len(_FIVE) * len(lams_paper), "7.4 wind field", progress)
    try:
        errs, margin = _interpolation_errors(M, G, odd, methods, bar)
        _interpolation_report(sec, errs, margin, odd, methods, sv)
        mse, raw_db, proj_db = _fig15_mse(M, G, train, valid, sigma, rank, lams_paper, seed, bar)
    finally:
        bar.close()
    _fig15_report(sec, mse, lams_paper, rank, raw_db, proj_db)
    if out_dir is not None:
        _write_csv_74(sec, out_dir, mse, lams_paper)
        if figures:
            _figure_74(sec, out_dir, errs, odd, methods, mse, lams_paper)
    return sec
