"""The doctests and the tests draw off screen (matplotlib's Agg backend)."""

import os

os.environ.setdefault("MPLBACKEND", "agg")
