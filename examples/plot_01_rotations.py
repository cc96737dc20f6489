"""
Smoothing orientations and their angular velocity
=================================================

A tumbling body is observed ten times, each attitude with a small random error.
The blended cubic spline on :class:`~manifit.manifolds.SO` ``(3)`` smooths the
orientations; ``curve.angular_velocity(s)`` gives the body angular velocity in
rad per unit time, as :class:`scipy.spatial.transform.RotationSpline` does.  The
body turns by more than pi over the ten samples (the angle is printed below), so
the curve is the *unrolled* blended spline (``method="unrolled"``): the paper's
blend would lift the far attitudes the short way round, and says so with a
:class:`~manifit.BranchWarning` (counted below).
"""

# sphinx_gallery_thumbnail_number = 2

import warnings

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SO

rng = np.random.default_rng(0)
t = np.arange(10.0)


def truth(s):
    """The noise-free attitude: a rotation vector that drifts and wobbles."""
    w = np.stack([0.8 * np.sin(0.45 * s), 0.35 * s, 0.6 * np.cos(0.3 * s)], -1)
    return Rotation.from_rotvec(w).as_matrix()


noise = Rotation.from_rotvec(0.08 * rng.standard_normal((10, 3))).as_matrix()
y = truth(t) @ noise                                   # (10, 3, 3) rotation matrices

M = SO(3)
curve = manifit.make_smoothing_spline(M, t, y, lam=0.5, method="unrolled")
s = np.linspace(0, 9, 400)
R = curve(s)                                           # (400, 3, 3)

turned = np.degrees(M.dist(y[:-1], y[1:]).sum())       # along the chain of data
with warnings.catch_warnings(record=True) as caught:   # the paper's blend, same data
    warnings.simplefilter("always")
    manifit.make_smoothing_spline(M, t, y, lam=0.5, method="blend")
branch = [w for w in caught if issubclass(w.category, manifit.BranchWarning)]
print(f"the data turn by {turned:.0f} degrees from first to last; "
      f"the blend on them raises {len(branch)} BranchWarning")

# %%
# The fitted attitudes at the data times, drawn as body frames (the data dashed).
ax = manifit.plot.frames(curve, data=y)
ax.set_title("SO(3): smoothed attitudes (lam = 0.5)")

# %%
# Angular velocity.  ``curve.angular_velocity(s)`` is the axial vector of
# ``R^T dR/dt`` (``frame="space"`` for ``dR/dt R^T``), in rad per unit time.
omega = curve.angular_velocity(s)                      # (400, 3), body frame

h = 1e-5                                               # the truth, by central differences
Rt = truth(s)
dRt = (truth(s + h) - truth(s - h)) / (2 * h)
Ot = np.swapaxes(Rt, -1, -2) @ dRt
omega_t = np.stack([Ot[:, 2, 1], Ot[:, 0, 2], Ot[:, 1, 0]], -1)

fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
for k, name in enumerate("xyz"):
    ax.plot(s, omega[:, k], color=f"C{k}", label=f"fit, $\\omega_{name}$")
    ax.plot(s, omega_t[:, k], color=f"C{k}", ls=":", label=f"truth, $\\omega_{name}$")
ax.set(xlabel="t", ylabel="body angular velocity (rad / unit time)")
ax.legend(ncol=3, fontsize="small")

err = np.degrees(M.dist(R, Rt))
print(f"attitude error: mean {err.mean():.2f} deg, max {err.max():.2f} deg")
print(f"data error:     mean {np.degrees(M.dist(y, truth(t))).mean():.2f} deg")
