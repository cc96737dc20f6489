r"""``manifit reproduce``: the paper's Section 7 and Tables 1-3, regenerated from the code.

Each section is a function returning a :class:`Section` (tables, figures,
CSV files, notes and the raw numbers); :func:`run_reproduce` runs the chosen
ones and writes ``report.md`` with every paper number beside ours and the
relative difference.  Conventions (see the errata page, ``docs/errata.md``):

* ``lam`` is SciPy's smoothing parameter; the paper's λ with unit-spaced times
  is ``1 / lam`` (λ = 1e8 is ``lam = 1e-8``, λ = 100 is ``lam = 0.01``).
* "Bézier" in Section 7 and Table 2 is Definition 4.7 (``method="bezier"``);
  Definition 4.1 is ``method="bezier-midpoint"``.
* The "mean squared accelerations" of Section 7.1 are
  :func:`manifit.acceleration_norm` with 100 points.
* Section 7.3 averages :math:`\|\ddot B(t)\|` (a norm) over data sets drawn as
  described in :func:`manifit.apps.data.geodesic_datasets`.
"""


from __future__ import annotations

import os
import time

from ..demo import matplotlib_available
from ._common import (PAPER_71, PAPER_OPT_ANGLES, PAPER_TABLE1, PAPER_TABLE2, PAPER_TABLE3,
                      SECTIONS, Section, _Progress)  # noqa: F401
from .section71 import section_71
from .section72 import section_72
from .section73 import section_73
from .section74 import section_74
from .section8 import section_unrolled
from .tables import section_tables

__all__ = ["run_reproduce", "SECTIONS", "Section", "section_71", "section_72", "section_73",
           "section_74", "section_tables", "section_unrolled", "PAPER_71", "PAPER_OPT_ANGLES",
           "PAPER_TABLE1", "PAPER_TABLE2", "PAPER_TABLE3"]


def run_reproduce(section="all", quick=False, out_dir="manifit-reproduce", out=print,
                  progress=True, figures=True, _fixedrank=None):
    """Reproduce the paper's Section 7 and Tables 1-3.

    Parameters
    ----------
    section : {"7.1", "7.2", "7.3", "7.4", "tables", "8", "all"}
        "8" is beyond the paper: the unrolled blended spline of Section 8's open
        problems against the blend.
    quick : bool
        Fewer random data sets (7.2: 10, 7.3: 50) and a smaller wind-field grid:
        under two minutes in all.
    out_dir : str or None
        Folder for ``report.md``, the CSV files and the PNG figures.
    out : callable
        Receives the printed text.
    progress : bool
        Show progress bars on stderr (tqdm when installed).
    figures : bool
        Draw the figures (matplotlib); skipped with a note without matplotlib.

    Returns
    -------
    dict
        ``sections`` (key -> :class:`Section`), ``files`` and ``seconds``.
    """
    if section not in SECTIONS + ("all",):
        raise ValueError(f"`section` must be one of {', '.join(SECTIONS)} or 'all'; "
                         f"got section = {section!r}.")
    start = time.perf_counter()
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
    figures = figures and matplotlib_available(out)
    todo = SECTIONS if section == "all" else (section,)
    results = {}
    for key in todo:
        t0 = time.perf_counter()
        if key == "7.1":
            sec = section_71(out_dir, figures)
        elif key == "7.2":
            sec = section_72(out_dir, figures, n_sets=10 if quick else 100)
        elif key == "7.3":
            sec = section_73(out_dir, figures, n_sets=50 if quick else 1000, progress=progress)
        elif key == "7.4":
            sec = section_74(out_dir, figures, quick=quick, progress=progress,
                             manifold_cls=_fixedrank)
        elif key == "8":
            sec = section_unrolled(out_dir, n_sets=50 if quick else 1000)
        else:
            sec = section_tables(out_dir)
        sec.numbers["seconds"] = time.perf_counter() - t0
        results[key] = sec
        out(sec.text())
        for n in sec.notes:
            if n.startswith("**Skipped**"):
                out("  " + n.replace("**", ""))
        out("")
    files = [f for s in results.values() for f in s.files]
    if out_dir is not None:
        md = ["# manifit reproduce: Gousenbourger, Massart & Absil (2018), Section 7", "",
              f"Mode: {'quick' if quick else 'full'}; sections: {', '.join(todo)}. "
              "`lam` is SciPy's smoothing parameter, the paper's λ = 1/lam for unit-spaced "
              "times. Paper values stand beside ours with the relative difference "
              "(ours - paper)/|paper|. Conventions: the errata page, docs/errata.md.", ""]
        md += [s.markdown() for s in results.values()]
        path = os.path.join(out_dir, "report.md")
        with open(path, "w") as f:
            f.write("\n".join(md))
        files.append(path)
        out(f"Wrote {len(files)} files to {os.path.abspath(out_dir)}{os.sep} "
            f"(report.md, CSV tables, PNG figures).")
    seconds = time.perf_counter() - start
    out(f"Done in {seconds:.1f} s.")
    return {"sections": results, "files": files, "seconds": seconds}
