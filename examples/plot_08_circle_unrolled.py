"""
The circle artefact and the unrolled spline
===========================================

Example 4.5 and Section 7.1 of the paper: five points on the circle at angles
−120°, 179°, 0°, 181°, 120°, fitted with ``lam = 1e-8`` (the paper's λ = 10⁸).
The methods of the paper map the data into tangent spaces at the data points; on
the circle each tangent space takes its own "short way round" to the other data,
and the curves pay for these inconsistent choices: the blend wiggles at the knots,
TS turns back.  The exact optimum (``method="unwrap"``) lifts the angles to −120°,
179°, 360°, 541°, 840°.  Turning one full turn per unit time less, through −120°,
−181°, −360°, −539°, −600°, costs the same: the two lifts differ by the linear
function 360° t, which has no acceleration, and the second runs the other way round.

:func:`manifit.fit_unrolled` carries each datum to every tangent space along the
chain of reference points and moves the references onto the curve: it reaches
the optimal value, on that second lift.  The numbers are the paper's Section 7.1 measure,
:func:`manifit.acceleration_norm`, the angles each curve passes through at the
data times and how often it turns back, printed below.  The paper's methods say
that they lift far data the short way round with a :class:`~manifit.BranchWarning`
(counted below).
"""

import warnings

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import Sphere

a = np.deg2rad([-120.0, 179.0, 0.0, 181.0, 120.0])
t = np.arange(5.0)
y = np.stack([np.cos(a), np.sin(a)], -1)
S1 = Sphere(1)
lam = 1e-8

curves, branch = {}, {}
for m in ("blend", "bl2", "tangent", "unwrap"):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", manifit.BranchWarning)
        curves[m] = manifit.make_smoothing_spline(S1, t, y, lam=lam, method=m)
    branch[m] = sum(issubclass(w.category, manifit.BranchWarning) for w in caught)
curves["unrolled"] = manifit.fit_unrolled(S1, t, y, lam=lam)
print("BranchWarnings:", branch)

fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for k, (name, curve) in enumerate(curves.items()):
    manifit.plot.circle(curve, data=y if name == "unwrap" else None, ax=ax, color=f"C{k}",
                        label=f"{name}: {manifit.acceleration_norm(curve):.2f}",
                        ls="--" if name == "unrolled" else "-")
ax.set_title("angle against time; legend: the Section 7.1 acceleration measure")
ax.legend(fontsize="small")

s = np.linspace(0, 4, 801)
for name, curve in curves.items():
    b = curve(s)
    angle = np.degrees(np.unwrap(np.arctan2(b[:, 1], b[:, 0])))
    turns = np.count_nonzero(np.diff(np.sign(np.diff(angle))) != 0)
    print(f"{name:>9}: measure {manifit.acceleration_norm(curve):6.2f}; angles at the data "
          f"{np.round(angle[::200] - 360 * np.round(angle[0] / 360)).astype(int)}; "
          f"{turns} reversals of direction")

# %%
# The blend and the unrolled spline in the plane.
fig, ax = plt.subplots(figsize=(4.5, 4.5), layout="constrained")
for k, name in enumerate(("blend", "unrolled")):
    manifit.plot.circle(curves[name], data=y if k == 0 else None, ax=ax, kind="plane",
                        color=f"C{4 * k}", label=name)
ax.set_aspect("equal")
ax.legend()
