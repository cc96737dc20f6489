"""Test configuration: property-based tests are reproducible (a fixed derandomized
profile, no example database), so a run is the same on every machine and in CI."""

import os

from hypothesis import settings

settings.register_profile("manifit", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("MANIFIT_HYPOTHESIS_PROFILE", "manifit"))

# The suite tests the compiled path wherever it applies: the kernels are loaded
# first, so that small calls take them too (a process that has not loaded them
# takes the NumPy path for small work; tests/test_first_use.py checks that one).
import manifit.kernels  # noqa: E402

manifit.kernels.load()
