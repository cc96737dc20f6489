"""
Choosing ``lam``: the GCV curve
===============================

``lam=None`` chooses the smoothing parameter by generalized cross-validation, as
:func:`scipy.interpolate.make_smoothing_spline` does, with the manifold residuals
``dist(B(t_i), y_i)``.  :func:`manifit.cross_validate` returns the score for any
list of ``lam`` (here for the GCV, leave-one-out and 5-fold criteria), and
:func:`manifit.select_lam` the choice alone.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import Sphere

rng = np.random.default_rng(4)
S2 = Sphere(2)
t = np.linspace(0, 6, 40)
truth = np.stack([np.cos(t) * np.cos(0.4 * np.sin(t)), np.sin(t) * np.cos(0.4 * np.sin(t)),
                  np.sin(0.4 * np.sin(t))], -1)
y = S2.exp(truth, S2.random_tangent(truth, rng, 0.08))

lams = np.logspace(-5, 2, 29)
fig, ax = plt.subplots(figsize=(7, 3.5))
for criterion in ("gcv", "loo", "kfold"):
    scores = manifit.cross_validate(S2, t, y, lams=lams, criterion=criterion)
    lam, _, _ = manifit.select_lam(S2, t, y, criterion=criterion)
    line, = ax.plot(lams, scores / np.nanmin(scores), label=criterion)
    ax.axvline(lam, color=line.get_color(), ls=":")
    print(f"{criterion:>5}: lam = {lam:.3g}")
ax.set(xscale="log", yscale="log", xlabel="lam", ylabel="score / its minimum")
ax.legend()
fig.tight_layout()

# %%
# The curve fitted with the GCV choice (``lam=None``) keeps its search in
# ``curve.lam_search``: the values tried, their scores and the criterion.
curve = manifit.make_smoothing_spline(S2, t, y)
tried, scores, criterion = curve.lam_search
print(f"chosen lam = {curve.lam:.3g} by {criterion} among {len(tried)} values")
s = np.linspace(0, 6, 400)
truth_s = np.stack([np.cos(s) * np.cos(0.4 * np.sin(s)), np.sin(s) * np.cos(0.4 * np.sin(s)),
                    np.sin(0.4 * np.sin(s))], -1)
print("mean distance to the truth: data", S2.dist(y, truth).mean(),
      "fit", S2.dist(curve(s), truth_s).mean())
ax = manifit.plot.sphere(curve, data=y, control_points=False)
ax.set_title(f"GCV choice, lam = {curve.lam:.3g}")
