"""The limits olp puts on its input, and the checks that enforce them (no numpy here).

Every limit is stated, with its reason, in ``docs/limits.md``; a file beyond one is bad
input (exit 2, one line naming the file, the line and the limit), never a hang, an
exhausted memory or an overflow to ``inf`` further down the pipeline.

- :func:`regular_file_bytes`: the bytes of a regular file of at most ``max_bytes``
  (a folder, a FIFO, a device, a missing or unreadable file are each named as such);
- :func:`gunzip_capped`: gzip data inflated in a stream, refused past ``max_bytes``;
- :func:`ascii_number` / :func:`magnitude_problem`: numbers written in ASCII decimal
  notation (``١٥``, ``１836``, ``1_000``, ``nan`` are refused) whose magnitude keeps
  lengths finite.
"""

from __future__ import annotations

import math
import os
import re
import stat
import zlib
from pathlib import Path

from olp_core.errors import UserInputError

MAX_COORDINATE = 1e7
"""Largest magnitude of a number in a CAD, program or task file (mm, or degrees):
10 km. Squares and sums of such numbers stay far below the float range (1.8e308),
so no length, normal or cost can overflow to ``inf``."""

MAX_TEXT_CAD_BYTES = 32 * 2**20
"""Largest TRIBON welding information file, bytes (FR65-74 is 24 KB)."""

MAX_LINE_CHARS = 4096
"""Longest line of a TRIBON file, characters."""

MAX_NAME_CHARS = 256
"""Longest block, joint, part or weld name and INFO key or value, characters."""

MAX_WELDS = 20_000
"""Most welds in one welding information file (FR65-74 has 138)."""

MAX_SEGMENTS = 100_000
"""Most segments in one welding information file."""

MAX_PASSES = 99
"""Most passes of one weld."""

MAX_GEOMETRY_BYTES = 64 * 2**20
"""Largest geometry file in a binary mesh format (STL, PLY, GLB, ...), bytes."""

MAX_VRML_BYTES = 16 * 2**20
"""Largest VRML97 text, bytes: the file, and a ``.wrl.gz`` once inflated (FR65-74's VRML
is 175 KB; a 4 MB VRML of 40,000 triangles takes about 3 s and 190 MB to read)."""

MAX_NESTING = 100
"""Deepest nesting of VRML nodes and lists."""

MAX_NODE_INSTANCES = 100_000
"""Most VRML node instances visited (``USE`` repeats a node; a chain of ``USE`` can
multiply instances exponentially)."""

MAX_MESHES = 20_000
"""Most meshes (plates) in one geometry file."""

MAX_TRIANGLES = 2_000_000
"""Most triangles in one geometry file, all meshes together."""

MAX_TASK_CSV_BYTES = 16 * 2**20
"""Largest CSV file of ``olp sequence`` and of the ``joints-csv`` reader, bytes."""

MAX_TASKS = 5_000
"""Most rows of ``olp sequence``: its cost matrix takes rows² × 8 bytes (200 MB at 5,000)."""

MAX_LS_BYTES = 16 * 2**20
"""Largest FANUC .LS file, bytes."""

MAX_JOB_BYTES = 4 * 2**20
"""Largest job file, bytes (the bundled jobs are under 4 KB)."""

MAX_PROGRAM_FILE_BYTES = 16 * 2**20
"""Largest controller program file olp reads back (a DSME ``.job``, ``.pgm``, ``.rpy``,
``.rule``), bytes; the fr65 job program of one robot is 49 KB."""

MiB = 2**20

_ASCII_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_KIND = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def size_text(n: int) -> str:
    """``n`` bytes as ``'1.5 MB'`` (MB = 2**20 bytes) or ``'812 bytes'``."""
    return f"{n / MiB:,.1f} MB" if n >= MiB else f"{n:,} bytes"


def check_regular_file(path: str | Path, *, what: str, error: type[UserInputError] = UserInputError,
                       source: str | None = None) -> int:
    """The size in bytes of ``path`` when it is a regular file (symbolic links followed).

    Raises ``error`` naming ``source`` (default ``path``): ``file not found``, ``is a
    folder, expected …``, ``not a regular file (a FIFO (named pipe)): expected …`` (a
    FIFO, a device or a socket is never opened: reading one could block or never end)
    or ``cannot read: …``.
    """
    name = source or str(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error("file not found", path=name) from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        raise error(f"cannot read: {getattr(exc, 'strerror', None) or exc}", path=name) from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"is a folder, expected {what}", path=name)
    if not stat.S_ISREG(st.st_mode):
        kind = next((k for test, k in _KIND if test(st.st_mode)), "not a file")
        raise error(f"not a regular file ({kind}): expected {what}", path=name)
    return st.st_size


def regular_file_bytes(path: str | Path, *, max_bytes: int, what: str,
                       error: type[UserInputError] = UserInputError, source: str | None = None) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them.

    Parameters
    ----------
    path : path
        The file.
    max_bytes : int
        Largest size accepted, bytes.
    what : str
        What the file should be, for messages ("a TRIBON welding information file").
    error : type
        The :class:`UserInputError` subclass raised (``CadFileError``, ...).
    source : str, optional
        The name used in messages (default ``path``).

    Raises
    ------
    UserInputError (``error``)
        As :func:`check_regular_file`, and for a size above ``max_bytes`` (checked on
        the open file too, so a file that grows while it is read is refused).
    """
    name = source or str(path)
    size = check_regular_file(path, what=what, error=error, source=source)
    if size > max_bytes:
        raise error(f"file is {size_text(size)}: at most {size_text(max_bytes)} accepted for {what} "
                    "(docs/limits.md)", path=name)
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}", path=name) from None
    if len(data) > max_bytes:
        raise error(f"file is larger than {size_text(max_bytes)}: at most that is accepted for {what} "
                    "(docs/limits.md)", path=name)
    return data


def gunzip_capped(data: bytes, *, max_bytes: int, source: str, what: str,
                  error: type[UserInputError] = UserInputError) -> bytes:
    """Inflate gzip ``data`` (one or more members) in a stream, at most ``max_bytes``.

    Raises ``error`` naming ``source`` for corrupt or truncated data and as soon as the
    inflated size passes ``max_bytes`` (a "zip bomb" is never inflated in full).
    """
    out = bytearray()
    rest = data
    too_big = f"inflates to more than {size_text(max_bytes)}: at most that is accepted for {what} (docs/limits.md)"
    try:
        while rest:
            d = zlib.decompressobj(wbits=31)
            buf = rest
            while not d.eof:
                out += d.decompress(buf, max_bytes + 1 - len(out))
                if len(out) > max_bytes:
                    raise error(too_big, path=source)
                buf = d.unconsumed_tail
                if not buf and not d.eof:
                    out += d.flush()
                    if len(out) > max_bytes:
                        raise error(too_big, path=source)
                    if not d.eof:
                        raise error("broken gzip-compressed file: the data ends before the end of the compressed "
                                    f"stream (truncated?); expected {what}", path=source)
            rest = d.unused_data.lstrip(b"\x00")  # members may follow; trailing zero padding is allowed
    except zlib.error as exc:
        raise error(f"broken gzip-compressed file ({exc}); expected {what}", path=source) from None
    return bytes(out)


def ascii_number(text: str) -> float | None:
    """The value of ``text`` when it is a decimal number in ASCII digits (``12``, ``-1.5``,
    ``.5``, ``3e-2``), else ``None``. Python's ``float`` also takes ``١٥``, ``１836``,
    ``1_000``, ``nan`` and ``inf``; this does not. The result may still be huge: see
    :func:`magnitude_problem`."""
    t = text.strip()
    if not _ASCII_NUMBER.fullmatch(t):
        return None
    return float(t)


def magnitude_problem(value: float, *, limit: float = MAX_COORDINATE, unit: str = "mm") -> str | None:
    """Why ``value`` is not accepted (not finite, or ``|value| > limit``), or ``None``."""
    if math.isnan(value):
        return "is not a number"
    if not abs(value) <= limit:  # inf too
        return f"is out of range: at most {limit:,.0f} {unit} in magnitude is accepted (docs/limits.md)"
    return None


__all__ = [name for name in dir() if name.startswith("MAX_")] + [
    "check_regular_file", "regular_file_bytes", "gunzip_capped", "ascii_number", "magnitude_problem", "size_text"]
