"""Reading the user's input files: one place for the errors a path can give."""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import IO

from .errors import Upu3Error


def read_text(
    path: str | os.PathLike[str],
    option: str,
    kind: str,
    error: type[Upu3Error],
    max_bytes: int = 200_000_000,
) -> str:
    """The UTF-8 text of ``path`` (a leading byte-order mark is dropped).

    Every failure raises ``error`` with one line naming ``option`` and the path:
    missing, a folder, unreadable, larger than ``max_bytes``, not UTF-8.
    """
    path = Path(path)
    where = f"{option} {str(path)!r}"
    try:
        status = path.stat()
        if stat.S_ISDIR(status.st_mode):
            raise IsADirectoryError
        if not stat.S_ISREG(status.st_mode):
            raise error(f"{where}: not a regular file")
        if status.st_size > max_bytes:
            raise error(f"{where}: larger than {max_bytes} bytes")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise error(f"{where}: no such file") from None
    except IsADirectoryError:
        raise error(f"{where}: is a directory, not a {kind} file") from None
    except OSError as failure:
        raise error(f"{where}: cannot read ({failure.strerror})") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as failure:
        raise error(f"{path}: not UTF-8 text ({failure.reason})") from None


def open_text(
    path: str | os.PathLike[str], option: str, kind: str, error: type[Upu3Error]
) -> IO[str]:
    """``path`` opened for streaming UTF-8 text (a leading byte-order mark dropped,
    newlines as written, for the csv module); no size limit.

    Every failure to open raises ``error`` with one line naming ``option`` and the
    path: missing, a folder, not a regular file, unreadable. Decoding errors
    surface while reading, as :class:`UnicodeDecodeError`.
    """
    path = Path(path)
    where = f"{option} {str(path)!r}"
    try:
        status = path.stat()
        if stat.S_ISDIR(status.st_mode):
            raise IsADirectoryError
        if not stat.S_ISREG(status.st_mode):
            raise error(f"{where}: not a regular file")
        return open(path, encoding="utf-8-sig", newline="")  # noqa: SIM115 - the caller closes
    except FileNotFoundError:
        raise error(f"{where}: no such file") from None
    except IsADirectoryError:
        raise error(f"{where}: is a directory, not a {kind} file") from None
    except OSError as failure:
        raise error(f"{where}: cannot read ({failure.strerror})") from None
