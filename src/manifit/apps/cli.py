"""The ``manifit`` command line: demo, reproduce, and fit / eval / plot for user data.

Bad input (a malformed CSV, an unknown manifold, a damaged curve file, ...)
ends with one line on stderr naming the file, row and column, and exit status
2; never with a traceback.
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import os
import sys

__all__ = ["main"]


class InputError(ValueError):
    """Bad input from the user: printed as one line, exit status 2."""


# ---------------------------------------------------------------- data files
def _coord_names(prefix, shape):
    import numpy as np

    if len(shape) == 0:
        return [prefix]
    return [prefix + "_".join(map(str, idx)) for idx in np.ndindex(*shape)]


def _parse_number(text, where):
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{where}: {text.strip()!r} is not a number") from None
    if not math.isfinite(v):
        raise InputError(f"{where}: {text.strip()!r} is not a finite number")
    return v


def _read_csv_table(path):
    """Rows of floats of a CSV file, with their line numbers; a header line is skipped."""
    try:
        with open(path, newline="") as f:
            text = f.read()
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text CSV file (use .npy or .npz for binary data)") \
            from None
    delim = "\t" if path.lower().endswith(".tsv") else ","
    rows, lines = [], []
    header_seen = False
    for lineno, row in enumerate(csv.reader(io.StringIO(text), delimiter=delim), start=1):
        if not row or all(not c.strip() for c in row) or row[0].lstrip().startswith("#"):
            continue
        if not header_seen and not rows:
            header_seen = True
            try:
                [float(c) for c in row]
            except ValueError:
                continue                                     # the header line
        rows.append([_parse_number(c, f"{path}, row {lineno}, column {j + 1}")
                     for j, c in enumerate(row)])
        lines.append(lineno)
    return rows, lines


def read_data(path, M, spec, project=False):
    """Times and points of a data file for manifold `M`.

    CSV (``.csv``, ``.txt``, ``.tsv``): a header line, then one row per time: the
    time, then the point's coordinates row-major (``prod(point_shape)`` values).
    ``.npy``: the same table as a 2-D array.  ``.npz``: arrays ``t`` (n,) and
    ``y`` (n, *point_shape), or one array laid out as the table.

    Returns ``(t, y, where)`` with ``where(i)`` naming the row of point ``i``.
    """
    import numpy as np

    from .._validation import ON_MANIFOLD_ATOL

    ps = tuple(M.point_shape)
    k = int(np.prod(ps)) if ps else 1
    low = path.lower()
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    if low.endswith((".npy", ".npz")):
        try:
            arr = np.load(path, allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise InputError(f"{path}: not a readable NumPy file ({exc})") from None
        if hasattr(arr, "files"):
            with arr:
                names = set(arr.files)
                if {"t", "y"} <= names:
                    t, y = np.asarray(arr["t"]), np.asarray(arr["y"])
                elif len(names) == 1:
                    t, y = None, np.asarray(arr[next(iter(names))])
                else:
                    raise InputError(f"{path}: expected arrays 't' and 'y' (or a single "
                                     f"table); found {', '.join(sorted(names)) or 'none'}")
        else:
            t, y = None, np.asarray(arr)
        if y.dtype.kind not in "biuf" or (t is not None and t.dtype.kind not in "biuf"):
            raise InputError(f"{path}: arrays must hold real numbers")
        if t is None:
            if y.ndim != 2 or y.shape[1] != 1 + k:
                raise InputError(f"{path}: expected a table of shape (n, {1 + k}) (time, then "
                                 f"{k} coordinates of {spec}); got shape {y.shape}")
            t, y = y[:, 0], y[:, 1:]
        if t.ndim != 1 or y.shape[0] != t.shape[0] or y[0].size != k:
            raise InputError(f"{path}: expected t of shape (n,) and y of shape (n, "
                             f"{', '.join(map(str, ps))}) for {spec}; got t {t.shape}, "
                             f"y {y.shape}")
        t = t.astype(float)
        y = y.astype(float).reshape((len(t),) + ps)
        where = lambda i: f"{path}, row {i + 1} (index {i})"  # noqa: E731
        bad = ~np.isfinite(t)
        if bad.any():
            raise InputError(f"{where(int(np.argmax(bad)))}: the time is not finite")
        badp = ~np.all(np.isfinite(y.reshape(len(t), -1)), axis=1)
        if badp.any():
            raise InputError(f"{where(int(np.argmax(badp)))}: the point has NaN or inf")
    else:
        rows, lines = _read_csv_table(path)
        if not rows:
            raise InputError(f"{path}: no data rows")
        for r, ln in zip(rows, lines):
            if len(r) != 1 + k:
                raise InputError(f"{path}, row {ln}: expected {1 + k} columns (time, then "
                                 f"{k} coordinates of {spec}), got {len(r)}")
        table = np.array(rows)
        t, y = table[:, 0], table[:, 1:].reshape((len(rows),) + ps)
        where = lambda i: f"{path}, row {lines[i]}"  # noqa: E731
    if len(t) < 2:
        raise InputError(f"{path}: at least two data points are needed, got {len(t)}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0)) + 1
        col = ", column 1" if not low.endswith((".npy", ".npz")) else ""
        raise InputError(f"{where(i)}{col}: time {float(t[i])!r} is not after the previous "
                         f"time {float(t[i - 1])!r}; times must be strictly increasing")
    if project:
        try:
            y = np.asarray(M.projection(y), dtype=float)
        except NotImplementedError:
            raise InputError(f"--project: {spec} has no projection onto the manifold") \
                from None
    on = np.asarray(M.check_point(y, atol=ON_MANIFOLD_ATOL))
    if not on.all():
        i = int(np.argmax(~on))
        cols = "" if low.endswith((".npy", ".npz")) else f", columns 2-{1 + k}"
        raise InputError(f"{where(i)}{cols}: the point is not on {spec} (to within "
                         f"{ON_MANIFOLD_ATOL:g}); fix it or pass --project to project every "
                         "point onto the manifold")
    return t, y, where


def _parse_times(arg):
    """`--at`: 'start:stop:step', a comma list, or a file of times (first column)."""
    import numpy as np

    if os.path.exists(arg) or arg.lower().endswith((".csv", ".txt", ".npy", ".tsv")):
        if not os.path.exists(arg):
            raise InputError(f"--at {arg}: no such file")
        if arg.lower().endswith(".npy"):
            try:
                a = np.load(arg, allow_pickle=False)
            except (ValueError, OSError) as exc:
                raise InputError(f"{arg}: not a readable .npy file ({exc})") from None
            if a.dtype.kind not in "biuf":
                raise InputError(f"{arg}: the times must be real numbers")
            return np.asarray(a, dtype=float).ravel()
        rows, _ = _read_csv_table(arg)
        if not rows:
            raise InputError(f"{arg}: no times")
        return np.array([r[0] for r in rows])
    if ":" in arg:
        parts = arg.split(":")
        if len(parts) != 3:
            raise InputError(f"--at {arg!r}: expected start:stop:step, e.g. 0:10:0.01")
        a, b, h = (_parse_number(p, f"--at {arg!r}") for p in parts)
        if h <= 0:
            raise InputError(f"--at {arg!r}: the step must be > 0, got {h!r}")
        if b < a:
            raise InputError(f"--at {arg!r}: stop {b!r} is before start {a!r}")
        n = int(math.floor((b - a) / h * (1 + 1e-12) + 1e-9)) + 1
        if n > 50_000_000:
            raise InputError(f"--at {arg!r}: {n} times is too many")
        return a + h * np.arange(n)
    return np.array([_parse_number(p, f"--at {arg!r}") for p in arg.split(",") if p.strip()])


def _write_table(path, header, t, values):
    import numpy as np

    table = np.column_stack([t, values.reshape(len(t), -1)])
    buf = io.StringIO()
    np.savetxt(buf, table, fmt="%.17g", delimiter=",", header=",".join(header), comments="")
    if path is None or path == "-":
        sys.stdout.write(buf.getvalue())
    else:
        with open(path, "w") as f:
            f.write(buf.getvalue())


# ------------------------------------------------------------------ commands
def _cmd_demo(args):
    from .demo import run_demo

    run_demo(args.out, figures=not args.no_figures)
    return 0


def _cmd_reproduce(args):
    from .reproduce import run_reproduce

    run_reproduce(args.section, quick=args.quick, out_dir=args.out,
                  progress=not args.no_progress, figures=not args.no_figures)
    return 0


def _cmd_fit(args):
    import numpy as np

    from .. import make_smoothing_spline
    from .io import save
    from .specs import manifold_from_spec, spec_of

    try:
        M = manifold_from_spec(args.manifold)
    except ValueError as exc:
        raise InputError(f"--manifold {args.manifold!r}: {exc}") from None
    spec = spec_of(M)
    t, y, where = read_data(args.data, M, spec, project=args.project)
    curve = make_smoothing_spline(M, t, y, lam=args.lam, method=args.method)
    out = args.output or os.path.splitext(args.data)[0] + ".npz"
    if os.path.abspath(out) == os.path.abspath(args.data):
        raise InputError(f"-o {out}: would overwrite the data file")
    save(curve, out)
    d = np.asarray(M.dist(curve(t), y))
    i = int(np.argmax(d))
    print(f"fitted {args.method} curve on {spec} to {len(t)} points, t in [{t[0]:g}, "
          f"{t[-1]:g}], lam = {curve.lam:g}; largest distance to the data {d[i]:.3g} "
          f"({where(i)}); wrote {out}")
    return 0


def _cmd_eval(args):
    from .io import load
    from .specs import spec_of

    curve = load(args.curve)
    s = _parse_times(args.at)
    if s.size == 0:
        raise InputError(f"--at {args.at!r}: no times")
    lo, hi = curve.domain
    if not args.extrapolate:
        fuzz = 1e-12 * (hi - lo)
        out = (s < lo - fuzz) | (s > hi + fuzz)
        if out.any():
            import numpy as np

            j = int(np.argmax(out))
            raise InputError(f"--at: time {float(s[j])!r} (number {j + 1}) is outside the curve's "
                             f"domain [{lo:g}, {hi:g}]; pass --extrapolate to extend the end "
                             "segments")
    values = curve(s, nu=args.nu, extrapolate=args.extrapolate or None)
    shape = tuple(curve.batch_shape) + tuple(curve.manifold.point_shape)
    header = ["t"] + _coord_names("xva"[args.nu], shape)
    _write_table(args.output, header, s, values)
    if args.output not in (None, "-"):
        print(f"wrote {len(s)} {('points', 'velocities', 'accelerations')[args.nu]} of the "
              f"{curve.method} curve on {spec_of(curve.manifold)} to {args.output}")
    return 0


def _cmd_plot(args):
    try:
        import matplotlib
    except ImportError:
        raise InputError("manifit plot needs matplotlib: pip install 'manifit[plot]'") from None
    matplotlib.use("Agg")
    from . import plot
    from .io import load
    from .specs import spec_of

    curve = load(args.curve)
    spec = spec_of(curve.manifold)
    data = None
    if args.data:
        t, y, _ = read_data(args.data, curve.manifold, spec, project=args.project)
        data = (t, y)
    func = plot.components if args.kind == "components" else plot._PICK(curve)
    ax = func(curve, data)
    ax.set_title(f"{curve.method} curve on {spec}, lam = {curve.lam:g}")
    out = args.output or os.path.splitext(args.curve)[0] + ".png"
    ax.figure.savefig(out, dpi=120, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(ax.figure)
    print(f"wrote {out} ({func.__name__} picture)")
    return 0


# -------------------------------------------------------------------- parser
def _parser():
    from .. import METHODS
    from .specs import spec_help

    specs = "manifolds (--manifold):\n" + spec_help()
    p = argparse.ArgumentParser(
        prog="manifit", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Smooth curves through time-labelled data on manifolds "
                    "(Gousenbourger, Massart & Absil 2018).",
        epilog="examples:\n"
               "  manifit demo\n"
               "  manifit reproduce --quick\n"
               "  manifit fit data.csv --manifold so3 --lam 1e-3 --method blend -o curve.npz\n"
               "  manifit eval curve.npz --at 0:10:0.01 -o resampled.csv\n"
               "  manifit plot curve.npz --data data.csv -o fig.png\n\n" + specs)
    from .. import __version__

    p.add_argument("--version", action="version", version=f"manifit {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    d = sub.add_parser("demo", help="the paper's examples by every method: tables, figures, "
                                    "report.md")
    d.add_argument("--out", default="manifit-demo", help="output folder (default manifit-demo)")
    d.add_argument("--no-figures", action="store_true", help="tables only")
    d.set_defaults(func=_cmd_demo)

    r = sub.add_parser("reproduce", help="the paper's Section 7 and Tables 1-3 beside ours")
    r.add_argument("--section", default="all",
                   choices=["7.1", "7.2", "7.3", "7.4", "tables", "8", "all"],
                   help="8: beyond the paper, the unrolled blended spline")
    r.add_argument("--quick", action="store_true", help="fewer data sets (under 2 minutes)")
    r.add_argument("--out", default="manifit-reproduce",
                   help="output folder (default manifit-reproduce)")
    r.add_argument("--no-progress", action="store_true", help="no progress bars")
    r.add_argument("--no-figures", action="store_true", help="tables and CSV only")
    r.set_defaults(func=_cmd_reproduce)

    f = sub.add_parser(
        "fit", help="fit a curve to a data file and save it (.npz)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Fit a smoothing spline to time-labelled points and save the curve.\n\n"
                    "DATA: a CSV file with a header line, then one row per data point: the "
                    "time,\nthen the point's coordinates row-major (a 3x3 rotation: 9 "
                    "values); or .npy\n(the same table) or .npz (arrays t and y).",
        epilog=specs + "\n\nmethods (--method):\n" +
        "\n".join(f"  {k:<16} {v}" for k, v in METHODS.items()))
    f.add_argument("data", help="data file (.csv, .npy, .npz)")
    f.add_argument("--manifold", "-m", required=True, metavar="SPEC",
                   help="the manifold, e.g. so3, sphere:2, spd:3 (list below)")
    f.add_argument("--lam", type=float, default=None,
                   help="smoothing parameter >= 0 (SciPy's convention; 0 interpolates; "
                        "default: chosen by generalized cross-validation)")
    f.add_argument("--method", default="blend", choices=list(METHODS))
    f.add_argument("--project", action="store_true",
                   help="project the points onto the manifold first (rounded CSV values)")
    f.add_argument("-o", "--output", help="curve file to write (default: DATA with .npz)")
    f.set_defaults(func=_cmd_fit)

    e = sub.add_parser("eval", help="evaluate a saved curve; CSV to stdout or -o")
    e.add_argument("curve", help="curve file written by manifit fit")
    e.add_argument("--at", required=True,
                   help="times: start:stop:step (stop included when on the grid), a comma "
                        "list, or a file (.csv first column, .npy); write --at=-1:1:0.1 "
                        "when the first time is negative")
    e.add_argument("--nu", type=int, default=0, choices=[0, 1, 2],
                   help="0: points, 1: velocities, 2: accelerations (ambient coordinates)")
    e.add_argument("--extrapolate", action="store_true",
                   help="allow times outside the curve's domain")
    e.add_argument("-o", "--output", help="CSV file (default: stdout)")
    e.set_defaults(func=_cmd_eval)

    g = sub.add_parser("plot", help="draw a saved curve (picture chosen for its manifold)")
    g.add_argument("curve", help="curve file written by manifit fit")
    g.add_argument("--data", help="data file to draw with the curve")
    g.add_argument("--project", action="store_true", help="project the data points first")
    g.add_argument("--kind", default="auto", choices=["auto", "components"],
                   help="auto: sphere / circle / frames / ellipses / components by manifold")
    g.add_argument("-o", "--output", help="image file (default: CURVE with .png)")
    g.set_defaults(func=_cmd_plot)
    return p


def main(argv=None):
    """Run the ``manifit`` command; returns the exit status (2 for bad input)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:             # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else 2
    import warnings

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                return args.func(args)
            finally:
                for w in caught:            # one line each, not Python's two-line format
                    if issubclass(w.category, (UserWarning, RuntimeWarning)):
                        print(f"manifit: warning: {w.message}", file=sys.stderr)
    except (InputError, ValueError, TypeError, OSError) as exc:
        msg = str(exc) or type(exc).__name__
        if isinstance(exc, OSError) and exc.filename and exc.strerror:
            msg = f"{exc.filename}: {exc.strerror}"
        print(f"manifit: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:             # pragma: no cover
        print("manifit: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
