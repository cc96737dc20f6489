"""Pictures of fitted curves (needs matplotlib: ``pip install manifit[plot]``).

The functions live in :mod:`manifit.apps.plot`; see there for the full
description.  matplotlib is imported only when a function is called.
"""

from .apps.plot import __all__, auto, circle, components, ellipses, frames, sphere  # noqa: F401
