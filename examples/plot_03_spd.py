"""
Diffusion tensors (SPD matrices)
================================

Nine noisy 2 × 2 diffusion tensors whose principal axis turns while they stretch
and relax.  :class:`~manifit.manifolds.SPD` offers the affine-invariant and the
log-Euclidean metrics; both keep every fitted tensor positive definite, which a
componentwise spline does not guarantee.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import SPD

rng = np.random.default_rng(0)
t = np.arange(9.0)


def truth(s):
    phi, a = 0.25 * s, 0.9 * np.sin(0.5 * s)
    c, sn = np.cos(phi), np.sin(phi)
    R = np.stack([np.stack([c, -sn], -1), np.stack([sn, c], -1)], -2)
    ev = np.stack([np.exp(a), np.exp(-0.5 * a)], -1)
    return (R * ev[..., None, :]) @ np.swapaxes(R, -1, -2)


M = SPD(2)
P = truth(t)
e = 0.1 * rng.standard_normal((9, 2, 2))
y = M.exp(P, P @ (e + np.swapaxes(e, -1, -2)) / 2 @ P)   # noisy tensors, still SPD

fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
for ax, metric in zip(axes, ("affine", "log-euclidean")):
    curve = manifit.make_smoothing_spline(SPD(2, metric=metric), t, y, lam=0.3)
    manifit.plot.ellipses(curve, data=y, ax=ax, num=25)
    ax.set_title(f"metric = {metric!r}")
fig.tight_layout()

# %%
# Determinants along the fit: positive everywhere (the Euclidean spline of the
# matrix entries is shown for comparison).
s = np.linspace(0, 8, 400)
curve = manifit.make_smoothing_spline(M, t, y, lam=0.3)
flat = manifit.make_smoothing_spline(manifit.manifolds.Euclidean(2, 2), t, y, lam=0.3)
fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(s, np.linalg.det(curve(s)), label="SPD(2), affine")
ax.plot(s, np.linalg.det(flat(s)), ls="--", label="Euclidean(2, 2)")
ax.plot(s, np.linalg.det(truth(s)), ls=":", color="k", label="truth")
ax.set(xlabel="t", ylabel="det")
ax.legend()
fig.tight_layout()
print("min eigenvalue of the SPD fit:", np.linalg.eigvalsh(curve(s)).min())
