"""Fitting and evaluating many curves with Dask (optional: ``pip install manifit[dask]``).

Data of shape ``(n, B, *point_shape)`` (``n`` times, ``B`` curves, e.g. one per
voxel) are chunked along ``B``; each chunk is fitted as one batch (one weight
computation, batched exp/log) on whichever worker holds it.  The same code runs
on a laptop and on a cluster::

    from dask.distributed import Client
    client = Client("tcp://scheduler-address:8786")   # or Client() for a local cluster
    curves = manifit.dask.fit(SO(3), t, y, lam=1e-3)   # y: dask array (n, B, 3, 3)
    out = curves(s).compute()                            # (len(s), B, 3, 3)

The results equal those of the in-memory path (``make_smoothing_spline`` on the
whole array) to rounding, chunk by chunk.  With ``lam=None`` the smoothing
parameter is chosen as in memory: **one** ``lam`` for the whole batch, the
minimiser of the cross-validation score summed over every curve
(:func:`manifit.select_lam`); each evaluation of the score is one pass over
the chunks, and only the per-chunk scores travel to the client.
"""

from .apps.dask import DaskCurves as DaskCurves, fit as fit, resample as resample

__all__ = ["fit", "resample", "DaskCurves"]
