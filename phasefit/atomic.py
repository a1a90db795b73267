"""Files written whole or not at all: staged beside their place, fsynced, renamed over it.

A file is written into a temporary sibling (``.<name>.tmp-<random><suffix>``), flushed to
disk (``fsync``) and renamed over its place in one atomic ``os.replace``, so a reader finds
the previous file or the complete new one, never a truncated one; a failed write (a full
disk, a file-size limit, an interrupt) removes the stage and leaves the previous file as it
was. A symbolic link (dangling or not) is never written through: it is refused, and the
final rename would replace the link itself, not its target.

These are the primitives of every single file phasefit writes: the library's writers
(:func:`phasefit.mesh.write_mesh`, the table writers) use :func:`replaced_file` directly, and
:class:`phasefit.report.OutputFile` adds the command's checks and a lock around the same
stage and commit.
"""

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .errors import PhasefitError

__all__ = ["check_file_place", "stage_beside", "commit_stage", "replaced_file",
           "write_file_atomically"]


def check_file_place(path, overwrite=False, what="file"):
    """Refuse a place a file may not be written to; creates nothing.

    Parameters
    ----------
    path : str or Path
        The file to be written.
    overwrite : bool
        Whether an existing regular file may be replaced.
    what : str
        What the file is called in messages.

    Returns
    -------
    Path

    Raises
    ------
    PhasefitError
        ``path`` is a symbolic link (dangling or not), a folder or another non-regular
        file, exists without ``overwrite``, or its folder does not exist.
    """
    path = Path(path)
    if str(path) == "":
        raise PhasefitError(f"expected a {what} name, got an empty string")
    if path.is_symlink():
        raise PhasefitError(f"{what} {path} is a symbolic link (to {os.readlink(path)}); "
                            f"phasefit writes only a real file, never through a link")
    if path.is_dir():
        raise PhasefitError(f"{path} is a folder, not a {what}")
    if path.exists():
        if not path.is_file():
            raise PhasefitError(f"{path} exists and is not a regular file")
        if not overwrite:
            raise PhasefitError(f"{path} already exists; pass --force to overwrite")
    parent = path.absolute().parent
    if not parent.is_dir():
        raise PhasefitError(f"cannot write {path}: folder {parent} does not exist")
    return path


def stage_beside(path):
    """A new empty file beside ``path`` (same folder, hence same file system) to write into.

    It is ``mkstemp``'s (owner read-write) while it is written; :func:`commit_stage` gives it
    the permissions of a file created by ``open`` (0666 less the umask) before it becomes the
    output (set earlier, a umask without the owner's write bit would make the stage
    unwritable).
    """
    path = Path(path)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.tmp-", suffix=path.suffix,
                                dir=path.absolute().parent)
    os.close(fd)
    return Path(name)


def commit_stage(stage, path):
    """Flush the complete ``stage`` to disk and rename it over ``path`` (atomically).

    The data reaches the disk before the name points at it (``fsync`` of the file), and the
    rename itself after (``fsync`` of the folder, where the system allows it).
    """
    umask = os.umask(0)
    os.umask(umask)
    with open(stage, "rb+") as fh:
        os.fchmod(fh.fileno(), 0o666 & ~umask)
        os.fsync(fh.fileno())
    os.replace(stage, path)
    try:
        fd = os.open(Path(path).absolute().parent, os.O_RDONLY)
    except OSError:              # a folder that cannot be opened (e.g. on Windows): skip
        return
    try:
        os.fsync(fd)
    except OSError:
        pass                     # some file systems cannot fsync a folder; the rename stands
    finally:
        os.close(fd)


@contextmanager
def replaced_file(path, overwrite=False, what="file"):
    """Context manager: a stage path to write ``path``'s new content into, renamed over
    ``path`` on success and removed on any error or interrupt.

    ``with replaced_file("x.stl", overwrite=True) as stage: write(stage)``. The checks of
    :func:`check_file_place` run first. An ``OSError`` while writing or committing becomes a
    one-line :class:`PhasefitError` saying that the previous file was left as it was.
    """
    path = check_file_place(path, overwrite, what)
    stage = None
    try:
        stage = stage_beside(path)
        yield stage
        commit_stage(stage, path)
        stage = None
    except OSError as exc:
        kept = "; the previous file was left as it was" if path.exists() else ""
        raise PhasefitError(f"cannot write {path}: {exc.strerror or exc}{kept}") from None
    finally:
        if stage is not None:
            stage.unlink(missing_ok=True)


def write_file_atomically(path, data, overwrite=False, what="file"):
    """Write ``data`` (str as UTF-8, or bytes) to ``path`` whole or not at all.

    See :func:`replaced_file`; returns ``path`` as a Path.
    """
    with replaced_file(path, overwrite, what) as stage:
        if isinstance(data, str):
            data = data.encode("utf-8")
        stage.write_bytes(data)
    return Path(path)
