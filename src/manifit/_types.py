"""Names shared by the fitting functions, the searches of ``lam`` and the Dask
functions, kept apart so that none of them imports another for them."""

from __future__ import annotations

__all__ = ["DEFAULT_METHOD"]

#: The method of every fitting function when none is named.  ``"unrolled"`` does
#: not yet meet the bar for the default (``benchmarks/default_method.py``: its
#: objective is <= the blend's on 91 % of 540 random datasets, not 95 %, and 331
#: fits have not settled after the default 3 reference updates).
DEFAULT_METHOD = "blend"
