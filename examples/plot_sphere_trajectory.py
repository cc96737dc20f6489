"""
A trajectory on the sphere
==========================

x
"""
import numpy as np
import matplotlib.pyplot as plt
import manifit
from manifit.manifolds import Sphere

S2 = Sphere(2)
t = np.arange(7.0)
curve = manifit.make_smoothing_spline(S2, t, S2.random_point(np.random.default_rng(0), size=7), lam=0.1)
manifit.plot.sphere(curve)
plt.show()
