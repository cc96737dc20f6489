"""The pose tables of the trajectory formats, read once for :mod:`.trajectory`
(the Python readers) and :mod:`.formats` (the command line), with one rule for
rounded rotations:

* a quaternion whose norm is within :data:`QUAT_TOL` (1e-3) of 1 is normalised,
  and the count is reported in one note (the TUM RGB-D ground truths write 4
  decimals, norms off by up to about 1e-4; EuRoC writes 6);
* a rotation matrix within `atol` (:data:`MATRIX_TOL`, 1e-4) of SO(3) is
  projected onto it (KITTI writes 6 significant digits), likewise with a note;
* beyond, an error that names the file, the line and the fix: correct the file,
  or ask for every rotation to be projected (``project=True``, ``--project``),
  which normalises any nonzero quaternion and projects any invertible matrix.

Norms are computed scaled by the largest entry, so ``(1e-300, 0, 0, 1e-300)``
and ``(1e300, 0, 0, 1e300)`` are measured right (and normalised to the same
rotation under `project`).
"""

from __future__ import annotations

import numpy as np

from ._errors import InputError
from ._text import number, numbers, read_source, seconds, time_unit

__all__ = ["QUAT_TOL", "MATRIX_TOL", "unit_quaternions", "rotation_matrices", "tum_table",
           "kitti_table", "euroc_table", "check_atol"]

#: Quaternions this close to unit norm (4- and 6-decimal files) are normalised with a note.
QUAT_TOL = 1e-3
#: Rotation matrices this close to SO(3) (``max |R^T R - I|``, ``|det R - 1|``) are projected.
MATRIX_TOL = 1e-4
#: Below this, a rotation is taken as exact (17-digit files) and gets no note.
_EXACT = 1e-12


def check_atol(atol, name="atol"):
    """`atol` as a float in [0, inf); TypeError / ValueError naming it."""
    if isinstance(atol, (bool, np.bool_)) or not isinstance(atol, (int, float, np.integer,
                                                                     np.floating)):
        raise TypeError(f"`{name}` must be a real number; got {type(atol).__name__}.")
    atol = float(atol)
    if not 0.0 <= atol < np.inf:
        raise ValueError(f"`{name}` must be a finite number >= 0; got {name} = {atol!r}.")
    return atol


def _lines(name, lines):
    return lambda i: f"{name!r} line {lines[i]}"


def unit_quaternions(q, where, project=False, fix="project=True"):
    """Unit quaternions of the rows of `q` (n, 4) and the notes for the user.

    Rows within :data:`QUAT_TOL` of unit norm are normalised (one note counts
    them); with `project` every nonzero row is.  Otherwise, and for a zero row,
    an :class:`InputError` names the row (``where(i)``) and `fix`.
    """
    q = np.asarray(q, dtype=float)
    scale = np.max(np.abs(q), axis=1) if len(q) else np.zeros(0)
    zero = ~(scale > 0)
    if zero.any():
        raise InputError(f"`path` must hold nonzero quaternions; {where(int(np.argmax(zero)))}"
                         " has qx = qy = qz = qw = 0.")
    u = q / scale[:, None]
    nu = np.sqrt(np.sum(u * u, axis=1))
    with np.errstate(over="ignore"):
        norm = scale * nu
    off = np.abs(norm - 1.0)
    if not project and np.any(off > QUAT_TOL):
        i = int(np.argmax(off > QUAT_TOL))
        raise InputError(f"`path` must hold unit quaternions (norm within {QUAT_TOL:g} of 1); "
                         f"{where(i)} has norm {norm[i]:.9g}: fix the file, or "
                         f"pass {fix} to normalise every nonzero quaternion.")
    notes = []
    moved = off > _EXACT
    if moved.any():
        notes.append(f"{int(moved.sum())} of {len(q)} quaternions normalised (largest |norm - 1| "
                     f"= {float(np.max(off)):.2g})")
    return u / nu[:, None], notes


def rotation_matrices(r, where, atol=MATRIX_TOL, project=False, fix="project=True"):
    """Rotation matrices nearest to `r` (n, 3, 3) and the notes for the user.

    Matrices within `atol` of SO(3) are projected onto it (polar factor, one
    note); with `project` every invertible one is.  Otherwise an
    :class:`InputError` names the file line and `fix`.
    """
    from ..manifolds import SO

    r = np.asarray(r, dtype=float)
    scale = np.max(np.abs(r).reshape(len(r), -1), axis=1) if len(r) else np.zeros(0)
    with np.errstate(all="ignore"):
        err = np.max(np.abs(np.swapaxes(r, 1, 2) @ r - np.eye(3)), axis=(1, 2), initial=0.0)
        err = np.maximum(err, np.abs(np.linalg.det(r) - 1.0))
        err = np.where(np.isfinite(err), err, np.inf)
    if project:
        sv = np.linalg.svd(r / np.where(scale > 0, scale, 1.0)[:, None, None], compute_uv=False)
        bad = ~(sv[:, -1] > 1e-8 * sv[:, 0]) if len(r) else np.zeros(0, bool)
        if bad.any():
            raise InputError(f"`path` must hold invertible 3 x 3 blocks R to project onto "
                             f"SO(3); {where(int(np.argmax(bad)))} has a singular R.")
    elif np.any(err > atol):
        i = int(np.argmax(err > atol))
        raise InputError(f"`path` must hold rotation matrices (to within atol = {atol:g}); "
                         f"{where(i)} has an R off by {err[i]:.3g}: fix the file, "
                         f"or pass {fix} to project every R onto the nearest rotation.")
    notes = []
    moved = err > _EXACT
    if moved.any():
        r = np.where(moved[:, None, None], SO(3).projection(r), r)
        notes.append(f"{int(moved.sum())} of {len(r)} rotation matrices off SO(3) by at most "
                     f"{float(np.max(err)):.2g} (rounded values); projected onto SO(3)")
    return r, notes


# ------------------------------------------------------------------- tables
def _numeric_lines(text, name, ncol, fmt):
    """Rows of `ncol` numbers of a whitespace-separated file (``#`` comments and
    blank lines skipped; commas also separate) and their line numbers."""
    rows, lines = [], []
    for lineno, line in enumerate(text.split("\n"), 1):
        cells = line.split("#", 1)[0].replace(",", " ").split()
        if not cells:
            continue
        if len(cells) != ncol:
            shown = line.strip() if len(line) <= 200 else line.strip()[:200] + "..."
            raise InputError(f"`path` must be a {fmt} file of {ncol} columns a line; {name!r} "
                             f"line {lineno} has {len(cells)}: {shown!r}.")
        rows.append(cells)
        lines.append(lineno)
    if not rows:
        raise InputError(f"`path` must be a {fmt} file with at least one pose; {name!r} has none.")
    flat = [c for r in rows for c in r]
    try:
        a = numbers(flat, lambda k: "").reshape(len(rows), ncol)
    except InputError as exc:
        k = next(k for k, c in enumerate(flat) if not _is_finite_number(c))
        i, j = divmod(k, ncol)
        kind = "finite numbers" if "finite" in str(exc) or "overflows" in str(exc) else "numbers"
        raise InputError(f"`path` must be a {fmt} file of {kind}; {name!r} line {lines[i]}, "
                         f"column {j + 1} holds {flat[k]!r}.") from None
    return a, np.array(lines)


def _is_finite_number(cell):
    try:
        number(cell, "")
    except InputError:
        return False
    return True


def tum_table(src, project=False, fix="project=True"):
    """``(name, t, q, p, lines, notes)`` of a TUM file: times, unit quaternions
    (x, y, z, w), translations, the file lines of the poses."""
    name, text = read_source(src)
    a, lines = _numeric_lines(text, name, 8, "TUM trajectory")
    q, notes = unit_quaternions(a[:, 4:], _lines(name, lines), project, fix)
    return name, a[:, 0], q, a[:, 1:4], lines, notes


def kitti_table(src, atol=MATRIX_TOL, project=False, fix="project=True"):
    """``(name, R, p, lines, notes)`` of a KITTI pose file."""
    atol = check_atol(atol)
    name, text = read_source(src)
    a, lines = _numeric_lines(text, name, 12, "KITTI pose")
    m = a.reshape(-1, 3, 4)
    r, notes = rotation_matrices(m[:, :, :3], _lines(name, lines), atol, project, fix)
    return name, r, np.array(m[:, :, 3]), lines, notes


# -------------------------------------------------------------------- EuRoC
def _euroc_columns(header, name):
    """Indices of the time, position (x, y, z) and quaternion (w, x, y, z)
    columns of an EuRoC header, the time unit's count per second, and notes."""
    import re

    from ._text import split_unit

    pos, quat, time, frame_p, frame_q, ignored = {}, {}, None, None, None, []
    per_second = 10 ** 9
    for j, raw in enumerate(header):
        base, unit = split_unit(raw)
        if base in ("timestamp", "time", "t") and time is None:
            time = j
            if unit is not None and unit.strip():
                per_second = time_unit(unit, f"{name!r}, column {j + 1} ({raw.strip()!r})")
            continue
        m = re.fullmatch(r"p_([a-z0-9]+_[a-z0-9]+)_([xyz])", base)
        if m and frame_p in (None, m.group(1)):
            frame_p = m.group(1)
            pos[m.group(2)] = j
            continue
        m = re.fullmatch(r"q_([a-z0-9]+)_([wxyz])", base)
        if m and frame_q in (None, m.group(1)):
            frame_q = m.group(1)
            quat[m.group(2)] = j
            if unit is not None and unit.strip() not in ("", "1"):
                raise InputError(f"`path` must have dimensionless quaternion columns; {name!r} "
                                 f"column {j + 1} ({raw.strip()!r}) has unit [{unit}].")
            continue
        if not re.fullmatch(r"(v_[a-z0-9]+_[a-z0-9]+|b_[wa]_[a-z0-9]+_[a-z0-9]+)_[xyz]", base):
            ignored.append(raw.strip())
    missing = [f"p_RS_R_{c}" for c in "xyz" if c not in pos] + \
        [f"q_RS_{c}" for c in "wxyz" if c not in quat] + (["#timestamp"] if time is None else [])
    if missing:
        raise InputError(f"`path` must be an EuRoC ground truth CSV (#timestamp, p_RS_R_x [m], "
                         f"..., q_RS_w [], ...); {name!r} lacks the column(s) "
                         f"{', '.join(missing)}; its header: {', '.join(h.strip() for h in header)}.")
    notes = [f"columns ignored: {', '.join(ignored)}"] if ignored else []
    return time, [pos[c] for c in "xyz"], [quat[c] for c in "wxyz"], per_second, notes


def euroc_table(src, project=False, fix="project=True"):
    """``(name, t, q, p, lines, notes)`` of an EuRoC ground truth CSV
    (``state_groundtruth_estimate0/data.csv``): stamps in ns (or the unit of
    the header), quaternions written w first returned (x, y, z, w); velocity
    and bias columns are ignored by name."""
    from ._text import _split

    name, text = read_source(src)
    header, rows, lines = _split(text, name)
    if header is None:
        raise InputError(f"`path` must be an EuRoC CSV with its header line (#timestamp, "
                         f"p_RS_R_x [m], ...); {name!r} has none.")
    jt, jp, jq, per_second, notes = _euroc_columns(header, name)
    if not rows:
        raise InputError(f"`path` must be an EuRoC CSV with at least one pose; {name!r} has none.")
    need = max(jt, *jp, *jq) + 1
    for r, ln in zip(rows, lines):
        if len(r) < need:
            raise InputError(f"`path` must have {len(header)} columns a row, as its header; "
                             f"{name!r} line {ln} has {len(r)}.")
    where = lambda i, j: f"{name!r} line {lines[i]}, column {j + 1}"   # noqa: E731
    cells = lambda j: [r[j] for r in rows]                              # noqa: E731
    t = seconds(cells(jt), per_second, lambda i: where(i, jt))
    p = np.column_stack([numbers(cells(j), lambda i, j=j: where(i, j)) for j in jp])
    qw = np.column_stack([numbers(cells(j), lambda i, j=j: where(i, j)) for j in jq])
    lines = np.array(lines)
    q, more = unit_quaternions(qw[:, [1, 2, 3, 0]], _lines(name, lines), project, fix)
    return name, t, q, p, lines, notes + more
