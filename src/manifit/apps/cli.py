"""The ``manifit`` command line: demo, reproduce, and fit / eval / plot for user data.

Bad input (a malformed CSV, an unknown manifold, a damaged curve file, ...)
ends with one line on stderr naming the file, row and column, and exit status
2; never with a traceback.
"""

from __future__ import annotations

import argparse
import io
import math
import os
import sys

__all__ = ["main"]

from .datafiles import (_NUMPY_ERRORS, InputError, _coord_names, _parse_number,  # noqa: E402,F401
                        _read_csv_table, _regular_input, read_data)


#: Largest estimated output of ``manifit eval`` without ``--force`` (bytes).
MAX_OUTPUT_BYTES = 1 << 30
#: Times evaluated and written per chunk by ``manifit eval``.
_CHUNK = 65536


def _parse_times(arg):
    """`--at`: 'start:stop:step', a comma list, or a file of times (first column)."""
    import numpy as np

    if os.path.exists(arg) or arg.lower().endswith((".csv", ".txt", ".npy", ".tsv")):
        if not os.path.exists(arg):
            raise InputError(f"--at {arg}: no such file")
        _regular_input(arg, "times file")
        if arg.lower().endswith(".npy"):
            try:
                a = np.load(arg, allow_pickle=False)
            except _NUMPY_ERRORS as exc:
                raise InputError(f"{arg}: not a readable .npy file ({exc})") from None
            if not isinstance(a, np.ndarray) or a.dtype.kind not in "biuf":
                raise InputError(f"{arg}: the times must be real numbers")
            a = np.asarray(a, dtype=float).ravel()
            if not np.all(np.isfinite(a)):
                j = int(np.argmax(~np.isfinite(a)))
                raise InputError(f"{arg}: time number {j + 1} is not finite ({a[j]!r})")
            return _Times(a)
        rows, _ = _read_csv_table(arg)
        if not rows:
            raise InputError(f"{arg}: no times")
        return _Times(np.array([r[0] for r in rows]))
    if ":" in arg:
        parts = arg.split(":")
        if len(parts) != 3:
            raise InputError(f"--at {arg!r}: expected start:stop:step, e.g. 0:10:0.01")
        a, b, h = (_parse_number(p, f"--at {arg!r}") for p in parts)
        if h <= 0:
            raise InputError(f"--at {arg!r}: the step must be > 0, got {h!r}")
        if b < a:
            raise InputError(f"--at {arg!r}: stop {b!r} is before start {a!r}")
        with np.errstate(over="ignore"):
            count = math.floor((b - a) / h * (1 + 1e-12) + 1e-9) + 1 \
                if math.isfinite((b - a) / h) else math.inf
        if not count < 2 ** 53:
            raise InputError(f"--at {arg!r}: too many times ({(b - a) / h:.3g} steps)")
        return _Times(None, a, h, int(count))
    return _Times(np.array([_parse_number(p, f"--at {arg!r}")
                            for p in arg.split(",") if p.strip()]))


class _Times:
    """Evaluation times, given as an array or as ``start + step * arange(count)``,
    produced in chunks so that a long range is never held in memory."""

    def __init__(self, values=None, start=0.0, step=1.0, count=0):
        self.values, self.start, self.step = values, start, step
        self.size = len(values) if values is not None else count

    def chunks(self, size=_CHUNK):
        import numpy as np

        for i in range(0, self.size, size):
            j = min(i + size, self.size)
            if self.values is not None:
                yield self.values[i:j]
            else:
                yield self.start + self.step * np.arange(i, j, dtype=float)

    def bounds(self):
        """(index, value) of the smallest and of the largest time."""
        import numpy as np

        if self.values is not None:
            i, j = int(np.argmin(self.values)), int(np.argmax(self.values))
            return (i, float(self.values[i])), (j, float(self.values[j]))
        last = self.size - 1
        return (0, self.start), (last, self.start + self.step * last)


def _write_table(path, header, times, evaluate, inputs=()):
    """Write the CSV of ``evaluate(chunk)`` for every chunk of `times`, to stdout
    (`path` None or ``-``) or atomically to `path`; NaN results are refused."""
    import numpy as np

    from ._files import atomic_write

    def write(f):
        f.write(",".join(header) + "\n")
        done = 0
        for s in times.chunks():
            values = np.asarray(evaluate(s)).reshape(len(s), -1)
            bad = ~np.all(np.isfinite(values), axis=1)
            if bad.any():
                j = int(np.argmax(bad))
                raise InputError(f"the curve is not finite at time {float(s[j])!r} (number "
                                 f"{done + j + 1}); nothing was written")
            buf = io.StringIO()
            np.savetxt(buf, np.column_stack([s, values]), fmt="%.17g", delimiter=",")
            f.write(buf.getvalue())
            done += len(s)

    if path is None or path == "-":
        write(sys.stdout)
    else:
        atomic_write(path, write, binary=False, name="-o", inputs=inputs)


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

    from .._api import make_smoothing_spline
    from .io import curve_bytes, save
    from .specs import manifold_from_spec, spec_of

    try:
        M = manifold_from_spec(args.manifold)
    except ValueError as exc:
        raise InputError(f"--manifold {args.manifold!r}: {exc}") from None
    spec = spec_of(M)
    t, y, where = read_data(args.data, M, spec, project=args.project)
    out = args.output or os.path.splitext(args.data)[0] + ".npz"
    if out != "-":
        from ._files import check_target

        try:
            check_target(out, "-o", inputs=(args.data,))
        except ValueError as exc:
            raise InputError(str(exc)) from None
    curve = make_smoothing_spline(M, t, y, lam=args.lam, method=args.method)
    with np.errstate(all="ignore"):
        fitted = np.asarray(curve(t))
    bad = ~np.all(np.isfinite(fitted.reshape(len(t), -1)), axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"the fitted curve is not finite (NaN at {where(i)}, lam = "
                         f"{curve.lam:g}); nothing was written: try another --lam or --method")
    if out == "-":
        sys.stdout.buffer.write(curve_bytes(curve))
        sys.stdout.buffer.flush()
    else:
        save(curve, out)
    d = np.asarray(M.dist(fitted, y))
    i = int(np.argmax(d))
    print(f"fitted {args.method} curve on {spec} to {len(t)} points, t in [{t[0]:g}, "
          f"{t[-1]:g}], lam = {curve.lam:g}; largest distance to the data {d[i]:.3g} "
          f"({where(i)}); wrote {'standard output' if out == '-' else out}",
          file=sys.stderr if out == "-" else sys.stdout)
    return 0


def _cmd_eval(args):
    from .io import load
    from .specs import spec_of

    if args.output not in (None, "-"):
        from ._files import check_target

        try:
            check_target(args.output, "-o", inputs=(args.curve,))
        except ValueError as exc:
            raise InputError(str(exc)) from None
    curve = load(args.curve)
    s = _parse_times(args.at)
    if s.size == 0:
        raise InputError(f"--at {args.at!r}: no times")
    shape = tuple(curve.batch_shape) + tuple(curve.manifold.point_shape)
    ncols = 1 + math.prod(shape)
    estimate = s.size * ncols * 24               # '%.17g' values: about 24 bytes each
    if estimate > MAX_OUTPUT_BYTES and not args.force:
        raise InputError(f"--at {args.at!r}: {s.size} times x {ncols} columns would write about "
                         f"{estimate / 2 ** 30:.3g} GiB (limit {MAX_OUTPUT_BYTES / 2 ** 30:g} "
                         "GiB); pass --force to write it anyway")
    lo, hi = curve.domain
    if not args.extrapolate:
        fuzz = 1e-12 * (hi - lo)
        for j, v in s.bounds():
            if v < lo - fuzz or v > hi + fuzz:
                raise InputError(f"--at: time {v!r} (number {j + 1}) is outside the curve's "
                                 f"domain [{lo:g}, {hi:g}]; pass --extrapolate to extend the end "
                                 "segments")
    header = ["t"] + _coord_names("xva"[args.nu], shape)

    def evaluate(chunk):
        import numpy as np

        with np.errstate(all="ignore"):
            return curve(chunk, nu=args.nu, extrapolate=args.extrapolate or None)

    _write_table(args.output, header, s, evaluate, inputs=(args.curve,))
    if args.output not in (None, "-"):
        print(f"wrote {s.size} {('points', 'velocities', 'accelerations')[args.nu]} of the "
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
    from ._files import atomic_write

    fmt = os.path.splitext(out)[1][1:].lower() or "png"
    import matplotlib.pyplot as plt

    try:
        atomic_write(out, lambda f: ax.figure.savefig(f, format=fmt, dpi=120,
                                                      bbox_inches="tight"),
                     name="-o", inputs=(args.curve, args.data))
    finally:
        plt.close(ax.figure)
    print(f"wrote {out} ({func.__name__} picture)")
    return 0


# -------------------------------------------------------------------- parser
class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``manifit: error: ...`` and exit status 2."""

    def error(self, message):
        sub = self.prog[len("manifit "):] if self.prog.startswith("manifit ") else ""
        hint = f"; see manifit {sub + ' ' if sub else ''}--help"
        self.exit(2, f"manifit: error: {' '.join(message.split())}{hint}\n")


def _lam_arg(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`lam` must be a number >= 0 (or inf); got {text!r}") \
            from None
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"`lam` must be >= 0 (or inf); got {text!r}")
    return v


# Options whose value may start with '-' (a negative number, -inf, a range from -1).
_VALUE_OPTIONS = ("--lam", "--at")


def _join_values(argv):
    """``--lam -inf`` -> ``--lam=-inf``, so that argparse does not read the value as
    an option."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in _VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and argv[i + 1] != "-":
            out.append(f"{a}={argv[i + 1]}")
            i += 2
        else:
            out.append(a)
            i += 1
    return out


def _parser():
    from .._api import METHODS
    from .specs import spec_help

    specs = "manifolds (--manifold):\n" + spec_help()
    p = _Parser(
        prog="manifit", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Smooth curves through time-labelled data on manifolds "
                    "(Gousenbourger, Massart & Absil 2018).",
        epilog="examples:\n"
               "  manifit demo\n"
               "  manifit reproduce --quick\n"
               "  manifit fit data.csv --manifold so3 --lam 1e-3 --method blend -o curve.npz\n"
               "  manifit eval curve.npz --at 0:10:0.01 -o resampled.csv\n"
               "  manifit plot curve.npz --data data.csv -o fig.png\n\n" + specs)
    from .._version import __version__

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
    f.add_argument("--lam", type=_lam_arg, default=None,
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
    e.add_argument("--force", action="store_true",
                   help=f"write more than {MAX_OUTPUT_BYTES // 2 ** 30} GiB of CSV")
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
    argv = _join_values(list(sys.argv[1:] if argv is None else argv))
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
    except (InputError, ValueError, TypeError, OSError, EOFError, OverflowError, RecursionError,
            MemoryError) as exc:
        msg = str(exc) or type(exc).__name__
        if isinstance(exc, OSError) and exc.filename and exc.strerror:
            msg = f"{exc.filename}: {exc.strerror}"
        print(f"manifit: error: {' '.join(msg.splitlines())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:             # pragma: no cover
        print("manifit: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
