"""Tokens of VRML97 text (ISO/IEC 14772-1 §5): whitespace includes ``,``; ``#`` starts
a comment to the end of the line (outside strings); ``{ } [ ]`` are tokens by
themselves; strings are ``"..."`` with ``\\"`` and ``\\\\`` escapes."""

from __future__ import annotations

import re
from dataclasses import dataclass

from olp_core.errors import CadFileError
from olp_core.limits import MAX_NAME_CHARS as MAX_WORD_CHARS

_TOKEN = re.compile(
    r"""(?P<ws>[ \t\n,]+)
      | (?P<comment>\#[^\n]*)
      | (?P<punct>[{}\[\]])
      | (?P<string>"(?:[^"\\]|\\.)*")
      | (?P<open_string>"(?:[^"\\]|\\.)*\Z)
      | (?P<word>[^ \t\n,\#{}\[\]"]+)""",
    re.VERBOSE | re.DOTALL,
)
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?0[xX][0-9a-fA-F]{1,16}")
"""A VRML number in ASCII digits; hexadecimal integers of at most 16 digits (64 bits)."""


@dataclass(frozen=True, slots=True)
class Token:
    """A token and where it starts (1-based line and column)."""

    text: str
    line: int
    col: int
    kind: str  # "punct", "string" or "word"

    @property
    def is_number(self) -> bool:
        return self.kind == "word" and _NUMBER.fullmatch(self.text) is not None

    def number(self) -> float:
        t = self.text
        if "x" in t or "X" in t:
            return float(int(t, 16))
        return float(t)


def vrml_tokens(text: str, *, source: str | None = None) -> list[Token]:
    """The tokens of VRML97 ``text`` (CRLF and CR line ends are accepted).

    Raises
    ------
    CadFileError
        For a string that is not closed before the end of the file.
    """
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    out: list[Token] = []
    line, line_start = 1, 0
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        col = m.start() - line_start + 1
        if kind == "open_string":
            raise CadFileError("unterminated string: expected a closing '\"'", path=source, line=line, column=col)
        if kind == "word" and len(m.group()) > MAX_WORD_CHARS:
            raise CadFileError(f"a word of {len(m.group()):,} characters ({m.group()[:20]!r}...): names and numbers "
                               f"have at most {MAX_WORD_CHARS} (docs/limits.md)", path=source, line=line, column=col)
        if kind in ("punct", "string", "word"):
            out.append(Token(m.group(), line, col, kind))
        newlines = m.group().count("\n")
        if newlines:
            line += newlines
            line_start = m.start() + m.group().rindex("\n") + 1
    return out
