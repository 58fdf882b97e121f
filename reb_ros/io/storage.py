"""
The MCAP storage files of a bag: opening a ros2-profile writer, telling a finished file apart.

A finished MCAP ends with the same 8-byte magic that it starts with (after its summary and
footer); a file whose writer died lacks it. Shared by the writer, the recovery and the reader.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Union

from mcap.writer import CompressionType, Writer

from .. import __version__
from ..errors import BagError

CHUNK_SIZE = 1024 * 1024
LIBRARY = f'reb_ros/{__version__}'
MAGIC = b'\x89MCAP0\r\n'

PathLike = Union[str, os.PathLike]


def compression() -> CompressionType:
    """
    Return the best chunk compression installed: zstd, else lz4, else none.

    Returns
    -------
    CompressionType
    """
    try:
        import zstandard  # noqa: F401
        return CompressionType.ZSTD
    except ImportError:
        pass
    try:
        import lz4.frame  # noqa: F401
        return CompressionType.LZ4
    except ImportError:
        return CompressionType.NONE


def open_mcap(stream: object) -> Writer:
    """
    Start an MCAP writer with the ros2 profile on a binary stream.

    Parameters
    ----------
    stream : binary file-like
        Where the MCAP goes (its magic and header are written at once).

    Returns
    -------
    Writer
    """
    writer = Writer(stream, chunk_size=CHUNK_SIZE, compression=compression())
    # rosbags refuses an MCAP whose profile is not ros2.
    writer.start(profile='ros2', library=LIBRARY)
    return writer


def oserror_text(exc: OSError) -> str:
    """
    Return the reason of an OSError as words and errno name, e.g. ``No space left (ENOSPC)``.

    Parameters
    ----------
    exc : OSError

    Returns
    -------
    str
    """
    text = exc.strerror or (os.strerror(exc.errno) if exc.errno else '') or str(exc)
    name = errno.errorcode.get(exc.errno) if exc.errno else None
    return f'{text} ({name})' if name else text


def finished(path: Path) -> tuple[int, bool]:
    """
    Return the size of an MCAP file and whether it ends with the MCAP magic (is finished).

    Parameters
    ----------
    path : Path
        The storage file.

    Returns
    -------
    size : int
        Bytes on disk; -1 when the file does not exist.
    finished : bool
        False for a missing file, one shorter than two magics, or one without the trailing
        magic (its writer died or is still writing).

    Raises
    ------
    BagError
        When the file exists but cannot be read.
    """
    try:
        with open(path, 'rb') as f:
            size = os.fstat(f.fileno()).st_size
            if size < 2 * len(MAGIC):
                return size, False
            f.seek(size - len(MAGIC))
            return size, f.read(len(MAGIC)) == MAGIC
    except FileNotFoundError:
        return -1, False
    except OSError as exc:
        raise BagError(f'Cannot read {str(path)!r}: {oserror_text(exc)}.') from None
