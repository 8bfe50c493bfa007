"""Safe file names from names that come from CAD files and jobs."""

from __future__ import annotations

import re
import unicodedata
from pathlib import Path, PurePosixPath

from olp_core.errors import UserInputError

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
_RESERVED = {"CON", "PRN", "AUX", "NUL", *(f"COM{i}" for i in range(1, 10)), *(f"LPT{i}" for i in range(1, 10))}


def truncate_keeping_suffix(s: str, max_len: int, sep: str = "_") -> str:
    """``s`` cut to ``max_len`` characters, keeping a short last ``sep``-part whole.

    Program names are ``{block}_{robot}``; cutting a long block name from the end would
    drop the robot and give every robot the same name. A last part of at most a third of
    ``max_len`` is kept and the part before it is cut instead:
    ``truncate_keeping_suffix("A" * 70 + "_R1", 64)`` is ``"A" * 60 + "_R1"``.
    """
    if len(s) <= max_len:
        return s
    head, _, tail = s.rpartition(sep)
    if head and 0 < len(tail) <= max_len // 3:
        return s[:max_len - len(tail) - len(sep)].rstrip("._-") + sep + tail
    return s[:max_len]


def safe_filename(name: str, *, default: str = "unnamed", max_len: int = 64) -> str:
    """A file name made from ``name``: ASCII letters, digits, ``.``, ``_`` and ``-`` only,
    no leading dot, no path separators, at most ``max_len`` characters (a short ``_``
    suffix such as the robot name survives the cut, see :func:`truncate_keeping_suffix`).

    ``safe_filename("../../x")`` is ``"x"``; ``safe_filename("FR65-74sl")`` is unchanged.
    """
    s = unicodedata.normalize("NFKD", str(name)).encode("ascii", "ignore").decode("ascii")
    s = _UNSAFE.sub("_", s)
    s = re.sub(r"\.{2,}", "_", s)  # no '..'
    s = re.sub(r"_{2,}", "_", s)
    s = s.strip("._-")
    s = truncate_keeping_suffix(s, max_len).rstrip("._-")
    if not s:
        s = default
    if s.split(".")[0].upper() in _RESERVED:
        s = "_" + s
    return s


def safe_join(root: Path, *parts: str) -> Path:
    """``root / parts`` after checking that the result stays inside ``root``.

    Each part is a relative POSIX path; absolute parts and ``..`` are rejected with a
    :class:`UserInputError`.
    """
    root = Path(root)
    rel = PurePosixPath(*parts) if parts else PurePosixPath(".")
    if rel.is_absolute() or any(p == ".." for p in rel.parts) or "\\" in str(rel):
        raise UserInputError(f"output path {str(rel)!r} would leave the output folder")
    out = root.joinpath(*rel.parts)
    resolved_root = root.resolve()
    if resolved_root != out.resolve() and resolved_root not in out.resolve().parents:
        raise UserInputError(f"output path {str(rel)!r} would leave the output folder")
    return out
