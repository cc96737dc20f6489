"""The command line's trajectory formats (``--format tum`` / ``--format kitti``) and
its residual summary (the metric and unit of the distances it prints).

* ``tum``: ``t tx ty tz qx qy qz qw`` a line, spaces (commas also accepted),
  ``#`` comments; the quaternion scalar-last.
* ``kitti``: the 12 entries of ``[R | t]`` row by row, no times (``--times
  times.txt`` gives them; else the frame numbers 0, 1, 2, ... are used).

Both read from a file or standard input (``-``) and write to a file
(atomically) or standard output, numbers in Python's shortest round-trip form.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from .columns import _NEAR, Layout
from .datafiles import DataSet, InputError, _parse_number, _read_text, parse_times

__all__ = ["FORMATS", "read_trajectory", "write_trajectory", "residual_summary", "fmt_number"]

FORMATS = ("csv", "tum", "kitti")
TUM_LAYOUT = ("quat+t", ["tx", "ty", "tz", "qx", "qy", "qz", "qw"], range(7), "timestamp")


def fmt_number(v):
    """Python's shortest round-trip spelling of a float (``9.6``, not
    ``9.5999999999999996``)."""
    return repr(float(v))


def _rows(path, ncol, fmt):
    name = "standard input" if path == "-" else path
    rows, lines = [], []
    for lineno, line in enumerate(_read_text(path).splitlines(), 1):
        cells = line.split("#", 1)[0].replace(",", " ").split()
        if not cells:
            continue
        if len(cells) != ncol:
            raise InputError(f"{name}, line {lineno}: a {fmt} file has {ncol} numbers a line; "
                             f"this one has {len(cells)}")
        rows.append(cells)
        lines.append(lineno)
    if len(rows) < 2:
        raise InputError(f"{name}: at least two poses are needed, got {len(rows)}")
    return name, rows, lines


def read_trajectory(path, fmt, times=None):
    """A :class:`~manifit.apps.datafiles.DataSet` of SE(3) poses read from a TUM
    or KITTI file (`times`: a file of times for KITTI)."""
    from scipy.spatial.transform import Rotation

    ncol = 8 if fmt == "tum" else 12
    name, rows, lines = _rows(path, ncol, fmt.upper())
    where = lambda i: f"{name}, line {lines[i]}"  # noqa: E731
    notes = []
    first = 1 if fmt == "tum" else 0
    a = np.array([[_parse_number(c, f"{where(i)}, column {j + 1 + first}")
                   for j, c in enumerate(r[first:])] for i, r in enumerate(rows)])
    g = np.zeros((len(a), 4, 4))
    g[:, 3, 3] = 1.0
    if fmt == "tum":
        t = parse_times([r[0] for r in rows], lambda i: f"{where(i)}, column 1")
        q = a[:, 3:]
        norm = np.linalg.norm(q, axis=1)
        off = np.abs(norm - 1)
        if not np.all(off <= _NEAR):
            i = int(np.argmax(~(off <= _NEAR)))
            raise InputError(f"{where(i)}, columns 5-8: the quaternion has norm {norm[i]:.9g}, "
                             f"not 1 (to within {_NEAR:g})")
        if np.any(off > 1e-12):
            notes.append(f"{int(np.sum(off > 1e-12))} quaternion(s) normalised (largest "
                         f"|norm - 1| = {float(np.max(off)):.2g})")
        g[:, :3, :3] = Rotation.from_quat(q / norm[:, None]).as_matrix()
        g[:, :3, 3] = a[:, :3]
        layout = Layout(*TUM_LAYOUT)
    else:
        m = a.reshape(-1, 3, 4)
        r = m[:, :, :3]
        err = np.max(np.abs(np.swapaxes(r, 1, 2) @ r - np.eye(3)), axis=(1, 2))
        err = np.maximum(err, np.abs(np.linalg.det(r) - 1.0))
        if not np.all(err <= _NEAR):
            i = int(np.argmax(~(err <= _NEAR)))
            raise InputError(f"{where(i)}: R is not a rotation (off by {err[i]:.3g}, more than "
                             f"{_NEAR:g})")
        if np.any(err > 1e-12):
            notes.append(f"{int(np.sum(err > 1e-12))} rotation(s) off by at most "
                         f"{float(np.max(err)):.2g} (rounded values); projected onto SO(3)")
            r = Rotation.from_matrix(r).as_matrix()
        g[:, :3, :3], g[:, :3, 3] = r, m[:, :, 3]
        if times is None:
            t = np.arange(len(a), dtype=float)
            notes.append("KITTI files carry no times: the frame numbers 0, 1, 2, ... are the "
                         "times (pass --times times.txt)")
        else:
            from .datafiles import _split

            _, cells, tl = _split(_read_text(times), times)
            t = parse_times([c[0] for c in cells], lambda i: f"{times}, row {tl[i]}")
            if len(t) != len(a):
                raise InputError(f"--times {times}: {len(t)} times for {len(a)} poses of {name}")
        layout = Layout("rt", [f"r{i}{j}" if j < 3 else "txyz"[i + 1] for i in range(3)
                               for j in range(4)], range(12))
    return DataSet(t, g, where, layout, notes)


def write_trajectory(path, fmt, s, poses, inputs=()):
    """Write poses at times `s` (numbers or ISO strings) as TUM or KITTI."""
    from scipy.spatial.transform import Rotation

    from ._files import atomic_write

    g = np.asarray(poses, dtype=float)
    if fmt == "tum":
        q = Rotation.from_matrix(g[:, :3, :3]).as_quat(canonical=True)
        table = np.column_stack([g[:, :3, 3], q])
        lines = [" ".join([str(ti), *map(fmt_number, row)]) for ti, row in zip(s, table)]
        head = "# timestamp tx ty tz qx qy qz qw\n"
    else:
        table = g[:, :3, :].reshape(len(g), 12)
        lines = [" ".join(map(fmt_number, row)) for row in table]
        head = ""
    text = head + "\n".join(lines) + "\n"
    if path in (None, "-"):
        sys.stdout.write(text)
    else:
        atomic_write(path, lambda f: f.write(text), binary=False, name="-o", inputs=inputs)


# ------------------------------------------------------------ residual summary
def residual_summary(M, spec, fitted, y, where):
    """One phrase: the largest distance from the curve to the data, with its metric
    and unit, and the rotation angle in degrees where the manifold has one (so
    that ``so3`` and ``quaternions`` report the same angle)."""
    d = np.asarray(M.dist(fitted, y), dtype=float).reshape(len(y), -1).max(axis=1)
    i = int(np.argmax(d))
    base = f"largest distance to the data {d[i]:.3g}"
    if spec == "so3":
        return (f"{base} at {where(i)} (geodesic distance of so3 with the Frobenius metric, "
                f"sqrt(2) x the rotation angle in rad: a rotation of "
                f"{math.degrees(d[i] / math.sqrt(2)):.3g} deg)")
    if spec == "quaternions":
        return (f"{base} at {where(i)} (arc length on the unit sphere S^3, half the rotation "
                f"angle in rad: a rotation of {math.degrees(2 * d[i]):.3g} deg)")
    if spec == "se3":
        from ..manifolds import SO

        f, yy = np.asarray(fitted), np.asarray(y)
        ang = np.asarray(SO(3).dist(f[..., :3, :3], yy[..., :3, :3])).reshape(len(y), -1)
        ang = np.degrees(ang.max(axis=1) / math.sqrt(2))
        tr = np.linalg.norm(f[..., :3, 3] - yy[..., :3, 3], axis=-1).reshape(len(y), -1)
        tr = tr.max(axis=1)
        j, k = int(np.argmax(ang)), int(np.argmax(tr))
        return (f"{base} at {where(i)} (se3 product metric, sqrt(2 angle^2 + |dt|^2)); "
                f"largest rotation error {ang[j]:.3g} deg at {where(j)}, largest translation "
                f"error {tr[k]:.3g} (data units) at {where(k)}")
    name = spec.split(":")[0]
    metric = {"sphere": "great-circle distance in rad",
              "euclidean": "Euclidean distance in the data's units",
              "spd": "distance of spd with its metric (dimensionless)"}.get(
        name, f"geodesic distance of {spec}")
    return f"{base} at {where(i)} ({metric})"
