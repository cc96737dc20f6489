"""Shared pieces of ``manifit reproduce``: the paper's numbers, :class:`Section`,
progress bars and figure helpers."""

from __future__ import annotations

import os
import sys

__all__ = []

SECTIONS = ("7.1", "7.2", "7.3", "7.4", "tables", "8")

#: Section 7.1 of the paper: "mean squared accelerations" on the circle.
PAPER_71 = {"bezier": 52.2, "blend": 66.7, "bl1": 56.3, "bl2": 34.2, "tangent": 71.9,
            "unwrap": 17.8}
#: The optimal lift of Section 7.1 (degrees).
PAPER_OPT_ANGLES = (-120.0, 179.0, 360.0, 541.0, 840.0)
#: Table 2: exp and log per evaluation time.
PAPER_TABLE2 = {"bezier": (10, 6), "blend": (3, 1), "bl1": (8, 4), "bl2": (5, 3),
                "tangent": (1, 0)}
#: Table 3: stored tangent vectors as a function of n (n + 1 data points).
PAPER_TABLE3 = {"bezier": lambda n: 2 * (n + 1), "blend": lambda n: 6 * (n - 1) + 8,
                "bl1": lambda n: 2 * (n + 1), "bl2": lambda n: 2 * (n + 1),
                "tangent": lambda n: 2 * (n + 1)}
_TABLE1_METHODS = ("bezier-midpoint", "bezier", "blend", "bl1", "bl2", "tangent")
#: Table 1 as the text states it (the printed table's columns are misaligned):
#: (i) interpolation, (ii) C^1, (iii) natural spline in R^m, (iv) only exp/log,
#: (v) O(n) tangent vectors, (vi) O(1) exp/log per evaluation.
PAPER_TABLE1 = {
    "bezier-midpoint": (False, True, True, True, True, True),
    "bezier": (True, False, True, True, True, True),
    "blend": (True, True, True, True, True, True),
    "bl1": (True, True, False, True, True, True),
    "bl2": (True, True, False, True, True, True),
    "tangent": (True, True, True, True, True, True),
}
_FIVE = ("bezier", "blend", "bl1", "bl2", "tangent")


class Section:
    """The result of one section: tables, notes (Markdown), files and numbers."""

    def __init__(self, key, title):
        self.key, self.title = key, title
        self.tables, self.notes, self.files, self.numbers = [], [], [], {}

    def markdown(self):
        md = [f"## {self.title}", ""]
        for n in self.notes:
            md += [n, ""]
        for t in self.tables:
            md.append(t.markdown(level=3))
        if self.files:
            md += ["Files: " + ", ".join(f"`{os.path.basename(f)}`" for f in self.files), ""]
        return "\n".join(md)

    def text(self):
        parts = [f"== {self.title} =="]
        parts += [t.text() for t in self.tables]
        return "\n\n".join(parts)


def _is_tty(stream):
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class _Progress:
    """A progress bar on stderr only when stderr is a terminal (tqdm when installed,
    else a counter redrawn in place); redirected to a file, nothing is written."""

    def __init__(self, total, desc, enabled=True, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.total, self.desc, self.n = total, desc, 0
        self.enabled = bool(enabled) and _is_tty(self.stream)
        self.bar = None
        if self.enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, desc=desc, leave=False, file=self.stream)
            except ImportError:
                self._write()

    def _write(self):
        self.stream.write(f"\r{self.desc}: {self.n}/{self.total}")
        self.stream.flush()

    def update(self, k=1):
        self.n += k
        if self.bar is not None:
            self.bar.update(k)
        elif self.enabled:
            self._write()

    def close(self):
        if self.bar is not None:
            self.bar.close()
        elif self.enabled:
            self.stream.write("\r" + " " * (len(self.desc) + 24) + "\r")
            self.stream.flush()


#: Resolution of every saved figure (dots per inch).
DPI = 150


def _figure(w, h):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def _save(fig, path):
    fig.savefig(path, dpi=DPI, bbox_inches="tight", pad_inches=0.06)
    return path

