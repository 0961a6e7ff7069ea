"""Input and output files of the commands: one overwrite policy, checked before any work.

Commands declare their files with :func:`add_input` and :func:`add_output`
(``--config`` is an input everywhere, see ``add_config``).  Right after the
command line is parsed, :func:`check_paths` checks every output, before any
computation:

- its folder exists and is writable (a probe file is created and removed);
- it is not a directory and not a special file (a device, a pipe): outputs
  are written to a temporary file and renamed (:mod:`wingctl.files`), which
  would replace, not write to, such a file;
- it is none of the command's input files (never, even with ``--force``),
  and no two outputs of the command are the same file;
- it does not exist, unless ``--force`` is given.

An output *directory* (:func:`add_output_dir`, ``export --c DIR``) follows the
same rules (:func:`wingctl.files.check_output_directory`): refused if it exists
and is not empty, unless ``--force``; never a file; its folder must exist.

Violations raise :class:`OutputPathError` (exit status 2, one line).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable, Iterator
from pathlib import Path

from ..errors import WingctlError
from ..files import check_output_directory, temporary_path

__all__ = [
    "FORCE_HELP",
    "OutputPathError",
    "add_force",
    "add_input",
    "add_output",
    "add_output_dir",
    "check_paths",
    "output_paths",
]

#: Help text of ``--force``, the same for every command.
FORCE_HELP = "overwrite output files that exist (an input file is never overwritten)"


class OutputPathError(WingctlError, ValueError):
    """An output path that cannot or must not be written."""


def _append_default(p: argparse.ArgumentParser, key: str, item) -> None:
    p.set_defaults(**{key: (*(p.get_default(key) or ()), item)})


def add_input(p: argparse.ArgumentParser, dest: str, flag: str) -> None:
    """Declare option ``flag`` (stored in ``dest``) as an input file of the command."""
    _append_default(p, "_inputs", (dest, flag))


def add_output(
    p: argparse.ArgumentParser,
    *flags: str,
    dest: str,
    metavar: str,
    help: str,
    required: bool = False,
    default: Callable[[], str | Path] | None = None,
) -> None:
    """Add an output-file option, checked by :func:`check_paths`.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    *flags : str
        The option strings (``"-o", "--output"``).
    dest, metavar, help, required
        As for ``add_argument``; the overwrite policy is appended to ``help``.
    default : callable, optional
        ``() -> path`` for an omitted option.  Its folder is created if
        missing (it is the command's own default location).
    """
    policy = "; refused if it exists, unless --force"
    p.add_argument(*flags, dest=dest, metavar=metavar, required=required, help=help + policy)
    _append_default(p, "_outputs", (dest, flags[-1], default))


def add_output_dir(
    p: argparse.ArgumentParser,
    *flags: str,
    dest: str,
    metavar: str,
    help: str,
    required: bool = False,
) -> None:
    """Add an output-directory option (a command that writes several files into it),
    checked by :func:`check_paths` (see the module notes)."""
    policy = "; refused if it exists and is not empty, unless --force"
    p.add_argument(*flags, dest=dest, metavar=metavar, required=required, help=help + policy)
    _append_default(p, "_output_dirs", (dest, flags[-1]))


def add_force(p: argparse.ArgumentParser) -> None:
    """``--force``: overwrite existing outputs (never inputs)."""
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def output_paths(args: argparse.Namespace) -> Iterator[Path]:
    """The output files of a parsed command (after :func:`check_paths`)."""
    for dest, _flag, _default in getattr(args, "_outputs", ()):
        value = getattr(args, dest, None)
        if value is not None:
            yield Path(value)


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def _probe(folder: Path, flag: str, path: Path) -> None:
    """Create and remove a file in ``folder``: the only sure test that we can write there."""
    probe = temporary_path(folder / f"{path.name}.probe")
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputPathError(
            f"{flag} {path}: cannot write in {folder}: {exc.strerror or exc}"
        ) from None


def check_paths(args: argparse.Namespace) -> None:
    """Check the outputs of a parsed command against the policy of this module.

    Fills omitted outputs that have a default (creating the default's folder).

    Raises
    ------
    OutputPathError
        The first violation, naming the option, the path and the rule.
    """
    inputs = [
        (Path(getattr(args, dest)), flag)
        for dest, flag in getattr(args, "_inputs", ())
        if getattr(args, dest, None) is not None
    ]
    seen: list[tuple[Path, str]] = []
    for dest, flag, default in getattr(args, "_outputs", ()):
        value = getattr(args, dest, None)
        if value is None and default is not None:
            value = str(default())
            Path(value).parent.mkdir(parents=True, exist_ok=True)
            setattr(args, dest, value)
        if value is None:
            continue
        if not str(value).strip():
            raise OutputPathError(f"{flag}: empty path")
        path = Path(value)
        if path.is_dir():
            raise OutputPathError(f"{flag} {path} is a directory; give a file name")
        if path.exists() and not path.is_file():
            raise OutputPathError(
                f"{flag} {path} is not a regular file (a device or a pipe); wingctl "
                "writes whole files and renames them into place"
            )
        for other, other_flag in inputs:
            if _same(path, other):
                raise OutputPathError(
                    f"{flag} {path} is the input file of {other_flag}; refusing to "
                    "overwrite an input (--force does not change this)"
                )
        for other, other_flag in seen:
            if _same(path, other):
                raise OutputPathError(f"{flag} {path} is also the output of {other_flag}")
        folder = Path(os.path.realpath(path)).parent
        if not folder.is_dir():
            what = "does not exist" if not folder.exists() else "is not a directory"
            raise OutputPathError(f"{flag} {path}: the folder {folder} {what}")
        if path.exists() and not getattr(args, "force", False):
            raise OutputPathError(f"{flag} {path} exists; use --force to overwrite it")
        _probe(folder, flag, path)
        seen.append((path, flag))
    for dest, flag in getattr(args, "_output_dirs", ()):
        value = getattr(args, dest, None)
        if value is None:
            continue
        try:
            check_output_directory(value, getattr(args, "force", False), flag)
        except OSError as exc:
            raise OutputPathError(str(exc)) from None
