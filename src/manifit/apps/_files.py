"""Safe writes for the applications: a unique temporary file beside the target,
``os.replace`` only onto a regular file or a new path, cleanup on every failure."""

from __future__ import annotations

import os
import stat
import tempfile

__all__ = []


def _kind(mode):
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def same_file(a, b):
    """Whether paths `a` and `b` name the same file (existing or not)."""
    a, b = os.fspath(a), os.fspath(b)
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def check_target(path, name="path", inputs=()):
    """The real path to write `path` to; raises ValueError for a non-regular
    file, a directory, or one of `inputs`."""
    path = os.fspath(path)
    if not path:
        raise ValueError(f"`{name}` must be a file name; got an empty string.")
    for src in inputs:
        if src is not None and same_file(path, src):
            raise ValueError(f"`{name}` must not be an input file; writing {path!r} would "
                             f"overwrite the input {os.fspath(src)!r}.")
    target = os.path.realpath(path)
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return target
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"`{name}` must be a regular file or a new path; {path!r} is "
                         f"{_kind(st.st_mode)}.")
    return target


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, write, *, binary=True, name="path", inputs=()):
    """Call ``write(f)`` on a temporary file beside `path`, then move it onto `path`.

    The temporary file is unique (:func:`tempfile.mkstemp`), flushed to disk
    before the move, and removed if anything fails (a full disk, an exception
    from `write`, an interrupt).  Returns the path written.
    """
    target = check_target(path, name, inputs)
    folder = os.path.dirname(target) or "."
    try:
        mode = os.stat(target).st_mode & 0o7777
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(target) + ".", suffix=".tmp",
                               dir=folder)
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"newline": ""})) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        check_target(target, name)          # still a regular file or absent
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return os.fspath(path)
