"""Writing output files without destroying what the user had.

One mechanism for every file upu3 writes (``export -o``, the tables and figures of
``reproduce``): :func:`open_output`. What it does depends on what sits at the path:

* a new path or a regular file: the text goes to a temporary file in the same folder,
  which is renamed onto the path only when complete (a failure leaves the old file);
  a new file gets ``0o666 & ~umask``, a replaced file keeps its mode;
* a regular file with other hard links: the complete text is copied into the file
  itself, so every link sees it;
* a symbolic link: followed; its target is written as above and the link stays;
* a character or block device, a FIFO, a socket: opened and written directly
  (nothing is renamed onto ``/dev/null``);
* ``"-"``: standard output.

Errors name the path the user gave, never the temporary file.
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from ..errors import Upu3Error
from ..userfiles import closed_stream, empty_name, input_named

STDOUT = "-"


class OutputError(Upu3Error):
    """An output cannot be written (no permission, full disk, closed standard output).

    ``strerror`` is the system's reason (``"No space left on device"``), when one.
    """

    def __init__(self, message: str, strerror: str | None = None) -> None:
        super().__init__(message)
        self.strerror = strerror


class SameFileError(OutputError):
    """An output path is one of the command's input files (a link to it, a hard link)."""


def refuse_input(path: str | os.PathLike[str], option: str | None) -> None:
    """Refuse to write ``path`` when it is a file the command read (inside
    :func:`~upu3.userfiles.recording_inputs`), naming both."""
    where = input_named(path)
    if where is not None:
        raise SameFileError(f"{_describe(path, option)} is the same file as {where}")


def umask() -> int:
    """The process's file-mode creation mask (e.g. ``0o022``)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _describe(path: str | os.PathLike[str], option: str | None) -> str:
    shown = repr(os.fspath(path))
    return f"{option} {shown}" if option else shown


def cannot_write(
    path: str | os.PathLike[str], option: str | None, error: OSError | OutputError
) -> OutputError:
    """The one-line error for ``error`` while writing ``path`` (as the user named it)."""
    reason = error.strerror or type(error).__name__
    return OutputError(f"{_describe(path, option)}: cannot write ({reason})", reason)


CLOSED_STDOUT = "cannot write to standard output (closed)"


class ClosedOutput(io.TextIOBase):
    """Stands in for ``sys.stdout`` when the process started with it closed (Python
    then sets ``sys.stdout = None``): every write raises :class:`OutputError`."""

    closed_at_start = True  # a path naming descriptor 1 is refused too (userfiles)

    def writable(self) -> bool:
        return False

    def write(self, text: Any) -> int:
        raise OutputError(CLOSED_STDOUT)

    @property
    def buffer(self) -> ClosedOutput:
        return self


class DiscardOutput(io.TextIOBase):
    """Stands in for ``sys.stderr`` when the process started with it closed: messages
    are dropped (``print(file=None)`` would put them into standard output)."""

    closed_at_start = True

    def writable(self) -> bool:
        return True

    def write(self, text: Any) -> int:
        return len(text)


def standard_output(binary: bool = False) -> IO[Any]:
    """``sys.stdout`` (or its byte buffer); :class:`OutputError` if it is closed."""
    stream = sys.stdout
    if stream is None or isinstance(stream, ClosedOutput) or stream.closed:
        raise OutputError(CLOSED_STDOUT)
    if binary:
        stream.flush()
        return stream.buffer
    return stream


_PIECE = 1 << 20  # characters


def write_stdout(text: str) -> None:
    """Write ``text`` to standard output and flush it.

    Raises
    ------
    OutputError
        Standard output is closed or cannot take the text (e.g. a full disk).
    BrokenPipeError
        Its reader went away (the command line exits quietly).
    """
    stream = standard_output()
    with stdout_errors():
        # In pieces: a single huge write that a closing pipe cuts short can end without
        # an error; the next piece then meets the broken pipe.
        for start in range(0, len(text), _PIECE):
            stream.write(text[start : start + _PIECE])
            stream.flush()
        stream.flush()


@contextlib.contextmanager
def stdout_errors() -> Iterator[None]:
    """Inside, a failed write to standard output raises :class:`OutputError` (one line,
    e.g. a full disk); a broken pipe stays :class:`BrokenPipeError` (its reader left)."""
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as error:
        raise cannot_write_stdout(error) from None


def cannot_write_stdout(error: OSError) -> OutputError:
    """The one-line error for ``error`` while writing standard output."""
    reason = error.strerror or type(error).__name__
    return OutputError(f"cannot write to standard output ({reason})", reason)


def _target(path: Path) -> Path:
    """``path`` with every symbolic link resolved (a dangling link gives its target)."""
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def _stat(path: str | os.PathLike[str]) -> os.stat_result | None:
    """What sits at ``path``, links followed; None for nothing (or a dangling link)."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None


def _chmod_like(fd: int, existing: os.stat_result | None) -> None:
    """Give a new temporary file the mode it would have had as a plain new file, or the
    mode (and, where allowed, the owner) of the regular file it replaces."""
    if existing is None:
        os.fchmod(fd, 0o666 & ~umask())
        return
    os.fchmod(fd, stat.S_IMODE(existing.st_mode))
    own = os.fstat(fd)
    if (own.st_uid, own.st_gid) != (existing.st_uid, existing.st_gid):
        with contextlib.suppress(OSError):
            os.fchown(fd, existing.st_uid, existing.st_gid)


_REFUSED = (errno.EACCES, errno.EPERM, errno.EROFS)  # a folder that takes no new name


def _copy_into(staged: Path, destination: Path) -> None:
    """The bytes of ``staged`` into the file at ``destination`` itself (truncated first,
    as the shell's ``>``), through the path as given: the kernel follows
    ``/dev/stdout``'s links, whose resolved names may be no paths."""
    with open(staged, "rb") as source, open(destination, "wb") as sink:
        shutil.copyfileobj(source, sink)


def _replace_from_afar(staged: Path, target: Path) -> None:
    """Rename a copy of ``staged`` onto ``target``, made beside it (``staged`` is on
    another file system). The copy has ``staged``'s mode."""
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    try:
        with os.fdopen(handle, "wb") as sink, open(staged, "rb") as source:
            os.fchmod(sink.fileno(), stat.S_IMODE(os.fstat(source.fileno()).st_mode))
            shutil.copyfileobj(source, sink)
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def in_place(existing: os.stat_result | None) -> bool:
    """Whether a file is written into itself rather than renamed onto: a special file
    (device, FIFO, socket) or a regular file with other hard links."""
    return existing is not None and (not stat.S_ISREG(existing.st_mode) or existing.st_nlink > 1)


def install(staged: Path, destination: Path) -> None:
    """Put the complete file ``staged`` at ``destination`` as :func:`open_output` would
    (rename onto a new path or a lone regular file, copy into a hard-linked file or a
    special file, follow a symbolic link); ``staged`` is gone afterwards.

    ``staged`` may be on another file system (it is then copied beside the target and
    renamed). When the target's folder takes no new name (no write permission) but the
    file itself is writable, the file is written in place, as the shell's ``>`` would.

    OSError propagates (the caller names the user's path).
    """
    existing = _stat(destination)
    if existing is not None and stat.S_ISDIR(existing.st_mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(destination))
    if not in_place(existing):
        fd = os.open(staged, os.O_RDONLY)
        try:
            _chmod_like(fd, existing)
        finally:
            os.close(fd)
        target = _target(destination)
        try:
            try:
                os.replace(staged, target)
            except OSError as error:
                if error.errno != errno.EXDEV:
                    raise
                _replace_from_afar(staged, target)
                os.unlink(staged)
            return
        except OSError as error:
            if existing is None or error.errno not in _REFUSED:
                raise
            # The folder refuses a new name; the file may still take new bytes.
    _copy_into(staged, destination)
    os.unlink(staged)


@contextlib.contextmanager
def open_output(
    path: str | os.PathLike[str], mode: str = "w", option: str | None = None
) -> Iterator[IO[Any]]:
    """A stream writing ``path`` safely (see the module's description); ``"-"`` is
    standard output.

    Parameters
    ----------
    path : str or path-like
        Where to write, as the user gave it.
    mode : {"w", "wb"}
        Text or bytes.
    option : str, optional
        The option that named ``path`` (e.g. ``"-o"``), for error messages.

    Raises
    ------
    OutputError
        The path cannot be written; the message names ``path`` and the reason. A
        failure or an interruption leaves a regular file as it was and no temporary
        file behind.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode {mode!r}: expected 'w' or 'wb'")
    binary = mode == "wb"
    encoding = None if binary else "utf-8"
    if os.fspath(path) == STDOUT:
        stream = standard_output(binary)
        try:
            yield stream
            stream.flush()
        except BrokenPipeError:
            raise
        except OSError as error:
            raise cannot_write_stdout(error) from None
        return
    user_path = path
    if empty_name(path):
        raise OutputError(f"{_describe(user_path, option)}: empty file name")
    closed = closed_stream(path)
    if closed is not None:  # its descriptor holds /dev/null: the text would be lost
        raise OutputError(f"{_describe(user_path, option)}: cannot write to {closed} (closed)")
    refuse_input(path, option)
    try:
        existing = _stat(path)
    except OSError as error:
        raise cannot_write(user_path, option, error) from None
    if existing is not None and stat.S_ISDIR(existing.st_mode):
        raise OutputError(f"{_describe(user_path, option)}: is a folder, expected a file name")
    if existing is not None and not stat.S_ISREG(existing.st_mode):
        # A device, a FIFO, a socket: write to it (a rename would replace it), through
        # the path as given: /dev/stdout's links may resolve to "pipe:[...]", no path.
        try:
            stream = open(path, mode, encoding=encoding)  # noqa: SIM115 - closed below
        except OSError as error:
            raise cannot_write(user_path, option, error) from None
        try:
            with stream:
                yield stream
        except OSError as error:
            raise cannot_write(user_path, option, error) from None
        return
    target = _target(Path(path))
    try:
        handle, temporary = _temporary_for(target, existing)
    except OSError as error:
        raise cannot_write(user_path, option, error) from None
    try:
        try:
            with os.fdopen(handle, mode, encoding=encoding) as stream:
                yield stream
            install(Path(temporary), target)
        except OSError as error:
            raise cannot_write(user_path, option, error) from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def _temporary_for(target: Path, existing: os.stat_result | None) -> tuple[int, str]:
    """A new temporary file beside ``target``; when its folder takes no new file but
    ``target`` is an existing, writable file, one in the system's temporary folder (the
    complete text is then copied into ``target`` itself, see :func:`install`)."""
    prefix = f".{target.name}."
    try:
        return tempfile.mkstemp(dir=target.parent, prefix=prefix, suffix=".tmp")
    except OSError as error:
        if existing is None or error.errno not in _REFUSED or not os.access(target, os.W_OK):
            raise
        return tempfile.mkstemp(prefix=prefix, suffix=".tmp")


def make_folder_mode(folder: Path) -> None:
    """Give a folder made by :func:`tempfile.mkdtemp` (0700) the mode of a folder made
    by ``mkdir``: ``0o777 & ~umask``."""
    os.chmod(folder, 0o777 & ~umask())
