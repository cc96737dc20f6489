"""Test configuration: property-based tests are reproducible (a fixed derandomized
profile, no example database), so a run is the same on every machine and in CI."""

import os

from hypothesis import settings

settings.register_profile("manifit", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("MANIFIT_HYPOTHESIS_PROFILE", "manifit"))
