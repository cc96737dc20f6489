"""
Low-rank covariance matrices (a wind field)
===========================================

The paper's Section 7.4 interpolates covariance matrices of a wind field, of size
3024 and rank 20, known at a few prevailing-wind angles.  Here is a small synthetic
version: a divergence-free random wind field on a 12 × 10 grid (240 values), of
rank 6, whose anisotropy rotates with the wind angle θ.  The matrices are points
of :class:`~manifit.manifolds.FixedRankPSD` given by their factors ``Y``
(``C = Y Yᵀ``); the factor of size ``p × q`` is all that is ever stored, never
the ``p × p`` matrix.

We keep every other angle, fit a curve through (``lam = 0``) or near
(``lam > 0``) the noisy matrices, and compare the left-out matrices with the fit.
"""

import warnings

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import FixedRankPSD, factor_from_covariance

rng = np.random.default_rng(0)
nx, ny, rank = 12, 10, 6
gx, gy = np.meshgrid(np.arange(nx) - (nx - 1) / 2, np.arange(ny) - (ny - 1) / 2,
                     indexing="ij")
xy = np.stack([gx.ravel(), gy.ravel()], -1)                      # (120, 2) grid points
cyc = np.stack([rng.standard_normal(rank), 3 * rng.standard_normal(rank)], -1)
k0 = 2 * np.pi * (cyc + np.sign(cyc) * [0.25, 0.75]) / max(nx, ny)
amp = np.linalg.norm(k0, axis=-1) ** -0.5       # a flatter spectrum than turbulence
phase = rng.uniform(0, 2 * np.pi, rank)


def covariance_factor(theta):
    """Factor G (240 x rank) of the wind field's covariance at wind angle theta."""
    c, s = np.cos(theta), np.sin(theta)
    k = k0 @ np.array([[c, s], [-s, c]])                          # rotated wave vectors
    sn = -np.sin(xy @ k.T + phase) * amp / amp.max()
    return np.concatenate([sn * k[:, 1], -sn * k[:, 0]], axis=0)  # (u, v) of each mode


theta = np.arange(17) * np.pi / 64
G = np.stack([covariance_factor(a) for a in theta])               # (17, 240, 6)
C = G @ np.swapaxes(G, -1, -2)
N = rng.standard_normal(C.shape)
noisy = C + 0.002 * (N + np.swapaxes(N, -1, -2)) / 2
M = FixedRankPSD(2 * nx * ny, rank)
Y = factor_from_covariance(noisy, rank)                           # (17, 240, 6)

# FixedRankPSD guarantees a unique logarithm only within sigma_min(Y) of Y (its
# local injectivity radius).  That condition is sufficient, not necessary, and these
# data exceed it, as the paper's do (Section 7.4): manifit says so with a
# CutLocusWarning.  We check the fits against the true matrices instead, and
# count that one warning here rather than print it at every fit.

known = np.arange(0, 17, 2)                                       # 9 angles kept
t = theta[known]


def rel_error(Yfit, k):
    D = Yfit @ Yfit.T - C[k]
    return np.linalg.norm(D) / np.linalg.norm(C[k])


lams = [0.0, 1e-5, 1e-4, 1e-3]
errors = []
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always", manifit.CutLocusWarning)
    for lam in lams:
        curve = manifit.make_smoothing_spline(M, t, Y[known], lam=lam)
        fit = curve(theta)
        errors.append([rel_error(fit[k], k) for k in range(17)])
errors = np.array(errors)
cut = [w for w in caught if issubclass(w.category, manifit.CutLocusWarning)]
print(f"{len(cut)} of the {len(lams)} fits raised a CutLocusWarning; the first says:\n"
      f"  {str(cut[0].message).split(';')[0]}")

fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
for lam, e in zip(lams, errors):
    ax.plot(np.degrees(theta), e, marker=".", label=f"lam = {lam:g}")
ax.plot(np.degrees(t), [rel_error(Y[k], k) for k in known], "ko", label="noisy data")
ax.set(xlabel="wind angle θ (degrees)", ylabel="‖B Bᵀ − C‖ / ‖C‖", yscale="log")
ax.legend(fontsize="small")
left_out = np.setdiff1d(np.arange(17), known)
for lam, e in zip(lams, errors):
    print(f"lam = {lam:<7g} mean relative error at the left-out angles {e[left_out].mean():.4f}")

# %%
# The covariance of the ``u`` component between the grid centre and every other
# grid point, for the fitted matrix at an angle that is not in the data.
k = 6
with warnings.catch_warnings():                # the CutLocusWarning counted above
    warnings.simplefilter("ignore", manifit.CutLocusWarning)
    curve = manifit.make_smoothing_spline(M, t, Y[known], lam=1e-5)
Yk = curve(theta[k])
centre = (nx // 2) * ny + ny // 2
fig, axes = plt.subplots(1, 2, figsize=(7, 3), layout="constrained")
for ax, mat, title in ((axes[0], C[k], "truth"), (axes[1], Yk @ Yk.T, "fit")):
    ax.imshow(mat[centre, :nx * ny].reshape(nx, ny).T, origin="lower", cmap="RdBu_r")
    ax.set_title(f"{title}, θ = {np.degrees(theta[k]):.1f}°")
    ax.set_xticks([])
    ax.set_yticks([])
