"""Command-line flags with ranges, for the `fibrotaxis` command and the figure scripts: a flag out
of its range (NaN and infinities included) is one line on stderr and exit status 2, before any
compute, as a scene key out of its range is. Pure Python."""

from __future__ import annotations

import argparse
import math

__all__ = ["Parser", "number", "positive", "positive_int"]


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (`prog: error: ...`, exit status 2), without the
    usage block: what the user typed wrong, and the allowed range."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (--help lists the flags)\n")


def number(kind=float, low: float | None = None, high: float | None = None,
           closed: bool = False, unit: str = ""):
    """An argparse type: a finite `kind` in (low, high), or in [low, high] with `closed`; either
    end may be None (unbounded)."""
    allowed = _range_text(kind, low, high, closed) + (f" ({unit})" if unit else "")

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {allowed}") from None
        inside = math.isfinite(value) and \
            (low is None or (value >= low if closed else value > low)) and \
            (high is None or (value <= high if closed else value < high))
        if not inside:
            raise argparse.ArgumentTypeError(f"{text} is outside the allowed range: {allowed}")
        return value
    parse.__name__ = kind.__name__       # argparse names the type in its messages
    return parse


def _range_text(kind, low, high, closed: bool) -> str:
    what = "an integer" if kind is int else "a finite number"
    below, above = (">=", "<=") if closed else (">", "<")
    if high is None:
        return f"{what} {below} {low:g}" if low is not None else what
    if low is None:
        return f"{what} {above} {high:g}"
    lo, hi = ("[", "]") if closed else ("(", ")")
    return f"{what} in {lo}{low:g}, {high:g}{hi}"


def positive(unit: str = ""):
    """A finite float > 0."""
    return number(float, 0.0, unit=unit)


def positive_int(unit: str = ""):
    """An integer >= 1."""
    return number(int, 1, None, closed=True, unit=unit)

