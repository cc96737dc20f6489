"""The ``manifit`` command line: demo, reproduce, and fit / eval / plot for user data.

Bad input (a malformed CSV, an unknown manifold, a damaged curve file, ...)
ends with one line on stderr naming the file, row and column, and exit status
2; never with a traceback.
"""

from __future__ import annotations

import argparse
import math
import os
import sys

__all__ = ["main"]

from .datafiles import InputError  # noqa: E402


#: Largest estimated output of ``manifit eval`` without ``--force`` (bytes).
MAX_OUTPUT_BYTES = 1 << 30
from .tables import _write_table  # noqa: E402


# ------------------------------------------------------------------ commands
def _cmd_demo(args):
    from .demo import run_demo

    run_demo(args.out, figures=not args.no_figures)
    return 0


def _cmd_warmup(args):
    from .warmup import DEFAULT_SPACES, run_warmup

    return run_warmup(args.jobs, tuple(args.space or DEFAULT_SPACES), quiet=args.quiet)


def _cmd_reproduce(args):
    from .reproduce import run_reproduce

    run_reproduce(args.section, quick=args.quick, out_dir=args.out,
                  progress=not args.no_progress, figures=not args.no_figures)
    return 0


def _manifold(args):
    from .specs import manifold_from_spec, spec_of

    text = args.manifold
    if text is None:
        if getattr(args, "format", "csv") == "csv":
            raise InputError("--manifold is required (e.g. -m so3); see manifit fit --help")
        text = "se3"
    try:
        M = manifold_from_spec(text)
    except ValueError as exc:
        raise InputError(f"--manifold {text!r}: {exc}") from None
    spec = spec_of(M)
    if getattr(args, "format", "csv") != "csv" and spec != "se3":
        raise InputError(f"--format {args.format}: the poses live on se3, not on {spec}")
    return M, spec


def _check_options(args):
    """Refuse options that the input format would ignore."""
    fmt = getattr(args, "format", "csv")
    columns, times = getattr(args, "columns", None), getattr(args, "times", None)
    if columns is not None and fmt != "csv":
        raise InputError(f"--columns: --format {fmt} has fixed columns; drop --columns (it "
                         "names the columns of a CSV file)")
    if columns is not None and not [c for c in columns.split(",") if c.strip()]:
        raise InputError("--columns: no names given; pass the column names, comma separated "
                         "(e.g. --columns t,qw,qx,qy,qz), or drop --columns to use the header")
    if times is not None and fmt != "kitti":
        raise InputError(f"--times: only --format kitti reads its times from another file; "
                         f"--format {fmt} has a time column, drop --times")


def _read(args, M, spec):
    """The data set of `args.data`, notes printed on stderr."""
    from .datafiles import check_increasing, read_data

    _check_options(args)
    fmt = getattr(args, "format", "csv")
    if fmt != "csv":
        from .formats import read_trajectory

        data = read_trajectory(args.data, fmt, getattr(args, "times", None),
                               project=args.project)
        check_increasing(data.t, data.where)
    else:
        columns = None
        if getattr(args, "columns", None) is not None:
            columns = [c for c in args.columns.split(",")]
        data = read_data(args.data, M, spec, project=args.project, columns=columns)
    for note in data.notes:
        print(f"manifit: note: {note}", file=sys.stderr)
    return data


def _cmd_fit(args):
    import numpy as np

    from .._api import make_smoothing_spline
    from .formats import residual_summary
    from .io import curve_bytes, save

    M, spec = _manifold(args)
    data = _read(args, M, spec)
    t, y, where = data.t, data.y, data.where
    out = args.output or ("-" if args.data == "-" else os.path.splitext(args.data)[0] + ".npz")
    if out != "-":
        from ._files import check_target

        try:
            check_target(out, "-o", inputs=(args.data,))
        except ValueError as exc:
            raise InputError(str(exc)) from None
    curve = make_smoothing_spline(M, t, y, lam=args.lam, method=args.method,
                                  bc_type=args.bc_type)
    if data.layout is not None and len(data.layout.to_string()) <= 1000:
        curve._columns = data.layout.to_string()          # kept in the curve file
    with np.errstate(all="ignore"):
        fitted = np.asarray(curve(t))
    bad = ~np.all(np.isfinite(fitted.reshape(len(t), -1)), axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputError(f"the fitted curve is not finite (NaN at {where(i)}, lam = "
                         f"{_lam_text(curve.lam)}); nothing was written: try another --lam or "
                         "--method")
    if out == "-":
        sys.stdout.buffer.write(curve_bytes(curve))
        sys.stdout.buffer.flush()
    else:
        save(curve, out)
    span = (f"{t[0]}, {t[-1]}" if t.dtype.kind == "M" else f"{float(t[0])!r}, {float(t[-1])!r}")
    fitted_by = getattr(curve, "method", args.method)     # the blend where the default hands over
    print(f"fitted {fitted_by} curve on {spec} to {len(t)} points, t in [{span}], lam = "
          f"{_lam_text(curve.lam)}; {residual_summary(M, spec, fitted, y, where)}; wrote "
          f"{'standard output' if out == '-' else out}",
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
    from ._eval import _check_eval_options, _eval_layout, _eval_times, _rates

    curve = load(args.curve)
    spec = spec_of(curve.manifold)
    _check_eval_options(args, curve, spec)
    s = _eval_times(args, curve)
    shape = tuple(curve.batch_shape) + tuple(curve.manifold.point_shape)
    header, layout = _eval_layout(args, curve, spec, shape)
    ncols = len(header) if args.rates is not None else 1 + math.prod(shape)
    estimate = s.size * ncols * 24               # about 24 bytes a value at most
    if estimate > MAX_OUTPUT_BYTES and not args.force:
        raise InputError(f"{s.size} times x {ncols} columns would write about "
                         f"{estimate / 2 ** 30:.3g} GiB (limit {MAX_OUTPUT_BYTES / 2 ** 30:g} "
                         "GiB); use fewer times or pass --force to write it anyway")
    extrapolate = args.extrapolate or None

    def evaluate(chunk):
        import numpy as np

        with np.errstate(all="ignore"):
            if args.rates is not None:
                return _rates(curve, chunk, args.rates, spec, extrapolate)
            v = curve(chunk, nu=args.nu, extrapolate=extrapolate)
        if layout is not None and (args.nu == 0 or layout.kind == "ambient"):
            v = layout.table(v) if args.nu == 0 else v.reshape(len(v), -1)[:, layout.slots]
        return v

    _write_table(args.output, header, s, evaluate, inputs=(args.curve,),
                 origin=curve.time_origin, fmt=args.format)
    if args.output not in (None, "-"):
        what = (f"{args.rates}-frame rates" if args.rates is not None else
                ("points", "velocities", "accelerations")[args.nu])
        print(f"wrote {s.size} {what} of the {curve.method} curve on {spec} to {args.output}")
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
        ds = _read(args, curve.manifold, spec)
        t = ds.t
        if t.dtype.kind == "M":
            t = (t - (curve.time_origin if curve.time_origin is not None else t[0])) \
                / __import__("numpy").timedelta64(1, "s")
        data = (t, ds.y)
    func = plot.components if args.kind == "components" else plot._PICK(curve)
    ax = func(curve, data)
    ax.set_title(f"{curve.method} curve on {spec}, lam = {_lam_text(curve.lam)}")
    out = args.output or os.path.splitext(args.curve)[0] + ".png"
    from ._files import atomic_write

    fmt = os.path.splitext(out)[1][1:].lower() or "png"
    import matplotlib.pyplot as plt

    try:
        atomic_write(out, lambda f: ax.figure.savefig(f, format=fmt, dpi=150,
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
    """`--lam`: a number, or one per factor (``1e-3,auto`` on se3: rotation, translation)."""
    if "," in text:
        return [None if p.strip().lower() in ("auto", "gcv") else _lam_arg(p)
                for p in text.split(",")]
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`lam` must be a number >= 0 (or inf); got {text!r}") \
            from None
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"`lam` must be >= 0 (or inf); got {text!r}")
    return v


def _lam_text(lam):
    """``0.001`` or ``(0.001, 2.5)`` (one per factor)."""
    if isinstance(lam, tuple):
        return "(" + ", ".join(f"{v:g}" for v in lam) + ")"
    return f"{lam:g}"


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
    from .._types import DEFAULT_METHOD
    from .specs import spec_help

    specs = "manifolds (--manifold):\n" + spec_help()
    p = _Parser(
        prog="manifit", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Smooth curves through time-labelled data on manifolds "
                    "(Gousenbourger, Massart & Absil 2018).",
        epilog="examples:\n"
               "  manifit demo\n"
               "  manifit warmup\n"
               "  manifit reproduce --quick\n"
               "  manifit fit data.csv --manifold so3 --lam 1e-3 --method blend -o curve.npz\n"
               "  manifit eval curve.npz --at 0:10:0.01 -o resampled.csv\n"
               "  manifit plot curve.npz --data data.csv -o fig.png\n\n" + specs)
    from .._version import __version__

    p.add_argument("--version", action="version", version=f"manifit {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_demo_reproduce(sub)
    _add_fit(sub, specs, METHODS, DEFAULT_METHOD)
    _add_eval(sub)
    _add_plot(sub)
    return p


def _add_demo_reproduce(sub):
    d = sub.add_parser("demo", help="the paper's examples by every method: tables, figures, "
                                    "report.md")
    d.add_argument("--out", default="manifit-demo", help="output folder (default manifit-demo)")
    d.add_argument("--no-figures", action="store_true", help="tables only")
    d.set_defaults(func=_cmd_demo)

    from .warmup import SPACES

    w = sub.add_parser("warmup", help="compile the kernels of the common fits into numba's "
                                      "cache (once after installing: later first calls "
                                      "load them)")
    w.add_argument("--jobs", "-j", type=int, default=None,
                   help="processes at a time (default: one per CPU)")
    w.add_argument("--space", action="append", choices=list(SPACES),
                   help="this space (repeatable; default: S^2, SO(3), SE(3), R^3)")
    w.add_argument("--quiet", "-q", action="store_true", help="no report")
    w.set_defaults(func=_cmd_warmup)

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


def _add_fit(sub, specs, methods, default_method):
    f = sub.add_parser(
        "fit", help="fit a curve to a data file and save it (.npz)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Fit a smoothing spline to time-labelled points and save the curve.\n\n"
                    "DATA: a CSV file (or - for standard input): a header naming the columns,\n"
                    "then one row per data point; commas, tabs or spaces separate the cells.\n"
                    "Known names select and order the columns: t / time / timestamp; qw qx qy\n"
                    "qz (or w x y z); x y z; r00 ... r22 (rotation entries); tx ty tz; any\n"
                    "coordinate by its row-major index (x0_0, m00, c0).  Without a header: the\n"
                    "time, then the point row-major (a 3x3 rotation: 9 values; se3: the 16\n"
                    "entries of the 4x4 matrix or the 12 of [R | t]).  Times are seconds or\n"
                    "ISO-8601 (2024-05-01T12:00:00.5; the curve then counts seconds from the\n"
                    "first time).  Or .npy (the same table) or .npz (arrays t and y).\n"
                    "Quaternions within 1e-3 of unit norm and points within 1e-5 of the\n"
                    "manifold (values rounded to 6 decimals) are projected onto it, with a\n"
                    "note.  --format tum / kitti / euroc reads trajectory files (se3).",
        epilog=specs + "\n\nmethods (--method):\n" +
        "\n".join(f"  {k:<16} {v}" for k, v in methods.items()))
    f.add_argument("data", help="data file (.csv, .txt, .tsv, .npy, .npz; - : standard input)")
    f.add_argument("--manifold", "-m", metavar="SPEC",
                   help="the manifold, e.g. so3, sphere:2, spd:3 (list below); se3 with "
                        "--format tum/kitti/euroc")
    f.add_argument("--lam", type=_lam_arg, default=None,
                   help="smoothing parameter >= 0 (SciPy's convention; 0 interpolates; "
                        "default: chosen by generalized cross-validation); on se3 (and "
                        "products) one per factor, comma separated, auto to choose it: "
                        "--lam auto,auto smooths rotation and translation each on its own "
                        "scale")
    f.add_argument("--method", default=default_method, choices=list(methods),
                   help=f"the fitting method (default: {default_method}, the minimiser of "
                        "the objective; blend: the paper's blended spline)")
    f.add_argument("--bc-type", default="natural",
                   choices=["natural", "not-a-knot", "clamped", "periodic"],
                   help="end conditions, as SciPy's bc_type (default natural; clamped: zero "
                        "end velocities; periodic: the last datum equal to the first)")
    f.add_argument("--format", default="csv", choices=["csv", "tum", "kitti", "euroc"],
                   help="csv (default); tum: t tx ty tz qx qy qz qw; kitti: the 12 entries "
                        "of [R | t] a line; euroc: the EuRoC ground truth CSV (#timestamp "
                        "in ns, p_RS_R_x [m] ..., q_RS_w [] ...)")
    f.add_argument("--times", metavar="FILE",
                   help="--format kitti: the times, one a line (KITTI's times.txt)")
    f.add_argument("--columns", metavar="NAMES",
                   help="column names, comma separated, in place of the header "
                        "(e.g. t,qw,qx,qy,qz)")
    f.add_argument("--project", action="store_true",
                   help="project every point onto the manifold first (every quaternion "
                        "normalised, every rotation matrix made orthonormal); without it "
                        "quaternions within 1e-3 of unit norm and points within 1e-5 of "
                        "the manifold are projected, with a note")
    f.add_argument("-o", "--output", help="curve file to write (default: DATA with .npz; "
                                          "- : standard output)")
    f.set_defaults(func=_cmd_fit)


def _add_eval(sub):
    e = sub.add_parser(
        "eval", help="evaluate a saved curve; CSV to stdout or -o",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Evaluate a saved curve at given times.\n\n"
                    "Numeric times are on the curve's own clock: the times of its data file\n"
                    "as written (Unix seconds such as 1305031098.6659 for TUM and EuRoC\n"
                    "files, seconds after KITTI's times.txt origin, frame numbers for KITTI\n"
                    "without one).  A curve fitted to ISO-8601 times counts seconds from its\n"
                    "first time and also takes ISO-8601 times.  Times are written at full\n"
                    "precision (Python's shortest round-trip form).",
        epilog="examples:\n"
               "  manifit eval traj.npz --at 1305031098.6659:1305031101.6659:0.01\n"
               "  manifit eval traj.npz --rate 100 --rates body -o rates.csv\n"
               "  manifit eval traj.npz --rate 30 --format tum -o resampled.txt")
    e.add_argument("curve", help="curve file written by manifit fit")
    e.add_argument("--at",
                   help="times: start:stop:step (stop included when on the grid, decided on "
                        "the decimals as written), a comma list, or a file (.csv first "
                        "column, .npy; - : standard input); numbers on the curve's clock "
                        "(see above); write --at=-1:1:0.1 when the first time is negative")
    e.add_argument("--rate", type=float, metavar="HZ",
                   help="instead of --at: the curve's whole span resampled at HZ times a "
                        "second, from its first time")
    e.add_argument("--rates", choices=["body", "space"],
                   help="write rates instead of points (so3, quaternions, se3): angular "
                        "velocity wx wy wz in rad/s in the body frame (as RotationSpline) or "
                        "the space (world) frame, and on se3 the velocity vx vy vz of the "
                        "body's origin in the same frame (data units a second)")
    e.add_argument("--nu", type=int, default=0, choices=[0, 1, 2],
                   help="0: points, 1: velocities, 2: accelerations (ambient coordinates)")
    e.add_argument("--extrapolate", action="store_true",
                   help="allow times outside the curve's domain")
    e.add_argument("--format", default="csv", choices=["csv", "tum", "kitti"],
                   help="csv (default: the columns of the fitted data); tum or kitti for an "
                        "se3 curve")
    e.add_argument("--force", action="store_true",
                   help=f"write more than {MAX_OUTPUT_BYTES // 2 ** 30} GiB of CSV")
    e.add_argument("-o", "--output", help="CSV file (default: stdout)")
    e.set_defaults(func=_cmd_eval)


def _add_plot(sub):
    g = sub.add_parser("plot", help="draw a saved curve (picture chosen for its manifold)")
    g.add_argument("curve", help="curve file written by manifit fit")
    g.add_argument("--data", help="data file to draw with the curve")
    g.add_argument("--project", action="store_true", help="project the data points first")
    g.add_argument("--columns", metavar="NAMES", help="column names in place of the header")
    g.add_argument("--kind", default="auto", choices=["auto", "components"],
                   help="auto: sphere / circle / frames / ellipses / components by manifold")
    g.add_argument("-o", "--output", help="image file (default: CURVE with .png)")
    g.set_defaults(func=_cmd_plot)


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
