"""A scene key's declaration (type, default, allowed range, meaning) and the range checks.

A check returns None for a valid value, else the allowed range (the violation message); its
``allowed`` attribute is the same range for the docs. Pure Python: imported by the schema and by
the physics blocks that bring sections of their own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["Key", "REQUIRED", "FLOAT", "positive", "non_negative", "finite", "open_interval",
           "closed_interval", "choice", "each", "unit_vector"]

REQUIRED = object()


@dataclass(frozen=True)
class Key:
    kind: type | tuple[type, ...]
    default: Any = REQUIRED
    check: Callable[[Any], str | None] | None = None  # returns the allowed range if violated
    doc: str = ""

    def allowed(self) -> str:
        """The allowed range in words ("" when any value of the type is)."""
        return self.check.allowed if self.check is not None else ""


def _range(allowed: str, ok: Callable[[Any], bool]) -> Callable[[Any], str | None]:
    """The check that a value satisfies `ok`, `allowed` describing what does."""
    def check(v):
        return None if ok(v) else allowed
    check.allowed = allowed
    return check


positive = _range("> 0", lambda v: v > 0)
non_negative = _range(">= 0", lambda v: v >= 0)
finite = _range("finite", math.isfinite)


def open_interval(lo, hi):
    return _range(f"in ({lo:g}, {hi:g})", lambda v: lo < v < hi)


def closed_interval(lo, hi):
    return _range(f"in [{lo:g}, {hi:g}]", lambda v: lo <= v <= hi)


def choice(*options):
    return _range("one of " + ", ".join(repr(o) for o in options), lambda v: v in options)


def each(check_one, lengths=None):
    counted = "a list of " if lengths is None else f"a list of {' or '.join(map(str, lengths))} "

    def check(v):
        if lengths is not None and len(v) not in lengths:
            return counted + "numbers"
        for x in v:
            if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x):
                return "a list of finite numbers"
            bad = check_one(x)
            if bad:
                return "a list of numbers " + bad
        return None
    check.allowed = f"{counted}numbers, each {check_one.allowed}"
    return check


def unit_vector(v):
    if len(v) not in (2, 3) or not all(isinstance(x, (int, float)) for x in v):
        return "a list of 2 or 3 numbers"
    return None if abs(math.hypot(*v) - 1.0) < 1e-12 else "a unit vector (|d| = 1)"


unit_vector.allowed = "a unit vector (|d| = 1) of 2 or 3 numbers"

FLOAT = (int, float)
