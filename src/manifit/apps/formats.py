"""The command line's trajectory formats (``--format tum`` / ``kitti`` / ``euroc``) and
its residual summary (the metric and unit of the distances it prints).

* ``tum``: ``t tx ty tz qx qy qz qw`` a line, spaces (commas also accepted),
  ``#`` comments; the quaternion scalar-last.
* ``kitti``: the 12 entries of ``[R | t]`` row by row, no times (``--times
  times.txt`` gives them; else the frame numbers 0, 1, 2, ... are used).
* ``euroc``: the EuRoC ground truth CSV (``#timestamp`` in ns, ``p_RS_R_x [m]``
  ..., ``q_RS_w []`` ... w first; velocity and bias columns ignored).

Rounded rotations follow the rule of :mod:`.apps._poses` (quaternions within
1e-3 of unit norm normalised, matrices within 1e-4 of SO(3) projected, each
with a note; ``--project`` projects any).

Both read from a file or standard input (``-``) and write to a file
(atomically) or standard output, numbers in Python's shortest round-trip form.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from .columns import Layout
from .datafiles import DataSet, InputError, parse_times

__all__ = ["FORMATS", "read_trajectory", "write_trajectory", "residual_summary", "fmt_number"]

FORMATS = ("csv", "tum", "kitti", "euroc")
TUM_LAYOUT = ("quat+t", ["tx", "ty", "tz", "qx", "qy", "qz", "qw"], range(7), "timestamp")


def fmt_number(v):
    """Python's shortest round-trip spelling of a float (``9.6``, not
    ``9.5999999999999996``)."""
    return repr(float(v))


def _poses(r, p):
    g = np.zeros((len(r), 4, 4))
    g[:, :3, :3], g[:, :3, 3], g[:, 3, 3] = r, p, 1.0
    return g


def _kitti_times(times, n, name, project):
    """The times of a KITTI file from `times` (a file, one a line), or the frame
    numbers with a note."""
    if times is None:
        return np.arange(n, dtype=float), ["KITTI files carry no times: the frame numbers "
                                           "0, 1, 2, ... are the times (pass --times times.txt)"]
    from ._text import read_source
    from .datafiles import _split

    tname, text = read_source(times, "--times")
    _, cells, tl = _split(text, tname)
    t = parse_times([c[0] for c in cells], lambda i: f"{tname}, line {tl[i]}, column 1")
    if len(t) != n:
        raise InputError(f"--times {tname}: {len(t)} times for {n} poses of {name}; give one "
                         "time a pose")
    return t, []


def read_trajectory(path, fmt, times=None, project=False):
    """A :class:`~manifit.apps.datafiles.DataSet` of SE(3) poses read from a TUM,
    KITTI or EuRoC file (`times`: a file of times for KITTI; `project`: every
    rotation projected, however far)."""
    from scipy.spatial.transform import Rotation

    from ._poses import euroc_table, kitti_table, tum_table

    if fmt == "kitti":
        name, r, p, lines, notes = kitti_table(path, project=project, fix="--project")
        t, more = _kitti_times(times, len(r), name, project)
        notes = notes + more
        layout = Layout("rt", [f"r{i}{j}" if j < 3 else "txyz"[i + 1] for i in range(3)
                               for j in range(4)], range(12))
    else:
        table = tum_table if fmt == "tum" else euroc_table
        name, t, q, p, lines, notes = table(path, project=project, fix="--project")
        r = Rotation.from_quat(q).as_matrix()
        layout = Layout(*TUM_LAYOUT)
    where = lambda i: f"{name}, line {lines[i]}"  # noqa: E731
    if len(t) < 2:
        raise InputError(f"{name}: at least two poses are needed, got {len(t)}")
    return DataSet(t, _poses(r, p), where, layout, notes)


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
