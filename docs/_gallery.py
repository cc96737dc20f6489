"""What the gallery's examples may print (``sphinx_gallery_conf["reset_modules"]``).

Before each example every warning becomes an error, so that a warning can never
reach a rendered page (the build aborts on an example's error instead); after it
the filters are restored.  An example that expects a warning catches and reports
it itself (``warnings.catch_warnings(record=True)``).  Deprecation warnings keep
Python's default (not shown outside ``__main__``).
"""

import warnings
from pathlib import Path

#: Examples still allowed to raise these warnings, shown nowhere (none today).
ALLOWED: dict[str, tuple[str, ...]] = {}

_saved = []


def reset_warnings(gallery_conf, fname, when):
    """Every warning an error while an example runs; the filters back after it."""
    if when == "before":
        guard = warnings.catch_warnings()
        guard.__enter__()
        _saved.append(guard)
        warnings.simplefilter("error")
        for category in (DeprecationWarning, PendingDeprecationWarning):
            warnings.filterwarnings("ignore", category=category)
        import manifit

        for name in ALLOWED.get(Path(fname).name, ()):
            warnings.filterwarnings("ignore", category=getattr(manifit, name))
    elif _saved:
        _saved.pop().__exit__(None, None, None)
