"""
Camera poses in SE(3)
=====================

A camera circles an object, looking at it, while its position is measured with
noise and its orientation with a small error.  :class:`~manifit.manifolds.SE3`
fits rotation and translation together (the product metric of SO(3) and R³);
``curve(s)`` returns 4 × 4 homogeneous poses.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation

import manifit
from manifit.manifolds import SE3

rng = np.random.default_rng(3)
t = np.arange(8.0)
a = 0.3 * t
pos = np.stack([1.2 * np.cos(a), 1.2 * np.sin(a), 0.1 * t], -1)
look = -pos / np.linalg.norm(pos, axis=-1, keepdims=True)     # the camera's z axis
up = np.array([0.0, 0.0, 1.0])
x_ax = np.cross(up, look)
x_ax /= np.linalg.norm(x_ax, axis=-1, keepdims=True)
y_ax = np.cross(look, x_ax)
R = np.stack([x_ax, y_ax, look], -1)                           # columns: body axes
R = R @ Rotation.from_rotvec(0.05 * rng.standard_normal((8, 3))).as_matrix()

y = np.zeros((8, 4, 4))
y[:, :3, :3] = R
y[:, :3, 3] = pos + 0.05 * rng.standard_normal(pos.shape)
y[:, 3, 3] = 1.0

curve = manifit.make_smoothing_spline(SE3(), t, y, lam=0.05)
ax = manifit.plot.frames(curve, data=y, num=20, scale=0.25)
ax.set_title("SE(3): fitted camera poses (lam = 0.05)")

T = curve(t)
print("curve(t):", T.shape, "bottom rows all (0, 0, 0, 1):",
      bool(np.all(T[:, 3] == [0.0, 0.0, 0.0, 1.0])))
print(f"distance to the true positions: data {np.linalg.norm(y[:, :3, 3] - pos, axis=1).mean():.3f}, "
      f"fit {np.linalg.norm(T[:, :3, 3] - pos, axis=1).mean():.3f} (mean)")

# %%
# The translation part of the fit against time.
s = np.linspace(0, 7, 300)
T = curve(s)
fig, ax = plt.subplots(figsize=(7, 3), layout="constrained")
for k, name in enumerate("xyz"):
    ax.plot(s, T[:, k, 3], color=f"C{k}", label=name)
    ax.plot(t, y[:, k, 3], "o", color=f"C{k}", ms=4)
ax.set(xlabel="t", ylabel="camera position")
ax.legend()
