"""The parts of ``manifit eval``: its times (``--at`` or ``--rate``, checked
against the curve's domain with the fix that fits each mistake), the columns it
writes (the layout of the fitted data, TUM, KITTI, or the rates) and the rates
of rotations and poses (``--rates body|space``)."""

from __future__ import annotations

import math

from ._errors import InputError
from .columns import _coord_names
from .tables import _parse_times

__all__ = []


def _eval_times(args, curve):
    """The times of ``eval``: `--at` or `--rate`, checked against the domain."""
    from .tables import rate_times

    if (args.at is None) == (args.rate is None):
        raise InputError("eval needs the times: --at (start:stop:step, a list or a file) or "
                         "--rate HZ (the curve's span resampled), one of the two")
    lo, hi = curve.domain
    if args.rate is not None:
        if not (args.rate > 0 and math.isfinite(args.rate)):
            raise InputError(f"--rate {args.rate!r}: the rate must be a positive number of "
                             "times a second (e.g. --rate 100)")
        return rate_times(args.rate, lo, hi)
    s = _parse_times(args.at, curve.time_origin)
    if s.size == 0:
        raise InputError(f"--at {args.at!r}: no times")
    if not args.extrapolate:
        fuzz = 1e-12 * (hi - lo)
        for j, v in s.bounds():
            if v < lo - fuzz or v > hi + fuzz:
                raise InputError(_outside(args.at, v, j, lo, hi, curve.time_origin))
    return s


def _outside(at, v, j, lo, hi, origin):
    """The message for a time outside the domain, with the fix that fits it."""
    span = hi - lo
    base = (f"--at: time {v!r} (number {j + 1}) is outside the curve's domain [{lo!r}, "
            f"{hi!r}]")
    if origin is None and lo > 0 and lo <= lo + v <= hi + 1e-12 * span and v < lo:
        return (f"{base}: the curve's times are those of its data file (absolute, e.g. Unix "
                f"seconds), not seconds from the first time; for {v!r} s after the first time "
                f"write {lo + v!r} (e.g. --at {lo!r}:{hi!r}:STEP, or --rate HZ for the whole "
                "span)")
    if min(abs(v - lo), abs(v - hi)) <= 0.1 * span:
        return (f"{base}: evaluate inside the domain, or pass --extrapolate to continue the end "
                "segments beyond the data")
    return (f"{base}, by {min(abs(v - lo), abs(v - hi)):.3g} s (the span is {span:.3g} s): "
            "give times inside the domain (--rate HZ resamples the whole span); --extrapolate "
            "this far would only continue the end cubics")


def _saved_layout(curve):
    """The column layout of the data the curve was fitted to (kept in its file)."""
    from .columns import Layout

    text = curve.__dict__.get("_columns")
    if isinstance(text, str) and not curve.batch_shape:
        try:
            return Layout.from_string(text)
        except ValueError:
            return None
    return None


def _eval_layout(args, curve, spec, shape):
    """The header and the column layout of ``eval``'s output."""
    from .columns import Layout, default_layout

    saved = _saved_layout(curve)
    if args.rates is not None:
        if spec not in ("so3", "quaternions", "se3"):
            raise InputError(f"--rates: angular velocities need a curve on so3, quaternions or "
                             f"se3; this curve is on {spec} (use --nu 1 for its velocity)")
        names = ["wx", "wy", "wz"] + (["vx", "vy", "vz"] if spec == "se3" else [])
        return [saved.time_name if saved is not None else "t"] + names, None
    if args.format == "tum":
        from .formats import TUM_LAYOUT

        return ["#", "timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"], Layout(*TUM_LAYOUT)
    if args.format == "kitti":
        return [], default_layout(curve.manifold, spec, 12)
    layout = saved
    if layout is None:
        return ["t"] + _coord_names("xva"[args.nu], shape), None
    names = list(layout.names) if args.nu == 0 else layout.derivative_names(args.nu, shape)
    return [layout.time_name] + names, layout


def _rates(curve, chunk, frame, spec, extrapolate):
    """Angular velocity (and, on se3, the velocity of the origin) in `frame`."""
    import numpy as np

    w = curve.angular_velocity(chunk, frame=frame, extrapolate=extrapolate)
    if spec != "se3":
        return w
    g = curve(chunk, extrapolate=extrapolate)
    v = curve(chunk, nu=1, extrapolate=extrapolate)[..., :3, 3]
    if frame == "body":
        v = np.einsum("...ji,...j->...i", g[..., :3, :3], v)
    return np.concatenate([w, v], axis=-1)


def _check_eval_options(args, curve, spec):
    if args.rates is not None and (args.nu != 0 or args.format != "csv"):
        raise InputError("--rates writes a CSV of angular (and linear) velocities: drop --nu and "
                         "--format")
    if args.format != "csv" and (spec != "se3" or args.nu != 0 or curve.batch_shape):
        raise InputError(f"--format {args.format}: writes poses of an se3 curve (--nu 0); "
                         f"this curve is on {spec}" + (f" and --nu is {args.nu}" if args.nu
                                                        else ""))
