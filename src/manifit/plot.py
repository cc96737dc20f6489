"""Pictures of fitted curves (needs matplotlib: ``pip install manifit[plot]``).

Every function draws into `ax` (a new figure when ``ax is None``) and returns
the Axes, so that pictures compose: call :func:`sphere` three times on one Axes
to compare three values of ``lam``.  matplotlib is imported only when a
function is called, never at ``import manifit``.

=============== ================================================================
:func:`sphere`  a curve on ``Sphere(2)`` on a 3-D sphere, with data (and control points)
:func:`circle`  a curve on ``Sphere(1)`` as its angle against time (or in the plane)
:func:`frames`  rotations (``SO(3)``, quaternions) or poses (``SE(3)``) as moving
                body frames
:func:`ellipses` ``SPD(2)`` / ``SPD(3)`` matrices as ellipses along time (SPD(3):
                their shadows on the three coordinate planes)
:func:`components` any manifold: each coordinate against time
:func:`auto`    the picture above that suits the curve's manifold
=============== ================================================================

In every function `data` is either the data points ``y`` (at the curve's knots)
or a pair ``(t, y)``.

A figure that these functions create uses matplotlib's constrained layout, which
runs at every draw: a title set afterwards (``ax.set_title``), a legend or a
colour bar all stay on the canvas.  In an Axes of your own, a legend goes outside
the Axes, on its right, when the figure has a layout engine
(``plt.figure(layout="constrained")``, ``fig.set_layout_engine("tight")``) that
makes room for it, and inside the Axes otherwise.
"""

from .apps.plot import auto as auto, circle as circle, components as components  # (explicit
from .apps.plot import ellipses as ellipses, frames as frames, sphere as sphere    # re-exports)

__all__ = ["sphere", "circle", "frames", "ellipses", "components", "auto"]
