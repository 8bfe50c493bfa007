"""Bytes of a text CAD file → text, rejecting binary files (no numpy here).

Accepted encodings: UTF-8 (with or without a byte-order mark), UTF-16 with a byte-order
mark, and — when a file is not valid UTF-8 — Windows-1252/latin-1 (what older TRIBON
exports on Windows write). A file with NUL bytes or control characters other than tab,
line feed, carriage return and form feed is reported as binary.
"""

from __future__ import annotations

import codecs
import re

from olp_core.errors import CadFileError

_BOMS: tuple[tuple[bytes, str], ...] = (
    (codecs.BOM_UTF8, "utf-8"),
    (codecs.BOM_UTF16_LE, "utf-16-le"),
    (codecs.BOM_UTF16_BE, "utf-16-be"),
)
# C0 controls except \t \n \f \r, DEL and the C1 block (what latin-1 makes of stray bytes)
_CONTROL = re.compile("[\x00-\x08\x0b\x0e-\x1f\x7f-\x9f]")


def _line_col(text: str, index: int) -> tuple[int, int]:
    """1-based line and column of ``text[index]`` counting CRLF, CR and LF line ends."""
    head = text[:index]
    lines = re.split(r"\r\n|\r|\n", head)
    return len(lines), len(lines[-1]) + 1


def text_from_bytes(data: bytes, *, source: str = "<bytes>", expected: str = "a text file") -> str:
    """The text of a CAD file's bytes, without byte-order mark.

    Parameters
    ----------
    data : bytes
        The whole file.
    source : str
        The file's name, used in error messages.
    expected : str
        What the file should have been, for the error message ("a TRIBON welding
        information file").

    Raises
    ------
    CadFileError
        When the file is binary: NUL bytes, bytes that decode neither as UTF-8 nor as
        Windows-1252/latin-1 text, or control characters (names the line and column).
    """
    encoding = None
    for bom, name in _BOMS:
        if data.startswith(bom):
            data, encoding = data[len(bom):], name
            break
    if encoding is None:
        nul = data.find(b"\x00")
        if nul >= 0:
            raise CadFileError(f"binary file (NUL byte at offset {nul}); expected {expected}", path=source)
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            try:
                text = data.decode("cp1252")
            except UnicodeDecodeError:
                text = data.decode("latin-1")
    else:
        try:
            text = data.decode(encoding)
        except UnicodeDecodeError as exc:
            raise CadFileError(f"binary file (not valid {encoding} text at byte {exc.start}); expected {expected}",
                               path=source) from None
    return checked_text(text, source=source, expected=expected)


def checked_text(text: str, *, source: str | None = "<string>", expected: str = "a text file") -> str:
    """``text`` without a leading byte-order mark, after checking it has no control
    characters other than tab, CR, LF and form feed (else :class:`CadFileError` with
    line and column)."""
    text = text[1:] if text.startswith("\ufeff") else text
    bad = _CONTROL.search(text)
    if bad is not None:
        line, col = _line_col(text, bad.start())
        raise CadFileError(f"binary file (control character {ord(bad.group()):#04x}); expected {expected}",
                           path=source, line=line, column=col)
    return text


def head_text(head: bytes) -> str | None:
    """The leading text of ``head`` (the first bytes of a file) or None when it is not text.

    Tolerates a multi-byte character cut at the end of ``head``.
    """
    encoding = "utf-8"
    for bom, name in _BOMS:
        if head.startswith(bom):
            head, encoding = head[len(bom):], name
            break
    if encoding == "utf-8" and b"\x00" in head:
        return None
    decoder = codecs.getincrementaldecoder(encoding)(errors="strict")
    try:
        return decoder.decode(head, final=False)
    except UnicodeDecodeError:
        try:
            return head.decode("cp1252")
        except UnicodeDecodeError:
            return None
