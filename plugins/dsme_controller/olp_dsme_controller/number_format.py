"""Canonical spellings of numbers in generated DSME program files (mm, deg, mm/s)."""

from __future__ import annotations


def _clean(x: float, digits: int) -> float:
    v = round(float(x), digits)
    return 0.0 if v == 0 else v


def format_mm(x: float) -> str:
    """A position in mm with one decimal, as in the rule file: ``2064.0``."""
    return f"{_clean(x, 1):.1f}"


def format_deg(x: float) -> str:
    """An angle in degrees rounded to 0.1: ``180``, ``-47``, ``12.5`` (integers without decimals)."""
    v = _clean(x, 1)
    return str(int(v)) if v == int(v) else f"{v:.1f}"


def format_compact(x: float, digits: int = 3) -> str:
    """A number without trailing zeros: ``1``, ``-10``, ``0.707``."""
    v = _clean(x, digits)
    if v == int(v):
        return str(int(v))
    return f"{v:.{digits}f}".rstrip("0").rstrip(".")


def format_speed(x: float) -> str:
    """A speed with one decimal and at least three integer digits: ``030.0``, ``006.5``."""
    return f"{_clean(x, 1):05.1f}"
