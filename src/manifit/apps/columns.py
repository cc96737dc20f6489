"""Column layouts of the command line's data files: which column is the time,
which are the point's coordinates, and in which order.

A header line selects and orders the columns by name:

* the time: ``t``, ``time``, ``timestamp`` (also ``times``, ``stamp``,
  ``seconds``), in seconds or in the unit written in brackets after the name:
  ``timestamp [ns]``, ``[us]``, ``[ms]``, ``[s]`` (another unit is an error
  naming the column);
* quaternions: ``qw qx qy qz`` (any order; ``q_w``, ``quat_w`` too), or
  ``w x y z`` on ``quaternions`` -- on ``so3`` and ``se3`` they are turned into
  rotation matrices;
* translations (``se3``): ``tx ty tz`` (or ``x y z`` beside ``q*`` names;
  ``p_x``, ``pos_x``, ``position.x``);
* EuRoC's ``p_RS_R_x [m]`` ... and ``q_RS_w []`` ... (its ``#timestamp`` then in
  ns); its velocity ``v_RS_R_*`` and bias ``b_w_RS_S_*``, ``b_a_RS_S_*`` columns
  are ignored, with a note;
* rotation matrix entries: ``r00 ... r22`` (0-based; ``r11 ... r33`` is read as
  1-based), with ``tx ty tz`` for the 12-column ``[R | t]`` of ``se3``;
* any coordinate of the point by its index: a common prefix and the indices
  row-major, ``x0_0 ... x3_3`` (what ``manifit eval`` writes), ``m00 ... m33``,
  or ``c0 ... c15`` (flat);
* ``x y z`` (and ``x y``) for ``sphere:1``, ``sphere:2``, ``euclidean:2``,
  ``euclidean:3``; on ``euclidean`` any other names are taken in file order.

An unknown or contradictory header is an error naming the columns.  Without a
header the columns are positional: the time, then the point row-major (on
``se3``: 16 entries of the 4 x 4 matrix, or the 12 of ``[R | t]`` row by row).

A :class:`Layout` turns a table into points (:meth:`Layout.points`) and points
back into a table in the same layout (:meth:`Layout.table`), so that ``manifit
eval`` writes the columns that the data had.
"""

from __future__ import annotations

import re

import numpy as np

from ._errors import InputError
from ._text import split_unit

__all__ = ["Layout", "layout_from_header", "default_layout", "TIME_NAMES", "split_unit"]

TIME_NAMES = ("t", "time", "timestamp", "times", "stamp", "seconds", "sec")
_QUAT = re.compile(r"^(?:[a-z0-9_.]*\.)?(?:q|quat|quaternion|orientation)(?:_[a-z0-9]+)?[_.]?([wxyz])$")
_TRANS = re.compile(r"^(?:[a-z0-9_.]*\.)?(?:t|p|pos|position|trans|translation)"
                    r"(?:_[a-z0-9]+_[a-z0-9]+)?[_.]?([xyz])$")
#: EuRoC's velocity and bias columns, ignored by name (``v_RS_R_x``, ``b_w_RS_S_x``, ...).
_IGNORED = re.compile(r"^(?:v_[a-z0-9]+_[a-z0-9]+|b_[wa]_[a-z0-9]+_[a-z0-9]+)_[xyz]$")
#: EuRoC's frame-tagged pose names (``p_RS_R_x``, ``q_RS_w``): stamps in ns.
_EUROC = re.compile(r"^(?:p_[a-z0-9]+_[a-z0-9]+_[xyz]|q_[a-z0-9]+_[wxyz])$")
_RMAT = re.compile(r"^r[_.]?(\d)[_.]?(\d)$")
_INDEX = re.compile(r"^([a-z]+)[_.]?(\d+(?:_\d+)*)$")
_XYZW = "xyzw"


def _coord_names(prefix, shape):
    import numpy as np

    if len(shape) == 0:
        return [prefix]
    return [prefix + "_".join(map(str, idx)) for idx in np.ndindex(*shape)]


def _clean(name):
    """Lower case, no spaces, no leading ``#``, no unit in brackets."""
    return split_unit(name)[0]


class Layout:
    """How the coordinate columns of a table map to points of a manifold.

    Parameters
    ----------
    kind : {"ambient", "quat", "quat+t", "rt"}
        ``ambient``: the point's ambient coordinates (row-major); ``quat``:
        a quaternion (x, y, z, w) for a rotation matrix; ``quat+t``: a
        translation and a quaternion (TUM's ``tx ty tz qx qy qz qw``) for a
        pose; ``rt``: the 3 x 4 ``[R | t]`` row-major for a pose.
    names : sequence of str
        The coordinate columns' names, in table order.
    slots : sequence of int
        For each column, its place in the kind's canonical vector.
    time_name : str
        The time column's name.
    """

    def __init__(self, kind, names, slots, time_name="t"):
        self.kind, self.names = kind, tuple(names)
        self.slots, self.time_name = np.asarray(slots, dtype=int), time_name

    def __repr__(self):
        return f"Layout({self.kind!r}, {list(self.names)})"

    # --------------------------------------------------------- file storage
    def to_string(self):
        """``kind;time;name=slot,...`` (kept in the curve file)."""
        return ";".join([self.kind, self.time_name,
                         ",".join(f"{n}={s}" for n, s in zip(self.names, self.slots))])

    @classmethod
    def from_string(cls, text):
        kind, time_name, cols = text.split(";", 2)
        pairs = [c.rpartition("=") for c in cols.split(",")]
        return cls(kind, [p[0] for p in pairs], [int(p[2]) for p in pairs], time_name)

    # --------------------------------------------------------- conversion
    def points(self, table, M, where, notes, project=False):
        """Points of shape ``(n, *M.point_shape)`` from the coordinate columns
        (quaternions normalised by the rule of :mod:`._poses`)."""
        v = np.empty_like(table)
        v[:, self.slots] = table
        ps = tuple(M.point_shape)
        if self.kind == "ambient":
            return v.reshape((len(v),) + ps)
        from scipy.spatial.transform import Rotation

        q = v[:, -4:] if self.kind == "quat+t" else v
        if self.kind in ("quat", "quat+t"):
            from ._poses import unit_quaternions

            q, more = unit_quaternions(q, where, project, "--project")
            notes.extend(more)
            r = Rotation.from_quat(q).as_matrix()
            if self.kind == "quat":
                return r
            return _pose(r, v[:, :3])
        m = v.reshape(-1, 3, 4)
        return _pose(m[:, :, :3], m[:, :, 3])

    def table(self, y):
        """The coordinate columns of points `y` (n, *point_shape)."""
        y = np.asarray(y, dtype=float)
        n = len(y)
        if self.kind == "ambient":
            v = y.reshape(n, -1)
        else:
            from scipy.spatial.transform import Rotation

            if self.kind == "quat":
                v = Rotation.from_matrix(y).as_quat(canonical=True)
            elif self.kind == "quat+t":
                v = np.column_stack([y[:, :3, 3],
                                     Rotation.from_matrix(y[:, :3, :3]).as_quat(canonical=True)])
            else:
                v = y[:, :3, :].reshape(n, 12)
        return v[:, self.slots]

    def derivative_names(self, nu, shape):
        """Column names of the `nu`-th derivative (ambient coordinates)."""
        if self.kind == "ambient":
            return [n + ("_dot", "_ddot")[nu - 1] for n in self.names]
        return _coord_names("va"[nu - 1], shape)


#: Points this close to the manifold (6-decimal files) are projected with a note.
_NEAR = 1e-5


def _pose(r, p):
    g = np.zeros((len(r), 4, 4))
    g[:, :3, :3], g[:, :3, 3], g[:, 3, 3] = r, p, 1.0
    return g


# ------------------------------------------------------------------ defaults
def default_layout(M, spec, ncols):
    """The positional layout of a headerless table of `ncols` coordinate columns."""
    ps = tuple(M.point_shape)
    k = int(np.prod(ps)) if ps else 1
    if spec == "se3" and ncols == 12:
        return Layout("rt", [f"r{i}{j}" if j < 3 else "txyz"[i + 1] for i in range(3)
                             for j in range(4)], range(12))
    if spec == "quaternions" and ncols == 4:
        return Layout("ambient", ["qx", "qy", "qz", "qw"], range(4))
    if ncols != k:
        return None
    return Layout("ambient", _coord_names("x", ps), range(k))


def _expected(spec, k):
    if spec == "se3":
        return "16 entries of the 4x4 matrix, 12 of [R | t], or tx ty tz qx qy qz qw"
    if spec == "so3":
        return "9 entries r00 ... r22, or qw qx qy qz"
    if spec == "quaternions":
        return "qx qy qz qw (any order)"
    return f"{k} coordinates"


# ------------------------------------------------------------------- headers
def layout_from_header(header, M, spec, where="the header"):
    """The time column's index, the coordinate columns, the :class:`Layout`
    named by `header`, the time unit (counts per second) and notes.

    A unit in brackets after a name is read: on the time column ``[s]``,
    ``[ms]``, ``[us]`` or ``[ns]`` (an unknown unit is an error naming the
    column; EuRoC's ``#timestamp`` beside ``p_RS_R_x`` ... is in ns); EuRoC's
    velocity and bias columns are ignored by name, with a note.

    Raises :class:`InputError` naming the columns when the header is unknown or
    contradictory (a repeated name, a missing or extra coordinate, no time).
    """
    raw = [h.strip() for h in header]
    parts = [split_unit(h) for h in header]
    names = [p[0] for p in parts]
    shown = ", ".join(raw)
    if any(not n for n in names):
        j = names.index("")
        raise InputError(f"{where}: column {j + 1} has no name; header: {shown}")
    seen = {}
    for j, n in enumerate(names):
        if n in seen:
            raise InputError(f"{where}: column {j + 1} ({raw[j]!r}) repeats column "
                             f"{seen[n] + 1}; header: {shown}")
        seen[n] = j
    times = [j for j, n in enumerate(names) if n in TIME_NAMES]
    if len(times) != 1:
        why = "no time column (t, time or timestamp)" if not times else \
            f"{len(times)} time columns ({', '.join(raw[j] for j in times)})"
        raise InputError(f"{where}: {why}; header: {shown}; pass --columns to name them")
    jt = times[0]
    ignored = [j for j, n in enumerate(names) if _IGNORED.match(n)]
    cols = [j for j in range(len(names)) if j != jt and j not in ignored]
    coord = [names[j] for j in cols]
    per_second, notes = _time_unit(parts[jt][1], raw[jt], jt, coord, where)
    if ignored:
        notes.append(f"columns ignored: {', '.join(raw[j] for j in ignored)}")
    ps = tuple(M.point_shape)
    k = int(np.prod(ps)) if ps else 1
    layout = _match(coord, M, spec, ps, k)
    if isinstance(layout, str):
        raise InputError(f"{where}: {layout}; header: {shown}; {spec} expects the time and "
                         f"{_expected(spec, k)} (or pass --columns)")
    layout.names = tuple(raw[j] for j in cols)
    layout.time_name = raw[jt]
    return jt, cols, layout, per_second, notes


def _time_unit(unit, raw, jt, coord, where):
    """Counts per second of the time column and a note when it is implied."""
    from ._text import time_unit

    if unit is not None and unit.strip():
        return time_unit(unit, f"{where}, column {jt + 1} ({raw!r})"), []
    if any(_EUROC.match(n) for n in coord):
        return 10 ** 9, [f"column {raw!r}: EuRoC stamps, read as nanoseconds"]
    return 1, []


def _unknown(names, known):
    bad = [n for n in names if n not in known]
    return f"unknown column{'s' if len(bad) > 1 else ''} {', '.join(map(repr, bad))}"


def _complete(slots, size, labels):
    """None if `slots` are 0..size-1 once each, else a message."""
    missing = sorted(set(range(size)) - set(slots))
    if missing:
        return f"missing column{'s' if len(missing) > 1 else ''} " + \
            ", ".join(labels[i] for i in missing)
    return None


def _match(coord, M, spec, ps, k):
    """A Layout for the coordinate names, or a message saying why not."""
    quat = {n: "xyzw".index(m.group(1)) for n in coord if (m := _QUAT.match(n))}
    trans = {n: "xyz".index(m.group(1)) for n in coord if (m := _TRANS.match(n))}
    rmat = {n: (int(m.group(1)), int(m.group(2))) for n in coord if (m := _RMAT.match(n))}
    bare = {n: _XYZW.index(n) for n in coord if n in ("x", "y", "z", "w")}
    qlab = ["qx", "qy", "qz", "qw"]
    if spec in ("quaternions", "so3") and (quat or (set(coord) == set("wxyz"))):
        q = quat if quat else bare
        if len(q) != len(coord):
            return _unknown(coord, q)
        msg = _complete(list(q.values()), 4, qlab)
        if msg:
            return msg
        kind = "ambient" if spec == "quaternions" else "quat"
        return Layout(kind, coord, [q[n] for n in coord])
    if spec == "se3" and quat:
        tr = dict(trans)
        if not tr:
            tr = {n: i for n, i in bare.items() if i < 3}
        known = {**quat, **tr}
        if len(known) != len(coord):
            return _unknown(coord, known)
        slots = [tr[n] if n in tr else 3 + quat[n] for n in coord]
        msg = _complete(slots, 7, ["tx", "ty", "tz"] + qlab)
        return msg or Layout("quat+t", coord, slots)
    if spec in ("so3", "se3") and rmat:
        idx = list(rmat.values())
        base = 0 if min(min(i) for i in idx) == 0 else 1
        rm = {n: (i - base, j - base) for n, (i, j) in rmat.items()}
        if any(not (0 <= i < 3 and 0 <= j < 3) for i, j in rm.values()):
            return "rotation entries must be r00 ... r22 (or r11 ... r33)"
        if spec == "so3":
            if len(rm) != len(coord):
                return _unknown(coord, rm)
            slots = [3 * i + j for i, j in (rm[n] for n in coord)]
            msg = _complete(slots, 9, [f"r{i}{j}" for i in range(3) for j in range(3)])
            return msg or Layout("ambient", coord, slots)
        tr = trans or {n: i for n, i in bare.items() if i < 3}
        known = {**rm, **tr}
        if len(known) != len(coord):
            return _unknown(coord, known)
        slots = [4 * rm[n][0] + rm[n][1] if n in rm else 4 * tr[n] + 3 for n in coord]
        labels = [f"r{i}{j}" if j < 3 else "txyz"[i + 1] for i in range(3) for j in range(4)]
        msg = _complete(slots, 12, labels)
        return msg or Layout("rt", coord, slots)
    # Coordinates by index: a common prefix and row-major indices.
    parsed = [_INDEX.match(n) for n in coord]
    if coord and all(parsed) and len({m.group(1) for m in parsed}) == 1 and \
            not (spec == "se3" and parsed[0].group(1) in ("t", "p")):
        digits = [m.group(2) for m in parsed]
        if all("_" in d for d in digits) or (len(ps) > 1 and all(len(d) == len(ps) for d in digits)):
            idx = [tuple(int(x) for x in (d.split("_") if "_" in d else d)) for d in digits]
            if any(len(i) != len(ps) or any(a >= b for a, b in zip(i, ps)) for i in idx):
                return f"indices of {', '.join(coord)} do not fit the point shape {ps}"
            slots = [int(np.ravel_multi_index(i, ps)) for i in idx]
        else:
            slots = [int(d) for d in digits]
            if max(slots) >= k:
                return f"index {max(slots)} is beyond the {k} coordinates"
        if len(slots) != k:
            return f"{len(slots)} coordinate columns, expected {k}"
        msg = _complete(slots, k, [f"{parsed[0].group(1)}{i}" for i in range(k)])
        return msg or Layout("ambient", coord, slots)
    if bare and len(ps) == 1 and ps[0] <= 3 and "w" not in bare and \
            spec.split(":")[0] in ("sphere", "euclidean"):
        if len(bare) != len(coord):
            return _unknown(coord, bare)
        slots = [bare[n] for n in coord]
        msg = _complete(slots, k, list(_XYZW[:k]))
        return msg or Layout("ambient", coord, slots)
    if spec.startswith("euclidean") and len(coord) == k:
        return Layout("ambient", coord, range(k))        # any names, in file order
    if len(coord) != k and not quat and not rmat:
        return f"{len(coord)} coordinate columns ({', '.join(coord)})"
    return _unknown(coord, {})
