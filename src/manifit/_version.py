"""The version of manifit."""

__version__ = "0.1.0"

