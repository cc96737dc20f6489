"""
Subspaces on the Grassmann manifold
===================================

A two-dimensional subspace of R⁴ drifts in time — for instance the span of the
two leading principal components of a slowly changing signal.  Each datum is an
orthonormal basis estimated from noisy samples, in an arbitrary basis of the
subspace: :class:`~manifit.manifolds.Grassmann` depends only on the subspace, so
the fit does not care which basis each datum happens to use.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import Grassmann

rng = np.random.default_rng(1)
G = Grassmann(4, 2)
t = np.arange(10.0)


def true_basis(s):
    """Span of (cos a e1 + sin a e3, cos b e2 + sin b e4)."""
    s = np.asarray(s, dtype=float)
    a, b = 0.15 * s, 0.1 * s + 0.2 * np.sin(0.5 * s)
    u = np.stack([np.cos(a), 0 * a, np.sin(a), 0 * a], -1)
    v = np.stack([0 * b, np.cos(b), 0 * b, np.sin(b)], -1)
    return np.stack([u, v], -1)                               # (..., 4, 2)


y = true_basis(t) + 0.05 * rng.standard_normal((10, 4, 2))
y, _ = np.linalg.qr(y)                                         # orthonormal bases
spin = rng.uniform(0, 2 * np.pi, 10)                           # arbitrary basis per datum
rot = np.stack([np.stack([np.cos(spin), -np.sin(spin)], -1),
                np.stack([np.sin(spin), np.cos(spin)], -1)], -2)
y = y @ rot

curve = manifit.make_smoothing_spline(G, t, y, lam=0.5)
s = np.linspace(0, 9, 300)


def projector(X):
    return X @ np.swapaxes(X, -1, -2)


# The same subspaces in other bases: the fitted subspaces do not change.
spin2 = rng.uniform(0, 2 * np.pi, 10)
rot2 = np.stack([np.stack([np.cos(spin2), -np.sin(spin2)], -1),
                 np.stack([np.sin(spin2), np.cos(spin2)], -1)], -2)
other = manifit.make_smoothing_spline(G, t, y @ rot2, lam=0.5)
print("other bases of the data: the fitted projectors differ by at most "
      f"{np.abs(projector(other(s)) - projector(curve(s))).max():.1e}")


def principal_angles(X, Y):
    """Principal angles between the subspaces spanned by X and Y (degrees)."""
    sv = np.linalg.svd(np.swapaxes(X, -1, -2) @ Y, compute_uv=False)
    return np.degrees(np.arccos(np.clip(sv, -1, 1)))


fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
ang = principal_angles(curve(s), true_basis(s))
ax.plot(s, ang[:, 0], label="fit vs truth, largest angle")
ax.plot(s, ang[:, 1], label="fit vs truth, smallest angle")
ax.plot(t, principal_angles(y, true_basis(t))[:, 0], "o", label="data vs truth, largest")
ax.set(xlabel="t", ylabel="principal angle (degrees)")
ax.legend(fontsize="small")
print(f"mean distance to the truth: data {G.dist(y, true_basis(t)).mean():.3f}, "
      f"fit {G.dist(curve(t), true_basis(t)).mean():.3f}")

# %%
# The projector ``X Xᵀ`` is what identifies the subspace; its entries along the
# curve are smooth even though the data bases jump.
P = projector(curve(s))
fig, ax = plt.subplots(figsize=(7, 3), layout="constrained")
for i, j in ((0, 0), (0, 2), (1, 3), (2, 2)):
    ax.plot(s, P[:, i, j], label=f"P[{i}, {j}]")
ax.set(xlabel="t", ylabel="projector entries")
ax.legend(ncol=4, fontsize="small")
