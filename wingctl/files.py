"""Writing output files whole or not at all: a temporary file beside the target, then a rename.

Every file wingctl writes (CSV results, TOML configurations, reports) goes
through :func:`atomic_write`: the data is written to :func:`temporary_path`
in the target's own folder (same file system, so the rename is atomic) and
renamed over the target only when complete.  An error or a Ctrl-C
(``KeyboardInterrupt``) on the way removes the temporary file, and an
existing file of that name is left untouched.  A process killed outright can
leave only the temporary file, whose name says which process wrote it (the
command line removes it, :mod:`wingctl.cli.isolate`).

>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> write_text(d / "a.txt", "whole")
>>> (d / "a.txt").read_text(), sorted(p.name for p in d.iterdir())
('whole', ['a.txt'])
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = [
    "atomic_write",
    "check_output_directory",
    "temporary_path",
    "write_bytes",
    "write_text",
]


def temporary_path(path: str | Path, pid: int | None = None) -> Path:
    """The temporary file for ``path`` of process ``pid`` (default this one).

    ``.NAME.wingctl-PID.tmp`` in the folder of ``path`` (symbolic links
    resolved, so the rename replaces the file the link points to).
    """
    target = Path(os.path.realpath(path))
    pid = os.getpid() if pid is None else pid
    return target.with_name(f".{target.name}.wingctl-{pid}.tmp")


@contextmanager
def atomic_write(path: str | Path) -> Iterator[Path]:
    """Context manager: a temporary path to write, renamed over ``path`` on success.

    Parameters
    ----------
    path : str or Path
        The file to create or replace.  Its folder must exist.

    Yields
    ------
    Path
        Where to write (:func:`temporary_path`); the block must create it.

    Raises
    ------
    FileNotFoundError
        If the block did not write the temporary file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "x.csv"
    >>> with atomic_write(out) as tmp:
    ...     _ = tmp.write_text("t\\n0\\n")
    >>> out.read_text()
    't\\n0\\n'
    """
    target = Path(os.path.realpath(path))
    tmp = temporary_path(target)
    tmp.unlink(missing_ok=True)  # left by a killed process that had this pid
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"{path}: nothing was written")
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_write(path) as tmp:
        tmp.write_bytes(data)


def check_output_directory(path: str | Path, force: bool = False, flag: str = "") -> Path:
    """Check a directory that a command fills with files (``wingctl export --c DIR``).

    The policy for files (:mod:`wingctl.cli.outputs`), for a directory: one
    that exists and is not empty is refused unless ``force`` (and then only the
    files written are replaced; others in it are kept); a path that exists and
    is not a directory is refused, even with ``force``; the parent must exist
    and be writable (only the directory itself is created).

    Parameters
    ----------
    path : str or Path
        The directory.
    force : bool
        Accept a non-empty directory.
    flag : str
        The option naming it, for the messages (``"--c"``).

    Returns
    -------
    Path

    Raises
    ------
    FileExistsError, FileNotFoundError, PermissionError
        The first rule broken, in one line naming the path.
    """
    what = f"{flag} {path}" if flag else f"{path}"
    if not str(path).strip():
        raise FileNotFoundError(f"{flag or 'directory'}: empty path")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise FileExistsError(f"{what} exists and is not a directory")
    if p.is_dir() and any(p.iterdir()) and not force:
        raise FileExistsError(f"{what} exists and is not empty; use --force to overwrite it")
    where = p if p.is_dir() else Path(os.path.realpath(p)).parent
    if not where.is_dir():
        raise FileNotFoundError(f"{what}: the folder {where} does not exist")
    if not os.access(where, os.W_OK | os.X_OK):
        raise PermissionError(f"{what}: cannot write in {where}")
    return p
