"""
Diffusion tensors (SPD matrices): no swelling
=============================================

Nine noisy 2 × 2 diffusion tensors along a fibre that turns by 45° between
samples while its shape stays the same: eigenvalues 4 and 1/4, determinant 1 (the
area of the diffusion ellipse).  :class:`~manifit.manifolds.SPD` offers the
affine-invariant and the log-Euclidean metrics.  The componentwise spline of the
matrix entries (a fit on ``Euclidean(2, 2)``) *swells*: between the samples its
tensors grow rounder and larger, their determinant far above that of any datum,
which a diffusion-tensor study would read as faster, less directed diffusion.
The numbers printed below are measured on the fits shown.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import SPD, Euclidean

rng = np.random.default_rng(0)
t = np.arange(9.0)


def tensors(phi, eigenvalues):
    """Symmetric matrices with the given eigenvalues, major axis at angle `phi`."""
    c, s = np.cos(phi), np.sin(phi)
    R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
    return (R * np.asarray(eigenvalues)[..., None, :]) @ np.swapaxes(R, -1, -2)


truth = tensors(np.radians(45.0) * t, np.broadcast_to([4.0, 0.25], (9, 2)))
e = 0.05 * rng.standard_normal((9, 2, 2))
y = SPD(2).exp(truth, truth @ (e + np.swapaxes(e, -1, -2)) / 2 @ truth)   # still SPD

lam = 0.05
fits = {"Euclidean(2, 2) (componentwise)": Euclidean(2, 2), "SPD(2), affine": SPD(2),
        "SPD(2), log-Euclidean": SPD(2, metric="log-euclidean")}
curves = {name: manifit.make_smoothing_spline(M, t, y, lam=lam) for name, M in fits.items()}

fig, axes = plt.subplots(3, 1, figsize=(9, 5.6), sharex=True, layout="constrained")
for ax, (name, curve) in zip(axes, curves.items()):
    manifit.plot.ellipses(curve, data=y, ax=ax, size=1.0, colorbar=ax is axes[-1],
                          legend=ax is axes[0])
    ax.set_title(name, loc="left", fontsize="medium")
    ax.set_xlabel("t" if ax is axes[-1] else "")

# %%
# The determinant along each fit, against the data's: the swelling in numbers.
s = np.linspace(0, 8, 801)
det = {name: np.linalg.det(curve(s)) for name, curve in curves.items()}
fig, ax = plt.subplots(figsize=(8, 3.2), layout="constrained")
for (name, d), ls in zip(det.items(), ("-", "--", ":")):
    ax.plot(s, d, ls=ls, label=name)
ax.plot(t, np.linalg.det(y), "o", color="k", label="data")
ax.set(xlabel="t", ylabel="det", ylim=(0, None))
ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))

dy = np.linalg.det(y)
print(f"data:   det from {dy.min():.2f} to {dy.max():.2f}")
for name, d in det.items():
    print(f"{name:>32}: det from {d.min():.2f} to {d.max():.2f} "
          f"(at most {d.max() / dy.max():.2f} x the largest datum's)")

# %%
# Definiteness.  A second fibre does not turn but thins abruptly: its smaller
# eigenvalue falls from 1 to 0.02 between ``t = 4`` and ``t = 5``.  The
# interpolating spline of the entries overshoots the fall; whether its smallest
# eigenvalue leaves the positive range is printed below.  The fits on SPD(2)
# overshoot too, but in the logarithms of the eigenvalues: they are curves of SPD
# matrices by construction.
minor = np.where(t < 4.5, 1.0, 0.02)
thin = tensors(np.zeros(9), np.stack([np.full(9, 2.0), minor], -1))
thin = SPD(2).exp(thin, thin @ (e + np.swapaxes(e, -1, -2)) / 4 @ thin)
fig, ax = plt.subplots(figsize=(8, 3.2), layout="constrained")
for (name, M), ls in zip(fits.items(), ("-", "--", ":")):
    low = np.linalg.eigvalsh(manifit.make_interp_spline(M, t, thin)(s))[:, 0]
    ax.plot(s, low, ls=ls, label=name)
    verdict = "positive definite" if low.min() > 0 else "NOT positive definite"
    print(f"{name:>32}: smallest eigenvalue {low.min():+.4f} -> {verdict}")
ax.plot(t, np.linalg.eigvalsh(thin)[:, 0], "o", color="k", label="data")
ax.axhline(0.0, color="0.5", lw=0.8)
ax.set(xlabel="t", ylabel="smallest eigenvalue")
ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.01, 0.5))
