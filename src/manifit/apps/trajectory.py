"""Trajectory files as robotics writes them: TUM, KITTI and EuRoC.

* **TUM** (TUM RGB-D benchmark): one pose a line, ``t tx ty tz qx qy qz qw``
  separated by spaces, ``t`` in seconds, the unit quaternion scalar-last (as
  :meth:`scipy.spatial.transform.Rotation.from_quat`); lines starting with
  ``#`` are comments.
* **KITTI** (odometry benchmark poses): one pose a line, the 12 entries of the
  3 x 4 matrix ``[R | t]`` row by row, no times (they live in a separate
  ``times.txt``).
* **EuRoC** (EuRoC MAV ground truth, ``state_groundtruth_estimate0/data.csv``):
  a CSV with a header, ``#timestamp`` in nanoseconds, ``p_RS_R_x [m]`` ...,
  ``q_RS_w []`` ... (the quaternion scalar-first), then velocity and bias
  columns (ignored).

Quaternions within 1e-3 of unit norm and rotation matrices within 1e-4 of
SO(3) (rounded values) are normalised, counted in :attr:`Trajectory.notes`;
``project=True`` normalises any; beyond, the error names the file and line.

Reading gives a :class:`Trajectory` ``(t, rotation, translation)``, which fits
on ``SE3()`` as ``make_smoothing_spline(SE3(), traj.t, (traj.rotation,
traj.translation))``.  Writing is atomic: a temporary file in the target
directory, then :func:`os.replace`.
"""

from __future__ import annotations

import os
import tempfile
from typing import IO, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Trajectory", "read_tum", "write_tum", "read_kitti", "write_kitti", "read_euroc"]


class _Fields(NamedTuple):
    t: np.ndarray | None
    rotation: Any
    translation: np.ndarray


class Trajectory(_Fields):
    """Timed poses, as the trajectory readers return them.

    ``t`` (n,) seconds or None, ``rotation`` a
    :class:`scipy.spatial.transform.Rotation` of n rotations, ``translation`` (n, 3).
    ``make_smoothing_spline(SE3(), traj.t, (traj.rotation, traj.translation))``
    fits it; :attr:`poses` gives the ``(n, 4, 4)`` homogeneous matrices.
    Returned by :func:`manifit.read_tum`, :func:`manifit.read_kitti` and
    :func:`manifit.read_euroc`, whose :attr:`notes` say what was done to the
    file's values (rounded quaternions normalised, columns ignored).

    Parameters
    ----------
    t : ndarray, shape (n,), or None
        Time stamps in seconds (None for KITTI files, which have none).
    rotation : scipy.spatial.transform.Rotation
        The n rotations.
    translation : ndarray, shape (n, 3)
        The n translations.

    Attributes
    ----------
    notes : tuple of str
        One line for each change made while reading (empty when none was made).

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

    notes: tuple = ()

    @property
    def poses(self):
        """Homogeneous matrices ``[[R, t], [0, 1]]``, shape (n, 4, 4)."""
        from ..manifolds import SE3

        return SE3.from_rotation_translation(self.rotation, self.translation)


def _trajectory(t, rotation, translation, notes):
    traj = Trajectory(t, rotation, translation)
    traj.notes = tuple(notes)
    return traj


_SOURCE = """path : str, os.PathLike or file object
        The file, or an open file (text or binary) read from its position."""


def _check_project(project):
    if not isinstance(project, (bool, np.bool_)):
        raise TypeError(f"`project` must be a bool; got {type(project).__name__}.")
    return bool(project)


def read_tum(path: str | os.PathLike[str] | IO[Any], *, project: bool = False) -> Trajectory:
    """Read a TUM trajectory file (``t tx ty tz qx qy qz qw`` a line).

    Parameters
    ----------
    path : str, os.PathLike or file object
        The file, or an open file (text or binary) read from its position.
        UTF-8 (a byte-order mark is dropped), or UTF-16/32 with a byte-order mark.
    project : bool, optional
        Normalise every nonzero quaternion.  By default a quaternion must have
        a norm within 1e-3 of 1 (the TUM RGB-D ground truths write 4 decimals:
        norms off by up to about 1e-4), and is then normalised.

    Returns
    -------
    Trajectory
        ``t`` (n,) as written, ``rotation`` from the unit quaternions,
        ``translation`` (n, 3); ``notes`` counts the quaternions normalised.

    Raises
    ------
    ValueError
        If a line does not hold 8 finite numbers, a quaternion is zero or (without
        `project`) off unit norm by more than 1e-3, or the file is not text (the
        message names the file and the line).
    TypeError
        If `path` is neither a file name nor a file object.

    See Also
    --------
    write_tum, read_kitti, read_euroc

    Examples
    --------
    >>> import io
    >>> import numpy as np, manifit
    >>> text = ("# timestamp tx ty tz qx qy qz qw\\n"
    ...         "1305031098.6659 0 0 0 0 0 0 1\\n"
    ...         "1305031098.7159 1 0 0 0 0 0.7071 0.7071\\n")
    >>> traj = manifit.read_tum(io.StringIO(text))
    >>> traj.t[1], traj.translation[1]
    (np.float64(1305031098.7159), array([1., 0., 0.]))
    >>> np.round(np.degrees(traj.rotation.magnitude()), 6)
    array([ 0., 90.])
    >>> traj.notes
    ('1 of 2 quaternions normalised (largest |norm - 1| = 9.6e-06)',)
    """
    from scipy.spatial.transform import Rotation

    from ._poses import tum_table

    _, t, q, p, _, notes = tum_table(path, _check_project(project))
    return _trajectory(t, Rotation.from_quat(q), p, notes)


def read_euroc(path: str | os.PathLike[str] | IO[Any], *, project: bool = False) -> Trajectory:
    """Read an EuRoC ground truth CSV (``state_groundtruth_estimate0/data.csv``).

    The header names the columns: ``#timestamp`` (nanoseconds; a unit in
    brackets, ``[ns]``, ``[us]``, ``[ms]`` or ``[s]``, is honoured), ``p_RS_R_x
    [m]``, ``p_RS_R_y [m]``, ``p_RS_R_z [m]``, ``q_RS_w []``, ``q_RS_x []``, ``q_RS_y
    []``, ``q_RS_z []`` (the quaternion scalar-first), in any order; the velocity
    ``v_RS_R_*`` and bias ``b_w_RS_S_*``, ``b_a_RS_S_*`` columns are ignored, and
    so are other columns (named in :attr:`Trajectory.notes`).

    Parameters
    ----------
    path : str, os.PathLike or file object
        The file, or an open file (text or binary) read from its position.
    project : bool, optional
        Normalise every nonzero quaternion (by default a norm must be within
        1e-3 of 1; the files write 6 decimals).

    Returns
    -------
    Trajectory
        ``t`` in seconds (the integer nanoseconds divided exactly, then rounded
        once to a float: about 2.4e-7 s resolution at 1.4e9 s), ``rotation``,
        ``translation`` (n, 3) in metres.

    Raises
    ------
    ValueError
        If a pose column is missing, a time unit is unknown, a cell is not a
        finite number or a quaternion is zero or off unit norm (the message
        names the file, the line and the column).

    See Also
    --------
    read_tum, read_kitti

    Examples
    --------
    >>> import io
    >>> import numpy as np, manifit
    >>> text = ("#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],"
    ...         "q_RS_y [],q_RS_z [],v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1]\\n"
    ...         "1403636579758555392,4.688319,-1.786938,0.783338,1,0,0,0,0.1,0,0\\n"
    ...         "1403636579763555584,4.688482,-1.786858,0.787410,0.707107,0,0,0.707107,0.1,0,0\\n")
    >>> traj = manifit.read_euroc(io.StringIO(text))
    >>> traj.t
    array([1.40363658e+09, 1.40363658e+09])
    >>> round(float(traj.t[1] - traj.t[0]), 6)
    0.005
    >>> np.round(np.degrees(traj.rotation.magnitude()), 4)
    array([ 0., 90.])
    """
    from scipy.spatial.transform import Rotation

    from ._poses import euroc_table

    _, t, q, p, _, notes = euroc_table(path, _check_project(project))
    return _trajectory(t, Rotation.from_quat(q), p, notes)


def read_kitti(path: str | os.PathLike[str] | IO[Any], t: ArrayLike | None = None,
               atol: float = 1e-4, *, project: bool = False) -> Trajectory:
    """Read a KITTI pose file (the 3 x 4 matrix ``[R | t]`` row by row a line).

    Parameters
    ----------
    path : str, os.PathLike or file object
        The file, or an open file (text or binary) read from its position.
    t : array_like, shape (n,), optional
        The times of the poses (KITTI keeps them in a separate ``times.txt``:
        ``np.loadtxt("times.txt")``); ``None`` (default) leaves ``t`` as None.
    atol : float, optional
        How far from a rotation each ``R`` may be, ``max |R^T R - I|`` and
        ``|det R - 1|`` (the files are written with about 6 digits); the
        rotation returned is the nearest one.
    project : bool, optional
        Project every invertible ``R`` onto the nearest rotation, however far.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        If a line does not hold 12 finite numbers, its ``R`` is not a rotation
        to within `atol` (the message names the file and the line), `t`
        does not have one time per pose, or `atol` is NaN or negative.
    TypeError
        If `atol` is not a real number.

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

    from ._poses import kitti_table

    name, r, p, _, notes = kitti_table(path, atol, _check_project(project))
    if t is not None:
        from .._validation import _as_float_array

        t = _as_float_array(t, "t")
        if t.shape != (len(r),):
            raise ValueError(f"`t` must have shape ({len(r)},), one time per pose of "
                             f"{name!r}; got t.shape = {t.shape}.")
    return _trajectory(t, Rotation.from_matrix(r), p, notes)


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
