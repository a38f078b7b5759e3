"""Putting a set of complete files into an existing folder, all or nothing.

``upu3 reproduce`` and ``upu3 plot`` render every file into a staging folder, then move
them into the output folder (:func:`output_folder`, :func:`write_folder`). Into a folder
that does not exist yet, one rename does it. Into an existing one, :func:`install_all`
replaces the files one by one, so that a failure half way (a full device behind a link,
a file that cannot be replaced) puts back what it had already replaced: the folder is
left as it was.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from ..errors import Upu3Error
from ..userfiles import empty_name, input_named
from .output import (
    STDOUT,
    OutputError,
    SameFileError,
    cannot_write,
    install,
    make_folder_mode,
)


class InstallError(OutputError):
    """One destination of :func:`install_all` failed; ``destination`` is its path (as
    given), ``strerror`` the system's reason. Nothing else was left changed."""

    def __init__(self, destination: Path, error: OSError, action: str = "cannot write") -> None:
        reason = error.strerror or type(error).__name__
        super().__init__(f"{str(destination)!r}: {action} ({reason})", reason)
        self.destination = destination
        self.action = action


def _stat(path: Path) -> os.stat_result | None:
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None


def _backup(destination: Path, folder: Path, index: int) -> Path:
    """A copy of the regular file at ``destination`` (links followed) in ``folder``,
    with its mode: what is put back should a later step fail."""
    copy = folder / f"{index}.{destination.name}"
    shutil.copyfile(destination, copy)
    shutil.copymode(destination, copy)
    return copy


def _undo(destination: Path, backup: Path | None) -> None:
    """Put the backup of ``destination`` back, or remove the file made there."""
    if backup is None:
        target = Path(os.path.realpath(destination))  # a dangling link stays dangling
        with contextlib.suppress(FileNotFoundError):
            os.unlink(target)
    else:
        install(backup, destination)


def install_all(files: Sequence[tuple[Path, Path]], backups: Path) -> None:
    """Put each complete ``(staged, destination)`` file at its destination as
    :func:`~upu3.io.output.install` does (links followed, modes kept, devices and
    FIFOs written directly), all or nothing as far as the system allows.

    In order: every destination is looked at (a folder among them stops the run before
    anything is written) and every regular file there is copied into ``backups`` (an
    unreadable one stops the run too); then the special files (devices, FIFOs, links to
    them) are written, first, because what went into them cannot be taken back and
    they are the likeliest to fail (a full device, a closed reader), so that their
    failure leaves every regular file as it was; then the regular files are replaced.
    A failure or an interruption there puts every replaced file back (its bytes and
    mode) and removes every new one.

    Parameters
    ----------
    files : sequence of (Path, Path)
        The staged files and where each goes. Every staged file is gone afterwards, on
        success; on failure some may be left (the caller removes its staging folder).
    backups : Path
        An existing, empty folder on any file system, for the copies.

    Raises
    ------
    InstallError
        Naming the destination that failed and the reason.
    """
    plan = []
    for index, (staged, destination) in enumerate(files):
        try:
            existing = _stat(destination)
        except OSError as error:
            raise InstallError(destination, error) from None
        if existing is not None and stat.S_ISDIR(existing.st_mode):
            error = IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR))
            raise InstallError(destination, error)
        special = existing is not None and not stat.S_ISREG(existing.st_mode)
        backup = None
        if existing is not None and not special:
            try:
                backup = _backup(destination, backups, index)
            except OSError as error:
                raise InstallError(destination, error, "cannot keep a backup") from None
        plan.append((staged, destination, special, backup))
    for staged, destination, special, _ in plan:
        if special:
            try:
                install(staged, destination)
            except OSError as error:
                raise InstallError(destination, error) from None
    done: list[tuple[Path, Path | None]] = []
    try:
        for staged, destination, special, backup in plan:
            if not special:
                done.append((destination, backup))  # before: a half-written file is undone
                install(staged, destination)
    except BaseException as failure:
        for replaced, backup in reversed(done):
            with contextlib.suppress(OSError):
                _undo(replaced, backup)
        if isinstance(failure, OSError):
            raise InstallError(done[-1][0], failure) from None
        raise


def output_folder(out: str | os.PathLike[str], option: str = "--out") -> tuple[Path, str]:
    """The folder a command writes a set of files into, checked before any work: the
    folder's path (a link to a folder followed) and its name as the user gave it.

    Raises
    ------
    Upu3Error
        ``out`` is empty, ``-``, exists and is not a folder, or its parent folder does
        not exist (the message names ``option`` and ``out``).
    """
    shown = os.fspath(out)
    if empty_name(shown):  # Path("") would be the current folder
        raise Upu3Error(f"{option} {shown!r}: empty folder name")
    if shown == STDOUT:
        raise Upu3Error(
            f"{option} {shown!r}: a folder of files cannot be standard output "
            "(./- names a folder called -)"
        )
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise Upu3Error(f"{option} {shown!r}: exists and is not a folder")
    if folder.is_symlink():  # a link to a folder, or a dangling one: fill its target
        folder = Path(os.path.realpath(folder))
    parent = folder.absolute().parent
    if not parent.is_dir():
        raise Upu3Error(f"{option} {shown!r}: parent folder {str(parent)!r} does not exist")
    return folder, shown


def write_folder(
    folder: Path, shown: str, render: Callable[[Path], list[Path]], option: str = "--out"
) -> list[Path]:
    """Write a set of files into ``folder`` (from :func:`output_folder`), all or nothing.

    ``render(staging)`` writes every file into a staging folder beside ``folder`` and
    returns their paths; only a complete set is moved into ``folder``: by one rename when
    it is new, else by :func:`install_all` (a backup of each replaced file, put back
    should a later one fail). A failure or an interruption leaves ``folder`` as it was
    (and creates no folder). The folder and the files get the modes the umask gives.

    Returns
    -------
    list of Path
        The files written, named under ``shown`` (the folder as the user gave it).

    Raises
    ------
    OutputError
        Naming ``option``, the folder, and the file in it that failed.
    """
    parent = folder.absolute().parent
    staging: Path | None = None
    try:
        staging = Path(tempfile.mkdtemp(dir=parent, prefix=f".{folder.name}.staging."))
        make_folder_mode(staging)  # mkdtemp's 0700 would become the folder's mode
        written = render(staging)
        for path in written:  # a file the command read is never replaced
            where = input_named(folder / path.name)
            if where is not None:
                shown_file = str(Path(shown) / path.name)
                raise SameFileError(
                    f"{option} {shown!r}: {shown_file!r} is the same file as {where}"
                )
        if folder.exists():
            backups = staging / ".backups"
            backups.mkdir()
            install_all([(path, folder / path.name) for path in written], backups)
            shutil.rmtree(staging)
        else:
            os.rename(staging, folder)
    except SameFileError:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    except InstallError as error:
        shutil.rmtree(staging, ignore_errors=True)
        where = str(Path(shown) / error.destination.name)
        raise OutputError(
            f"{option} {shown!r}: {error.action} {where!r} ({error.strerror})", error.strerror
        ) from None
    except (OSError, OutputError) as error:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        raise cannot_write(shown, option, error) from None
    except BaseException:  # an interruption (Ctrl-C, SIGTERM, SIGHUP) too
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
        raise
    return [Path(shown) / path.name for path in written]
