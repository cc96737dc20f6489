"""
The circle artefact and the unrolled spline
===========================================

Example 4.5 and Section 7.1 of the paper: five points on the circle at angles
−120°, 179°, 0°, 181°, 120°, fitted with ``lam = 1e-8`` (the paper's λ = 10⁸).
The methods of the paper map the data into tangent spaces at the data points; on
the circle each tangent space takes its own "short way round" to the other data,
and the curves pay for these inconsistent choices: the blend wiggles at the knots,
TS turns back.  The exact optimum (``method="unwrap"``) lifts the angles to −120°,
179°, 360°, 541°, 840°; its mirror image (the data are symmetric under a
reflection combined with time reversal) runs the other way round at the same cost.

:func:`manifit.fit_unrolled` carries each datum to every tangent space along the
chain of reference points and moves the references onto the curve: it reaches
the optimal value, on the mirror-image lift.  The numbers are the paper's Section 7.1 measure,
:func:`manifit.acceleration_norm`.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import Sphere

a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
t = np.arange(5.0)
y = np.stack([np.cos(a), np.sin(a)], -1)
S1 = Sphere(1)
lam = 1e-8

curves = {m: manifit.make_smoothing_spline(S1, t, y, lam=lam, method=m)
          for m in ("blend", "bl2", "tangent", "unwrap")}
curves["unrolled"] = manifit.fit_unrolled(S1, t, y, lam=lam)

fig, ax = plt.subplots(figsize=(7, 4))
for k, (name, curve) in enumerate(curves.items()):
    manifit.plot.circle(curve, data=y if name == "unwrap" else None, ax=ax, color=f"C{k}",
                        label=f"{name}: {manifit.acceleration_norm(curve):.2f}",
                        ls="--" if name == "unrolled" else "-")
ax.set_title("angle against time; legend: the Section 7.1 acceleration measure")
ax.legend(fontsize="small")
fig.tight_layout()

for name, curve in curves.items():
    print(f"{name:>9}: {manifit.acceleration_norm(curve):6.2f}")

# %%
# The blend and the unrolled spline in the plane.
fig, ax = plt.subplots(figsize=(4.5, 4.5))
for k, name in enumerate(("blend", "unrolled")):
    manifit.plot.circle(curves[name], data=y if k == 0 else None, ax=ax, kind="plane",
                        color=f"C{4 * k}", label=name)
ax.set_aspect("equal")
ax.legend()
fig.tight_layout()
