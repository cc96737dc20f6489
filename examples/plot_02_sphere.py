"""
A trajectory on the sphere
==========================

Seven noisy directions on :class:`~manifit.manifolds.Sphere` ``(2)``: the
default method for three values of ``lam``, drawn on one Axes.  Small ``lam``
follows the data; larger ``lam`` trades the distance to the data for a smaller
acceleration.
"""

import matplotlib.pyplot as plt
import numpy as np

import manifit
from manifit.manifolds import Sphere

rng = np.random.default_rng(0)
t = np.arange(7.0)
lon, lat = 0.45 * t, 0.5 * np.sin(0.9 * t)
x = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], -1)
S2 = Sphere(2)
y = S2.projection(x + 0.05 * rng.standard_normal(x.shape))

fig = plt.figure(figsize=(6, 6), layout="constrained")
ax = fig.add_subplot(projection="3d")
for lam, color in ((1e-4, "C0"), (1e-1, "C1"), (1.0, "C2")):
    curve = manifit.make_smoothing_spline(S2, t, y, lam=lam)
    manifit.plot.sphere(curve, data=y if lam == 1e-4 else None, ax=ax, color=color,
                        control_points=False, wireframe=lam == 1e-4, label=f"lam = {lam:g}")
ax.legend(loc="upper left")

# %%
# The speed along each curve, ``‖curve(s, nu=1)‖``: the roughness that ``lam`` trades
# against the distance to the data.
s = np.linspace(0, 6, 300)
fig, ax = plt.subplots(figsize=(6, 3), layout="constrained")
for lam, color in ((1e-4, "C0"), (1e-1, "C1"), (1.0, "C2")):
    curve = manifit.make_smoothing_spline(S2, t, y, lam=lam)
    ax.plot(s, S2.norm(curve(s), curve(s, nu=1)), color=color, label=f"lam = {lam:g}")
ax.set(xlabel="t", ylabel="speed")
ax.legend()

# %%
# Towards a geodesic.  As ``lam`` grows, the methods that move their reference
# points onto the curve (``"unrolled"``, ``"variational"``) tend to the geodesic
# regression of the data: their mean squared acceleration (a geodesic has none)
# falls towards zero.  The paper's blend keeps its tangent spaces at the data, and
# a blend of straight lines in several tangent spaces is not a geodesic: its
# acceleration falls and then rises again.  Measured on these data:
for method in ("blend", "unrolled", "variational"):
    for lam in (1e-4, 0.1, 10.0, 1e3):
        curve = manifit.make_smoothing_spline(S2, t, y, lam=lam, method=method)
        print(f"{method:>11}, lam = {lam:<6g}: max distance to the data "
              f"{S2.dist(curve(t), y).max():.3f}, mean squared acceleration "
              f"{manifit.mean_squared_acceleration(curve):.2e}")
