"""Trajectory files as robotics writes them: TUM and KITTI.

* **TUM** (TUM RGB-D benchmark): one pose a line, ``t tx ty tz qx qy qz qw``
  separated by spaces, ``t`` in seconds, the unit quaternion scalar-last (as
  :meth:`scipy.spatial.transform.Rotation.from_quat`); lines starting with
  ``#`` are comments.
* **KITTI** (odometry benchmark poses): one pose a line, the 12 entries of the
  3 x 4 matrix ``[R | t]`` row by row, no times (they live in a separate
  ``times.txt``).

Reading gives a :class:`Trajectory` ``(t, rotation, translation)``, which fits
on ``SE3()`` as ``make_smoothing_spline(SE3(), traj.t, (traj.rotation,
traj.translation))``.  Writing is atomic: a temporary file in the target
directory, then :func:`os.replace`.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Trajectory", "read_tum", "write_tum", "read_kitti", "write_kitti"]


class Trajectory(NamedTuple):
    """Timed poses: ``t`` (n,) seconds or None, ``rotation`` a
    :class:`scipy.spatial.transform.Rotation` of n rotations, ``translation`` (n, 3).

    ``make_smoothing_spline(SE3(), traj.t, (traj.rotation, traj.translation))``
    fits it; :attr:`poses` gives the ``(n, 4, 4)`` homogeneous matrices.
    Returned by :func:`manifit.read_tum` and :func:`manifit.read_kitti`.

    Parameters
    ----------
    t : ndarray, shape (n,), or None
        Time stamps in seconds (None for KITTI files, which have none).
    rotation : scipy.spatial.transform.Rotation
        The n rotations.
    translation : ndarray, shape (n, 3)
        The n translations.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> import manifit
    >>> from manifit.manifolds import SE3
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> traj = manifit.Trajectory(t, Rotation.from_rotvec(np.outer(t, [0.0, 0.0, 1.0])),
    ...                           np.outer(t, [1.0, 0.0, 0.0]))
    >>> traj.poses.shape
    (5, 4, 4)
    >>> curve = manifit.make_smoothing_spline(SE3(), traj.t, (traj.rotation, traj.translation),
    ...                                       lam=1e-3)
    >>> curve(0.5).shape
    (4, 4)
    """

    t: np.ndarray | None
    rotation: object
    translation: np.ndarray

    @property
    def poses(self):
        """Homogeneous matrices ``[[R, t], [0, 1]]``, shape (n, 4, 4)."""
        from ..manifolds import SE3

        return SE3.from_rotation_translation(self.rotation, self.translation)


# ----------------------------------------------------------------- parsing
def _parse(path, ncol, fmt):
    """Numeric rows of a whitespace-separated text file (``#`` comments and blank
    lines skipped; commas also separate), with errors naming the file and line."""
    name = os.fspath(path)
    rows, lines = [], []
    with open(name, encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            text = line.split("#", 1)[0].replace(",", " ").split()
            if not text:
                continue
            if len(text) != ncol:
                raise ValueError(f"`path` must be a {fmt} file of {ncol} columns a line; "
                                 f"{name!r} line {lineno} has {len(text)}: {line.strip()!r}.")
            try:
                vals = [float(v) for v in text]
            except ValueError:
                raise ValueError(f"`path` must be a {fmt} file of numbers; {name!r} line "
                                 f"{lineno} is not: {line.strip()!r}.") from None
            rows.append(vals)
            lines.append(lineno)
    if not rows:
        raise ValueError(f"`path` must be a {fmt} file with at least one pose; {name!r} has none.")
    a = np.array(rows, dtype=float)
    lines = np.array(lines)
    bad = ~np.all(np.isfinite(a), axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"`path` must hold finite numbers; {name!r} line {lines[i]} holds "
                         "NaN or inf.")
    return a, lines, name


def read_tum(path: str | os.PathLike[str]) -> Trajectory:
    """Read a TUM trajectory file (``t tx ty tz qx qy qz qw`` a line).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Trajectory
        ``t`` (n,) as written, ``rotation`` from the quaternions (normalised),
        ``translation`` (n, 3).

    Raises
    ------
    ValueError
        If a line does not hold 8 finite numbers or a quaternion is zero (the
        message names the file and the line).

    See Also
    --------
    write_tum, read_kitti

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> path = os.path.join(tempfile.mkdtemp(), "traj.txt")
    >>> with open(path, "w") as f:
    ...     _ = f.write("# timestamp tx ty tz qx qy qz qw\\n"
    ...                 "1.0 0 0 0 0 0 0 1\\n"
    ...                 "1.5 1 0 0 0 0 0.7071068 0.7071068\\n")
    >>> traj = manifit.read_tum(path)
    >>> traj.t, traj.translation[1]
    (array([1. , 1.5]), array([1., 0., 0.]))
    >>> np.round(np.degrees(traj.rotation.magnitude()), 6)
    array([ 0., 90.])
    """
    from scipy.spatial.transform import Rotation

    a, lines, name = _parse(path, 8, "TUM trajectory")
    norm = np.linalg.norm(a[:, 4:], axis=1)
    bad = norm == 0
    if bad.any():
        raise ValueError(f"`path` must hold nonzero quaternions; {name!r} line "
                         f"{lines[int(np.argmax(bad))]} has qx = qy = qz = qw = 0.")
    return Trajectory(a[:, 0], Rotation.from_quat(a[:, 4:] / norm[:, None]), a[:, 1:4])


def read_kitti(path: str | os.PathLike[str], t: ArrayLike | None = None,
               atol: float = 1e-4) -> Trajectory:
    """Read a KITTI pose file (the 3 x 4 matrix ``[R | t]`` row by row a line).

    Parameters
    ----------
    path : str or os.PathLike
    t : array_like, shape (n,), optional
        The times of the poses (KITTI keeps them in a separate ``times.txt``:
        ``np.loadtxt("times.txt")``); ``None`` (default) leaves ``t`` as None.
    atol : float, optional
        How far from a rotation each ``R`` may be, ``max |R^T R - I|`` and
        ``|det R - 1|`` (the files are written with about 6 digits); the
        rotation returned is the nearest one.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        If a line does not hold 12 finite numbers, its ``R`` is not a rotation
        to within `atol` (the message names the file and the line), or `t`
        does not have one time per pose.

    See Also
    --------
    write_kitti, read_tum

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> path = os.path.join(tempfile.mkdtemp(), "00.txt")
    >>> with open(path, "w") as f:
    ...     _ = f.write("1 0 0 0 0 1 0 0 0 0 1 0\\n"
    ...                 "0 -1 0 2.5 1 0 0 0 0 0 1 0.1\\n")
    >>> traj = manifit.read_kitti(path)
    >>> traj.translation[1], round(float(np.degrees(traj.rotation[1].magnitude())), 9)
    (array([2.5, 0. , 0.1]), 90.0)
    """
    from scipy.spatial.transform import Rotation

    a, lines, name = _parse(path, 12, "KITTI pose")
    m = a.reshape(-1, 3, 4)
    r = m[:, :, :3]
    err = np.max(np.abs(np.swapaxes(r, 1, 2) @ r - np.eye(3)), axis=(1, 2))
    err = np.maximum(err, np.abs(np.linalg.det(r) - 1.0))
    bad = err > atol
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"`path` must hold rotation matrices (to within atol = {atol:g}); "
                         f"{name!r} line {lines[i]} has an R off by {err[i]:.3g}.")
    if t is not None:
        from .._validation import _as_float_array

        t = _as_float_array(t, "t")
        if t.shape != (len(a),):
            raise ValueError(f"`t` must have shape ({len(a)},), one time per pose of "
                             f"{name!r}; got t.shape = {t.shape}.")
    return Trajectory(t, Rotation.from_matrix(r), np.array(m[:, :, 3]))


# ----------------------------------------------------------------- writing
def _poses(rotation, translation, n=None):
    """(n, 3, 3) rotation matrices and (n, 3) translations from a Rotation,
    matrices, quaternions or (n, 4, 4) poses."""
    from scipy.spatial.transform import Rotation

    from .._validation import _as_float_array

    if isinstance(rotation, Rotation):
        if rotation.single:
            raise ValueError("`rotation` must hold one rotation per pose; got a single one.")
        r = np.asarray(rotation.as_matrix(), dtype=float)
    else:
        r = _as_float_array(rotation, "rotation")
        if r.ndim == 3 and r.shape[1:] == (4, 4):
            if translation is not None:
                raise ValueError("`translation` must be None when `rotation` holds (n, 4, 4) "
                                 "poses.")
            return r[:, :3, :3], r[:, :3, 3]
        if r.ndim == 2 and r.shape[1] == 4:
            r = Rotation.from_quat(r).as_matrix()
        elif not (r.ndim == 3 and r.shape[1:] == (3, 3)):
            raise ValueError("`rotation` must be a Rotation, (n, 3, 3) matrices, (n, 4) "
                             f"quaternions or (n, 4, 4) poses; got rotation.shape = {r.shape}.")
    if translation is None:
        raise ValueError("`translation` must be given (n, 3) unless `rotation` holds "
                         "(n, 4, 4) poses.")
    p = _as_float_array(translation, "translation")
    if p.shape != (len(r), 3):
        raise ValueError(f"`translation` must have shape ({len(r)}, 3) to match `rotation`; "
                         f"got translation.shape = {p.shape}.")
    for a, what in ((r, "rotation"), (p, "translation")):
        bad = ~np.isfinite(a.reshape(len(a), -1)).all(axis=1)
        if bad.any():
            raise ValueError(f"`{what}` must be finite; {what}[{int(np.argmax(bad))}] is not.")
    return r, p


def _write_atomic(path, table, header):
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".",
                               suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            if header:
                f.write("".join(f"# {line}\n" for line in header.splitlines()))
            np.savetxt(f, table, fmt="%.17g", delimiter=" ")
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_tum(path: str | os.PathLike[str], t: ArrayLike, rotation: Any,
              translation: ArrayLike | None = None, *,
              header: str = "timestamp tx ty tz qx qy qz qw") -> None:
    """Write a TUM trajectory file (``t tx ty tz qx qy qz qw`` a line).

    Parameters
    ----------
    path : str or os.PathLike
        The file, replaced atomically.
    t : array_like, shape (n,)
        Times in seconds, or ``datetime64`` (written as seconds since the Unix
        epoch, as TUM files do).
    rotation : Rotation or array_like
        n rotations: a ``Rotation``, ``(n, 3, 3)`` matrices, ``(n, 4)``
        quaternions (scalar-last), or ``(n, 4, 4)`` poses (then no
        `translation`).
    translation : array_like, shape (n, 3), optional
    header : str, optional
        Comment written first (each line prefixed by ``#``); ``""`` for none.

    Returns
    -------
    None
        The file `path` is written (replaced if it exists).

    Notes
    -----
    Numbers are written with 17 significant digits, so that :func:`read_tum`
    gives back exactly the same times and translations (and the rotations to
    rounding).  The quaternions are SciPy's, with ``qw >= 0``.

    See Also
    --------
    read_tum

    Examples
    --------
    Write the fitted curve of a trajectory at 100 Hz:

    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> from manifit.manifolds import SE3
    >>> t = np.arange(5.0)
    >>> r = Rotation.from_rotvec(np.outer(0.2 * t, [0, 0, 1]))
    >>> curve = manifit.make_interp_spline(SE3(), t, (r, np.outer(t, [1, 0, 0])))
    >>> s = np.arange(0, 4.005, 0.01)
    >>> path = os.path.join(tempfile.mkdtemp(), "fit.txt")
    >>> manifit.write_tum(path, s, curve(s))
    >>> traj = manifit.read_tum(path)
    >>> bool(np.allclose(traj.poses, curve(s)))
    True
    """
    from .._validation import _as_float_array

    if not isinstance(t, (str, bytes)) and np.asarray(t).dtype.kind == "M":
        t = (np.asarray(t) - np.datetime64(0, "s")) / np.timedelta64(1, "s")
    t = _as_float_array(t, "t")
    r, p = _poses(rotation, translation)
    if t.shape != (len(r),):
        raise ValueError(f"`t` must have shape ({len(r)},), one time per pose; got "
                         f"t.shape = {t.shape}.")
    bad = ~np.isfinite(t)
    if bad.any():
        raise ValueError(f"`t` must be finite; t[{int(np.argmax(bad))}] = {t[bad][0]}.")
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(r).as_quat(canonical=True)
    _write_atomic(path, np.column_stack([t, p, q]), header)


def write_kitti(path: str | os.PathLike[str], rotation: Any, translation: ArrayLike | None = None,
                *, header: str = "") -> None:
    """Write a KITTI pose file (``[R | t]`` row by row, 12 numbers a line).

    Parameters
    ----------
    path : str or os.PathLike
        The file, replaced atomically.
    rotation : Rotation or array_like
        n rotations: a ``Rotation``, ``(n, 3, 3)`` matrices, ``(n, 4)``
        quaternions (scalar-last), or ``(n, 4, 4)`` poses (then no
        `translation`).
    translation : array_like, shape (n, 3), optional
    header : str, optional
        Comment written first (``#`` lines; the KITTI tools do not expect one,
        so the default is none).

    Returns
    -------
    None
        The file `path` is written (replaced if it exists).

    Notes
    -----
    Numbers are written with 17 significant digits: :func:`read_kitti` gives
    back exactly the same matrices (as a ``Rotation``, to rounding).  The times
    are not part of the format: save them apart
    (``np.savetxt("times.txt", t)``).

    See Also
    --------
    read_kitti

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np, manifit
    >>> from scipy.spatial.transform import Rotation
    >>> r = Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.3]])
    >>> path = os.path.join(tempfile.mkdtemp(), "poses.txt")
    >>> manifit.write_kitti(path, r, [[0, 0, 0], [1, 2, 3]])
    >>> traj = manifit.read_kitti(path)
    >>> bool(np.allclose(traj.rotation.as_matrix(), r.as_matrix())), traj.translation[1]
    (True, array([1., 2., 3.]))
    """
    r, p = _poses(rotation, translation)
    table = np.concatenate([r, p[:, :, None]], axis=2).reshape(len(r), 12)
    _write_atomic(path, table, header)
