"""The user's paths: one place for the errors a path can give, in and out.

An input may be a regular file or a stream: a FIFO (``<(upu3 solve ...)``), a character
device (``/dev/null``, a terminal) or a name of a standard stream (``/dev/stdin``,
``/dev/fd/0``). A folder, a socket or a block device is refused.
"""

from __future__ import annotations

import contextlib
import contextvars
import csv
import difflib
import io
import math
import os
import re
import stat
import sys
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

from .errors import IgnoredColumnsWarning, Upu3Error, show

# /dev/stdin, /dev/fd/0, /proc/self/fd/0 and the like: a descriptor by name.
_STANDARD_NAMES = {"/dev/stdin": 0, "/dev/stdout": 1, "/dev/stderr": 2}
_FD_NAME = re.compile(r"^/(?:dev/fd|proc/self/fd|proc/thread-self/fd)/(\d+)$")
_STREAM_NAMES = ("standard input", "standard output", "standard error")


def empty_name(value: str | os.PathLike[str]) -> bool:
    """True for a path that names nothing: ``""`` or only blanks (the shell's ``''``)."""
    return not os.fspath(value).strip()


def descriptor_named(path: str | os.PathLike[str]) -> int | None:
    """The descriptor a path names, following its symbolic links until one is a name
    like ``/dev/stdout``, ``/dev/fd/1`` or ``/proc/self/fd/1``; None for any other path."""
    current = os.path.abspath(os.fspath(path))
    for _ in range(40):  # the kernel's own limit on a chain of links
        if current in _STANDARD_NAMES:
            return _STANDARD_NAMES[current]
        match = _FD_NAME.match(current)
        if match:
            return int(match.group(1))
        try:
            link = os.readlink(current)
        except OSError:  # not a link (or not there): a plain path
            return None
        current = os.path.normpath(os.path.join(os.path.dirname(current), link))
    return None


def closed_stream(path: str | os.PathLike[str]) -> str | None:
    """``"standard output"`` (input, error) when ``path`` names a standard stream that
    the process started with closed (the command line then holds its descriptor with
    ``/dev/null``, so the path would silently read or write nothing); else None."""
    fd = descriptor_named(path)
    if fd is None or fd > 2:
        return None
    stream = (sys.stdin, sys.stdout, sys.stderr)[fd]
    # The command line's stand-ins for a closed stdout / stderr (io.output) say so.
    if stream is None or getattr(stream, "closed_at_start", False):
        return _STREAM_NAMES[fd]
    return None


# The regular files read while a command runs (inside :func:`recording_inputs`): their
# (device, inode) and how they were named, so that no output replaces one of them.
_INPUTS: contextvars.ContextVar[list[tuple[int, int, str]] | None] = contextvars.ContextVar(
    "upu3_inputs", default=None
)


@contextlib.contextmanager
def recording_inputs() -> Iterator[None]:
    """Inside, every regular file an input opens is noted (:func:`input_named`): the
    command line runs each command in one, so that an output path onto any file it read
    (one named inside another too: a trajectory's table, a sweep's model) is refused."""
    token = _INPUTS.set([])
    try:
        yield
    finally:
        _INPUTS.reset(token)


def note_input(status: os.stat_result, where: str) -> None:
    """Note a regular input file (its ``os.stat``) named ``where`` (``--config 'a.toml'``)
    when inputs are recorded."""
    noted = _INPUTS.get()
    if noted is not None and stat.S_ISREG(status.st_mode):
        noted.append((status.st_dev, status.st_ino, where))


def file_identity(path: str | os.PathLike[str]) -> tuple[int, int] | None:
    """``(device, inode)`` of the regular file at ``path`` (links followed; ``"-"`` is
    standard input), as :func:`os.path.samefile` compares them; None for anything else
    (nothing there, a stream, a device)."""
    try:
        if os.fspath(path) == "-":
            status = os.fstat(sys.stdin.fileno())
        else:
            status = os.stat(path)
    except (OSError, ValueError, AttributeError):  # no stdin (or a stand-in) is no file
        return None
    return (status.st_dev, status.st_ino) if stat.S_ISREG(status.st_mode) else None


def input_named(path: str | os.PathLike[str]) -> str | None:
    """How the input file that ``path`` is was named (``--config 'a.toml'``), when inputs
    are recorded and one was read from the same file (a link or a hard link too)."""
    noted = _INPUTS.get()
    if not noted:
        return None
    identity = file_identity(path)
    for device, inode, where in noted:
        if identity == (device, inode):
            return where
    return None


def _open_input(
    path: Path, where: str, kind: str, error: type[Upu3Error]
) -> tuple[IO[bytes], bool]:
    """``path`` opened for reading bytes, and whether it is a regular file (a FIFO or a
    character device is a stream, of no size known in advance)."""
    closed = closed_stream(path)
    if closed == "standard input":
        raise error(f"{where}: standard input is closed")
    try:
        status = path.stat()
        if stat.S_ISDIR(status.st_mode):
            raise error(f"{where}: is a directory, not a {kind} file")
        if not (
            stat.S_ISREG(status.st_mode)
            or stat.S_ISFIFO(status.st_mode)
            or stat.S_ISCHR(status.st_mode)
        ):
            what = "a socket" if stat.S_ISSOCK(status.st_mode) else "a block device"
            raise error(f"{where}: {what}, not a regular file or a stream")
        stream = open(path, "rb")  # noqa: SIM115 - the caller closes
        note_input(status, where)
    except FileNotFoundError:
        raise error(f"{where}: no such file") from None
    except IsADirectoryError:
        raise error(f"{where}: is a directory, not a {kind} file") from None
    except OSError as failure:
        raise error(f"{where}: cannot read ({failure.strerror})") from None
    return stream, stat.S_ISREG(status.st_mode)


def read_text(
    path: str | os.PathLike[str],
    option: str,
    kind: str,
    error: type[Upu3Error],
    max_bytes: int = 200_000_000,
) -> str:
    """The UTF-8 text of ``path`` (a leading byte-order mark is dropped); a FIFO or a
    character device is read as a stream (an empty ``/dev/null`` is an empty text).

    Every failure raises ``error`` with one line naming ``option`` and the path:
    empty name, missing, a folder, a socket or block device, unreadable, larger than
    ``max_bytes``, not UTF-8.
    """
    where = f"{option} {os.fspath(path)!r}"
    if empty_name(path):  # Path("") would be the current folder
        raise error(f"{where}: empty file name")
    path = Path(path)
    stream, regular = _open_input(path, where, kind, error)
    try:
        with stream:
            if regular and os.fstat(stream.fileno()).st_size > max_bytes:
                raise error(f"{where}: larger than {max_bytes} bytes")
            raw = stream.read(max_bytes + 1)
    except OSError as failure:
        raise error(f"{where}: cannot read ({failure.strerror})") from None
    if len(raw) > max_bytes:
        what = "" if regular else " (a stream, not a regular file)"
        raise error(f"{where}: larger than {max_bytes} bytes{what}")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as failure:
        raise error(f"{path}: not UTF-8 text ({failure.reason})") from None


def open_text(
    path: str | os.PathLike[str], option: str, kind: str, error: type[Upu3Error]
) -> IO[str]:
    """``path`` opened for streaming UTF-8 text (a leading byte-order mark dropped,
    newlines as written, for the csv module); no size limit. A FIFO or a character
    device is read as it comes.

    Every failure to open raises ``error`` with one line naming ``option`` and the
    path: empty name, missing, a folder, a socket or block device, unreadable.
    Decoding errors surface while reading, as :class:`UnicodeDecodeError`.
    """
    where = f"{option} {os.fspath(path)!r}"
    if empty_name(path):  # Path("") would be the current folder
        raise error(f"{where}: empty file name")
    path = Path(path)
    stream, _ = _open_input(path, where, kind, error)
    return io.TextIOWrapper(stream, encoding="utf-8-sig", newline="")


MAX_LINE = 1 << 20  # characters: far beyond any row of upu3 solve (~70 columns)


def _lines(stream: IO[str], source: str, error: type[Upu3Error]) -> Iterator[str]:
    """The lines of ``stream``, each at most :data:`MAX_LINE` characters: a stream with
    no line ends (``/dev/zero``, a binary file) is refused, never read into memory."""
    number = 0
    while True:
        line = stream.readline(MAX_LINE)
        if not line:
            return
        number += 1
        if len(line) == MAX_LINE and not line.endswith("\n"):
            raise error(f"{source}: line {number}: longer than {MAX_LINE} characters")
        yield line


def csv_records(
    stream: IO[str], source: str, error: type[Upu3Error]
) -> Iterator[tuple[int, list[str]]]:
    """``(line number, cells)`` of every non-blank CSV row of ``stream``, read as it comes
    (lines of at most :data:`MAX_LINE` characters); CSV and encoding errors raise
    ``error`` with one line naming ``source`` and the line."""
    reader = csv.reader(_lines(stream, source, error))
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            return
        except csv.Error as failure:
            raise error(f"{source}: line {reader.line_num}: not CSV ({failure})") from None
        except UnicodeDecodeError as failure:
            raise error(f"{source}: not UTF-8 text ({failure.reason})") from None
        if any(cell.strip() for cell in cells):
            yield reader.line_num, cells


def numeric_rows(
    rows: Iterator[tuple[int, list[str]]],
    header: list[str],
    names: list[str],
    source: str,
    error: type[Upu3Error],
) -> tuple[list[list[float]], list[int]]:
    """The values of the columns ``names`` (of ``header``) in the records ``rows`` of
    :func:`csv_records` (``(line number, cells)``), each a finite number, and the line
    numbers; ``error`` names the file, the line and the column of the first value that
    is not (or a row with the wrong number of values)."""
    index = [header.index(name) for name in names]
    data, lines = [], []
    for number, cells in rows:
        if len(cells) != len(header):
            raise error(f"{source}: line {number}: {len(cells)} values for {len(header)} columns")
        row = []
        for name, k in zip(names, index, strict=True):
            cell = cells[k].strip()
            try:
                value = float(cell)
            except ValueError:
                raise error(
                    f"{source}: line {number}, column {name}: {show(cell)} is not a number"
                ) from None
            if not math.isfinite(value):
                raise error(f"{source}: line {number}, column {name}: {show(cell)} is not finite")
            row.append(value)
        data.append(row)
        lines.append(number)
    return data, lines


# An unknown column this close (difflib's ratio, case aside) to a known column the table
# lacks is a misspelling of it ('vx_' for 'vx', 'F_a' for 'f_A'), refused; farther, extra.
MISSPELT = 0.75


def close_column(name: str, candidates: Sequence[str], cutoff: float = MISSPELT) -> str | None:
    """The column of ``candidates`` that ``name`` most looks like a misspelling of, or None."""
    lowered = {candidate.lower(): candidate for candidate in candidates}
    close = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=cutoff)
    return lowered[close[0]] if close else None


def sort_columns(
    header: list[str],
    known: Sequence[str],
    source: str,
    line: int,
    error: type[Upu3Error],
    table: str,
) -> list[str]:
    """The rule of every table reader (trajectory tables, force tables): the columns of
    ``known`` are used, others ignored; returns the ignored ones, in the header's order.

    Raises ``error`` (naming ``source`` and the header's ``line``) for a known column
    given twice, and for an unknown one that looks like a misspelling of a known column
    the header lacks (:data:`MISSPELT`), with the suggestion. ``table`` names the kind
    of table in the message ("a trajectory table").
    """
    for name in known:
        if header.count(name) > 1:
            raise error(f"{source}: line {line}: column {name} appears twice")
    absent = [name for name in known if name not in header]
    extra = [name for name in header if name not in known]
    for name in extra:
        close = close_column(name, absent)
        if close is not None:
            raise error(
                f"{source}: line {line}: unknown column {show(name, 30)}; did you mean "
                f"'{close}'? ({table} uses {','.join(known)}; other columns are ignored)"
            )
    return extra


def warn_ignored_columns(
    source: str, ignored: Sequence[str], uses: str, stacklevel: int = 2
) -> None:
    """One warning naming the columns of ``source`` that are ignored (the first few and
    the count, for a wide table such as ``upu3 solve`` writes); ``uses`` says what the
    reader reads instead."""
    if not ignored:
        return
    names = [show(name, 30) for name in ignored]
    shown = ", ".join(names) if len(names) <= 8 else ", ".join(names[:6]) + f", ... {names[-1]}"
    count = f"{len(names)} column{'s' if len(names) != 1 else ''}"
    warnings.warn(
        f"{source}: {count} ignored ({shown}): {uses}",
        IgnoredColumnsWarning,
        stacklevel=stacklevel + 1,
    )


def missing_hint(missing: Sequence[str], ignored: Sequence[str]) -> str:
    """``"; did you mean ..."`` for the missing columns an ignored one looks like."""
    pairs = [
        f"{show(close, 30)} for {name}"
        for name in missing
        if (close := close_column(name, ignored, cutoff=0.6)) is not None
    ]
    return f"; did you mean {', '.join(pairs)}?" if pairs else ""
