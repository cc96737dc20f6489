"""Fitting and evaluating many curves with Dask (optional: ``pip install manifit[dask]``).

The functions live in :mod:`manifit.apps.dask`; see there for the full
description.
"""

from .apps.dask import DaskCurves, __all__, fit, resample  # noqa: F401
