"""
Choosing ``lam``: what the automatic choice achieves, and how to check it
=========================================================================

``lam=None`` chooses the smoothing parameter by generalized cross-validation, as
:func:`scipy.interpolate.make_smoothing_spline` does, with the manifold residuals
``dist(B(t_i), y_i)``.  With the default method the scores are those of the
curve returned (the exact minimiser of objective (1) at each value tried), and
the ``lam`` returned is the one of lowest score among the values recorded in
``curve.lam_search``.  Here: noisy directions going once round the sphere and
back, about 9 degrees apart.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import Sphere

rng = np.random.default_rng(4)
S2 = Sphere(2)


def truth(t):
    return np.stack([np.cos(t) * np.cos(0.4 * np.sin(t)), np.sin(t) * np.cos(0.4 * np.sin(t)),
                     np.sin(0.4 * np.sin(t))], -1)


t = np.linspace(0, 6, 40)
y = S2.exp(truth(t), S2.random_tangent(truth(t), rng, 0.08))
s = np.linspace(0, 6, 400)

curve = manifit.make_smoothing_spline(S2, t, y)
tried, scores, criterion = curve.lam_search
best = tried[np.argmin(scores)]
print(f"chosen lam = {curve.lam:.3g} by {criterion} among {len(tried)} values; "
      f"lowest score recorded at lam = {best:.3g}")
print(f"mean distance to the truth: data {S2.dist(y, truth(t)).mean():.4f}, "
      f"fit {S2.dist(curve(s), truth(s)).mean():.4f}")

# %%
# The scores of the search, and the same criterion on a grid of fixed values
# (:func:`manifit.cross_validate`, which scores the default method's own curve
# too): the choice sits at their minimum.
grid = np.logspace(-3, 5, 17)
on_grid = manifit.cross_validate(S2, t, y, lams=grid)
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(grid, on_grid, "-", color="0.6", label="cross_validate on a grid")
ax.plot(tried, scores, "o", ms=4, label="curve.lam_search")
ax.axvline(curve.lam, color="C3", ls=":", label=f"chosen lam = {curve.lam:.3g}")
ax.set(xscale="log", yscale="log", xlabel="lam", ylabel="GCV")
ax.legend()

# %%
# How to check a choice on your own data: fit on half the points (the even ones)
# and measure the distance to the held-out half, for the automatic choice and for
# fixed values.  The automatic choice should be close to the best fixed value.
train, test = slice(0, None, 2), slice(1, -1, 2)


def held_out(lam):
    c = manifit.make_smoothing_spline(S2, t[train], y[train], lam=lam)
    return float(np.mean(S2.dist(c(t[test]), y[test]) ** 2)), c.lam


auto, auto_lam = held_out(None)
fixed = {lam: held_out(lam)[0] for lam in (1e-2, 1e-1, 1.0, 10.0, 1e2, 1e3, 1e4)}
best_fixed = min(fixed, key=fixed.get)
print(f"held-out mean squared distance: automatic (lam = {auto_lam:.3g}) {auto:.5f}; "
      f"best fixed (lam = {best_fixed:g}) {fixed[best_fixed]:.5f}")
for lam, err in fixed.items():
    print(f"  lam = {lam:g}: {err:.5f}")

# %%
# The curve of the automatic choice, with the data.
ax = manifit.plot.sphere(curve, data=y, control_points=False)
ax.set_title(f"GCV choice, lam = {curve.lam:.3g}")
