"""The reports of long loops: :func:`report` forwards a step to the progress of the
innermost :func:`manifit._progress.reporting` block of the current thread
(context) and does nothing outside one, so that a fitting loop needs one line,
``report(done, total, message)``, and no ``progress`` argument."""

from __future__ import annotations

import contextvars
from typing import Any, Callable, Optional

__all__: list[str] = []

Progress = Callable[[int, Optional[int], str], Any]
ACTIVE: "contextvars.ContextVar[Optional[Progress]]" = contextvars.ContextVar(
    "manifit_progress", default=None)


def report(done: int, total: int | None, message: str) -> None:
    """Report a step of a long loop to the active progress, if any (else nothing)."""
    progress = ACTIVE.get()
    if progress is not None:
        progress(done, total, message)
