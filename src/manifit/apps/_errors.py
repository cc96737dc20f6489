"""The command line's error for bad user input."""

__all__ = ["InputError"]


class InputError(ValueError):
    """Bad input from the user: printed as one line, exit status 2."""
