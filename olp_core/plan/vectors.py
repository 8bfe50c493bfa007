"""Small 3-vector helpers for planning (tuples; the numbers are few, numpy is not needed)."""

from __future__ import annotations

import math
from typing import Iterable

Vec3 = tuple[float, float, float]


def sub(a, b) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(a, s: float) -> Vec3:
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a) -> Vec3 | None:
    n = math.sqrt(dot(a, a))
    return None if n < 1e-9 else scale(a, 1.0 / n)


def rounded(v: Iterable[float], digits: int) -> Vec3:
    out = tuple(round(float(x), digits) for x in v)
    return tuple(0.0 if x == 0 else x for x in out)  # type: ignore[return-value]
