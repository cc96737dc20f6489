"""The figures of ``manifit demo`` (and of the reproduction) and their captions.

Every caption is built from the numbers of :mod:`manifit.apps.measures` that it
states, so that it says what the figure shows; ``tests/test_figures.py`` checks
the claims.  Figures are :class:`matplotlib.figure.Figure` objects (no pyplot
state) saved at :data:`DPI` with tight margins.
"""

from __future__ import annotations

import numpy as np

from .._api import make_smoothing_spline
from ..manifolds import SE3, SO, SPD, Euclidean, Sphere
from . import measures
from .data import circle_example, plane_example, rotation_example, sphere_example, spd_example
from .measures import blend_halves

__all__ = ["DPI", "FIGURES", "PAPER_NAMES"]

_METHODS = ("bezier", "bezier-midpoint", "blend", "bl1", "bl2", "tangent")
#: The paper's names of the methods (Section 7).
PAPER_NAMES = {"bezier": "Bezier (Def. 4.7)", "bezier-midpoint": "Bezier (Def. 4.1)",
               "blend": "Blend", "bl1": "BL-I", "bl2": "BL-II", "tangent": "TS",
               "unwrap": "Opt"}
_COLORS = {"bezier": "C0", "bezier-midpoint": "C7", "blend": "C1", "bl1": "C2", "bl2": "C4",
           "tangent": "C6", "unwrap": "k"}
_STYLES = {"bezier": "-", "bezier-midpoint": ":", "blend": "-", "bl1": "--", "bl2": "-.",
           "tangent": "--", "unwrap": "-"}

#: Resolution of every saved figure (dots per inch).
DPI = 150
#: Width of the demo's figures (inches): about 1500 pixels at :data:`DPI`.
WIDTH = 10.0


def _figure(w=WIDTH, h=4.8):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def _save(fig, path):
    fig.savefig(path, dpi=DPI, bbox_inches="tight", pad_inches=0.06)
    return path


# ------------------------------------------------------------------------ S^2
def figure_sphere_lams(path, lams=(1e-4, 1e-2, 1.0)):
    """Fig. 3b: composite Bezier fits of the S^2 example for several lam."""
    from . import plot

    t, y = sphere_example()
    fig = _figure(WIDTH, 3.7)
    for i, lam in enumerate(lams):
        ax = fig.add_subplot(1, len(lams), i + 1, projection="3d")
        c = make_smoothing_spline(Sphere(2), t, y, lam=lam, method="bezier")
        plot.sphere(c, y, ax=ax, control_points=True, legend=False)
        ax.set_box_aspect((1, 1, 1), zoom=1.2)
        ax.set_title(f"lam = {lam:g} (paper $\\lambda$ = {1 / lam:g})")
    fig.suptitle("$S^2$: data (red), composite Bézier curve (blue), control points (green)")
    return _save(fig, path)


def sphere_caption(claims):
    """The caption of the S^2 figure, with the numbers of
    :func:`manifit.apps.measures.sphere_claims`."""
    (l0, a), (_, b), (l2, c) = claims.items()
    return (f"S² fits for three values of lam (paper Fig. 3b): lam = {l0:g} passes through the "
            f"red data (within {a['fit']:.1e}), lam = {l2:g} flattens the curve towards a "
            f"geodesic (∫|B''|² falls from {a['energy']:.3g} to {c['energy']:.3g}, the data "
            f"up to {c['fit']:.2f} away); the green control points follow.")


# ---------------------------------------------------------------------- circle
def figure_circle(path):
    """Figs. 5 and 11: the circle counterexample with every method, and blend's L, R."""
    from . import plot

    t, y = circle_example()
    M = Sphere(1)
    fig = _figure(WIDTH, 4.9)
    left, right = fig.subfigures(1, 2)
    ax = left.add_subplot()
    for m in _METHODS + ("unwrap",):
        c = make_smoothing_spline(M, t, y, lam=1e-8, method=m)
        plot.circle(c, ax=ax, color=_COLORS[m], linestyle=_STYLES[m], label=PAPER_NAMES[m],
                    linewidth=2.4 if m in ("blend", "unwrap") else 1.5)
    lo, hi = ax.get_ylim()
    lo, hi = lo - 0.06 * (hi - lo), hi + 0.06 * (hi - lo)     # room for the end markers
    ad = np.degrees(np.arctan2(y[:, 1], y[:, 0]))
    for k in range(int(np.floor((lo - 180) / 360)), int(np.ceil((hi + 180) / 360)) + 1):
        a = ad + 360.0 * k
        keep = (a >= lo) & (a <= hi)
        ax.plot(t[keep], a[keep], "o", color="#d62728", mfc="none", markersize=7,
                label=r"data (every copy $\xi_i + 360k$)" if k == 0 else None, zorder=5)
    c41 = make_smoothing_spline(M, t, y, lam=1e-8, method="bezier-midpoint")
    a41 = np.degrees(np.unwrap(np.arctan2(c41(t)[:, 1], c41(t)[:, 0])))
    ax.annotate("Def. 4.1 misses $d_2$", xy=(t[2], a41[2]), xytext=(t[2] + 0.5, 80.0),
                fontsize="small", arrowprops=dict(arrowstyle="->", color="0.3"))
    ax.set_ylim(lo, hi)
    ax.set_title(r"Example 4.5, lam = 1e-8: angle $\xi(t)$ of every method")
    ax.set(xlabel="$t$", ylabel="angle (degrees)", xticks=t)
    left.legend(fontsize="small", ncol=3, loc="outside lower center")
    ax = right.add_subplot()
    c = make_smoothing_spline(M, t, y, lam=1e-8, method="blend")
    s = np.linspace(0, 4, 801)
    L, R = blend_halves(c, s)
    for arr, name, st in ((c(s), "$B(t)$ (blend)", "-"), (L, r"$L(t)$, in $T_{d_i}M$", "--"),
                          (R, r"$R(t)$, in $T_{d_{i+1}}M$", ":")):
        ax.plot(s, np.degrees(np.unwrap(np.arctan2(arr[:, 1], arr[:, 0]))), st, label=name,
                linewidth=2)
    a = np.degrees(np.unwrap(np.arctan2(c(s)[:, 1], c(s)[:, 0])))
    ax.plot(t, ad + 360 * np.round((np.interp(t, s, a) - ad) / 360), "o", color="#d62728",
            label="data")
    ax.set(xlabel="$t$", ylabel="angle (degrees)", xticks=t,
           title="Fig. 11b: blend = geodesic average of $L$ and $R$")
    right.legend(fontsize="small", loc="outside lower center", ncol=2)
    return _save(fig, path)


def circle_caption(claims):
    """The caption of the circle figure, with the numbers of
    :func:`manifit.apps.measures.circle_claims`."""
    others = [m for m in claims if m not in ("LR", "bezier-midpoint")]
    ok = max(float(np.max(claims[m]["miss"])) for m in others)
    m41 = claims["bezier-midpoint"]["miss"]
    i41 = int(np.argmax(m41))
    opt, ts = claims["unwrap"], claims["tangent"]
    acc2 = min(claims[m]["acc"] for m in others if m != "unwrap")
    lr = claims["LR"]
    return (f"Circle counterexample (Figs. 5 and 11): every method but Def. 4.1 ('Bezier "
            f"(Def. 4.1)', grey dotted) passes through the data angles (within {ok:.1e}°); "
            f"Def. 4.1 misses d_{i41} (t = {i41}) by {m41[i41]:.0f}°. Bezier (Def. 4.7), "
            f"Blend, BL-I and BL-II turn {claims['bezier']['winding']:.0f}°; TS turns back "
            f"and forth ({ts['reversals']} reversals, {ts['winding']:+.0f}° in all); Opt "
            f"winds the other way round ({opt['winding']:+.0f}°) with the smallest "
            f"acceleration ({opt['acc']:.1f}, next {acc2:.1f}). Right: the blend is the "
            f"geodesic average of two curves L and R that meet at the data and disagree by "
            f"up to {lr.max():.0f}° inside a segment ({lr[0]:.0f}° between t = 0 and 1).")


# ----------------------------------------------------------------------- plane
def figure_plane(path):
    """Fig. 13: R^2 curves and speeds of the six methods against SciPy's spline, with
    marks at t = k/2 where every method meets SciPy's spline."""
    from scipy.interpolate import make_smoothing_spline as scipy_spline

    t, y = plane_example()
    lam = 0.01
    ref = scipy_spline(t, y, lam=lam)
    s = np.linspace(t[0], t[-1], 801)
    half = np.arange(t[0], t[-1] + 1e-9, 0.5)
    fig = _figure(WIDTH, 4.5)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for m in _METHODS:
        c = make_smoothing_spline(Euclidean(2), t, y, lam=lam, method=m)
        b, v = c(s), c(s, nu=1)
        kw = dict(color=_COLORS[m], linestyle=_STYLES[m], label=PAPER_NAMES[m],
                  linewidth=1.6)
        ax1.plot(b[:, 0], b[:, 1], **kw)
        ax2.plot(s, np.linalg.norm(v, axis=-1), **kw)
        if m in ("bl1", "bl2"):          # the same path at another speed: mark equal times
            q = c(np.arange(t[0], t[-1] + 1e-9, 0.25))
            ax1.plot(q[:, 0], q[:, 1], "|", color=_COLORS[m], markersize=9, mew=1.5)
    r = ref(np.arange(t[0], t[-1] + 1e-9, 0.25))
    ax1.plot(*ref(s).T, color="k", linewidth=4, alpha=0.25, label="SciPy $B^*$", zorder=0)
    ax1.plot(r[:, 0], r[:, 1], "_", color="k", markersize=9, mew=1.5, label="$t = k/4$ marks")
    ax1.plot(*ref(half).T, "s", color="k", mfc="none", markersize=8,
             label="$t = k/2$: all meet")
    ax2.plot(s, np.linalg.norm(ref(s, nu=1), axis=-1), color="k", linewidth=4, alpha=0.25,
             label="SciPy $|B^{*\\prime}(t)|$", zorder=0)
    for x in half:
        ax2.axvline(x, color="0.85", linewidth=0.8, zorder=-1)
    ax1.plot(*y.T, "o", color="#d62728", label="data")
    ax1.set(title=r"$\mathbb{R}^2$, lam = 0.01 (paper $\lambda$ = 100): curves", xlabel="$x$",
            ylabel="$y$")
    ax1.set_aspect("equal", adjustable="datalim")
    ax2.set(title="speeds $|B'(t)|$ (grey lines: $t = k/2$)", xlabel="$t$", ylabel="speed")
    handles, labels = ax1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=5, fontsize="small")
    return _save(fig, path)


def plane_caption(claims):
    """The caption of the R^2 figure, stating the numbers of
    :func:`manifit.apps.measures.plane_claims`."""
    same = max(claims[m]["same_times"] for m in ("bezier", "blend", "tangent"))
    path = max(claims[m]["path"] for m in ("bl1", "bl2"))
    b1, b2 = claims["bl1"], claims["bl2"]
    half = max(c["half_times"] for c in claims.values())
    return (f"R² (Fig. 13): Bezier, Blend and TS are SciPy's spline (thick grey; within "
            f"{same:.1e} at the same times) and share its speed. BL-I and BL-II follow the "
            f"same path (at most {path:.4f} from SciPy's path) at other speeds (largest speed "
            f"difference {b1['speed']:.2f} for BL-I, {b2['speed']:.2f} for BL-II), so at "
            f"equal times they are up to {b1['same_times']:.3f} and {b2['same_times']:.3f} "
            f"apart (ticks every t = 1/4); every method meets SciPy's spline at "
            f"t = k/2 (squares; within {half:.1e}).")


# ------------------------------------------------------------ rotations, poses
def _gaps(ax, t, gap, label, color="0.25"):
    ax.vlines(t, 0, gap, color=color, linewidth=2)
    ax.plot(t, gap, "o", color=color, markersize=4, label=label)


def figure_frames(path):
    """An SO(3) trajectory (the blended spline of noisy attitudes) as moving body frames,
    with the angle between fit and data and the fit's angular speed below."""
    from . import plot

    t, y, _ = rotation_example()
    c = make_smoothing_spline(SO(3), t, y, lam=0.3, method="blend")
    cl = measures.so3_claims()
    fig = _figure(WIDTH, 4.0)
    top, bot = fig.subplots(2, 1, height_ratios=[1.1, 1], sharex=True)
    plot.frames(c, y, ax=top)
    top.set_aspect("equal", adjustable="datalim")      # x shared: only y is adjusted
    top.set(xlabel=None, title="SO(3): blended spline, lam = 0.3, frames at the 10 data times")
    _gaps(bot, t, cl["fit_data"], "angle fit – datum")
    bot.set(xticks=t, xlabel="$t$", ylabel="angle fit – datum (°)", ylim=(0, None))
    spd = bot.twinx()
    spd.plot(cl["s"], cl["speed_s"], color="C1", linewidth=1.6,
             label=r"angular speed of the fit $|\omega(t)|$")
    spd.set_ylabel("angular speed (°/unit $t$)", color="C1")
    spd.set_ylim(0, None)
    h0, l0 = bot.get_legend_handles_labels()
    h1, l1 = spd.get_legend_handles_labels()
    spd.legend(h0 + h1, l0 + l1, loc="center left", bbox_to_anchor=(1.12, 0.5),
               frameon=False, fontsize="small")
    return _save(fig, path)


def so3_caption(cl):
    """The caption of the SO(3) figure, with the numbers of
    :func:`manifit.apps.measures.so3_claims`."""
    n = len(cl["t"])
    return (f"SO(3) as moving body frames: at each of the {n} data times t = 0..{n - 1} the "
            f"fitted frame (solid arrows, upper row) and the noisy data frame (dashed, faded, "
            f"same colour per axis, row below) are {cl['fit_data'].min():.1f}° to "
            f"{cl['fit_data'].max():.1f}° apart (lower panel); this gap is the smoothing: the fit is "
            f"{cl['fit_truth'].mean():.1f}° from the noise-free attitudes on average, the "
            f"data {cl['data_truth'].mean():.1f}°. The fitted frames turn steadily, at "
            f"{cl['speed'][0]:.0f} to {cl['speed'][1]:.0f} degrees per unit time.")


def figure_se3(path):
    """SE(3) camera poses: fitted frames at the data times in 3-D, and how far the fit
    looks away from the object."""
    from . import plot

    t, y, _ = measures.se3_example()
    c = make_smoothing_spline(SE3(), t, y, lam=0.05, method="blend")
    cl = measures.se3_claims()
    fig = _figure(WIDTH, 4.6)
    left, right = fig.subfigures(1, 2, width_ratios=[1.5, 1])
    ax = left.add_subplot(projection="3d")
    plot.frames(c, y, ax=ax, scale=0.25)
    ax.view_init(elev=30, azim=-50)
    ax.set_title("SE(3): camera poses, lam = 0.05")
    ax = right.add_subplot()
    ax.plot(cl["s"], cl["look_s"], color="C0", linewidth=1.6,
            label="fitted z axis to the origin (°)")
    _gaps(ax, t, cl["rot_data"], "attitude fit – datum (°)")
    ax.set(xlabel="$t$", ylabel="degrees", xticks=t, ylim=(0, None))
    right.legend(loc="outside lower center", fontsize="small", ncol=1)
    return _save(fig, path)


def se3_caption(cl):
    """The caption of the SE(3) figure, with the numbers of
    :func:`manifit.apps.measures.se3_claims`."""
    return (f"SE(3) camera poses (a camera circling an object, {len(cl['t'])} noisy poses): "
            f"the fitted frames (solid) at the data times are within "
            f"{cl['pos_data'].max():.3f} in position and {cl['rot_data'].max():.1f}° in "
            f"attitude of the measured poses (dashed, faded); the fitted origins are "
            f"{cl['pos_truth'].mean():.3f} from the true positions on average (the data "
            f"{cl['pos_data_truth'].mean():.3f}), and the fitted camera keeps looking at the "
            f"object: its z axis is within {cl['look']:.1f}° of the direction to the origin "
            f"all along the curve (right).")


def figure_ellipses(path):
    """An SPD(2) series (diffusion-tensor-like) as ellipses, data and fit."""
    from . import plot

    t, y, _ = spd_example()
    c = make_smoothing_spline(SPD(2), t, y, lam=0.1, method="blend")
    fig = _figure(WIDTH, 2.6)
    ax = fig.add_subplot()
    plot.ellipses(c, y, ax=ax, num=17, size=0.95)
    ax.set(xticks=t, title="SPD(2): blended spline (filled, colour = time) and data tensors "
                           "(red dashed), lam = 0.1")
    return _save(fig, path)


def spd_caption(cl):
    """The caption of the SPD(2) figure, with the numbers of
    :func:`manifit.apps.measures.spd_claims`."""
    return (f"SPD(2) as ellipses: the fitted tensors (filled, colour = time; 17 of them, at the "
            f"{len(cl['t'])} data times and halfway between) stretch (eigenvalue ratio "
            f"{cl['ratio'][0]:.2f} to {cl['ratio'][1]:.2f}) and turn (the major axis by "
            f"{cl['turn']:.0f}° while the ratio exceeds 1.5) and pass near the noisy data "
            f"tensors (red dashed; affine-invariant distance at most "
            f"{cl['fit_data'].max():.2f}); the fit is {cl['fit_truth'].mean():.3f} from the "
            f"noise-free tensors on average, the data {cl['data_truth'].mean():.3f}.")


#: The demo's figures: (file name, draw(path), claims(), caption(claims)).
FIGURES = [
    ("sphere_lam.png", figure_sphere_lams, measures.sphere_claims, sphere_caption),
    ("circle_methods.png", figure_circle, measures.circle_claims, circle_caption),
    ("plane_methods.png", figure_plane, measures.plane_claims, plane_caption),
    ("so3_frames.png", figure_frames, measures.so3_claims, so3_caption),
    ("se3_frames.png", figure_se3, measures.se3_claims, se3_caption),
    ("spd_ellipses.png", figure_ellipses, measures.spd_claims, spd_caption),
]
