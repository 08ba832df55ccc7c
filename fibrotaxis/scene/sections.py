"""Checking one section's table against its keys: unknown keys (with the closest valid one),
types, ranges and defaults; the fiber families of [fibers], each such a table."""

from __future__ import annotations

import copy
import difflib
import math
from typing import Any

from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key
from fibrotaxis.scene.schema import fail

__all__ = ["check_table", "check_fibers", "nearest"]


def nearest(name: str, options) -> str:
    near = difflib.get_close_matches(name, list(options), n=1, cutoff=0.5)
    return f" (closest valid: '{near[0]}')" if near else f" (valid: {', '.join(options)})"


def _check_value(full: str, value: Any, key: Key) -> Any:
    kinds = key.kind if isinstance(key.kind, tuple) else (key.kind,)
    if isinstance(value, bool) and bool not in kinds or not isinstance(value, kinds):
        wanted = " or ".join(k.__name__ for k in kinds)
        fail(f"'{full}' = {value!r} has type {type(value).__name__}; expected {wanted} ({key.doc})")
    if isinstance(value, float) and not math.isfinite(value):   # no key means anything by inf or nan
        fail(f"'{full}' = {value!r} is outside the allowed range: must be a finite number"
             + (f" {key.allowed()}" if key.allowed() and key.allowed() != "finite" else ""))
    bad = key.check(value) if key.check is not None else None
    if bad:
        fail(f"'{full}' = {value!r} is outside the allowed range: must be {bad}")
    return float(value) if key.kind == FLOAT else value


def check_table(where: str, table: Any, keys: dict[str, Key]) -> dict:
    """The table complete: its values checked, the defaults of the keys it leaves out."""
    if not isinstance(table, dict):
        fail(f"'{where}' must be a table")
    for name in table:
        if name not in keys:
            fail(f"unknown key '{where}.{name}'"
                 + nearest(f"{where}.{name}", [f"{where}.{k}" for k in keys]))
    out = {}
    for name, key in keys.items():
        if name in table:
            out[name] = _check_value(f"{where}.{name}", table[name], key)
        elif key.default is REQUIRED:
            fail(f"missing key '{where}.{name}': {key.doc}")
        else:
            out[name] = copy.deepcopy(key.default)
    return out


def _check_fiber_family(where: str, table: dict, keys: dict[str, Key], dim: int) -> dict:
    fam = check_table(where, table, keys)
    if (fam["beta_deg"] is None) == (fam["direction"] is None):
        fail(f"'{where}' needs exactly one of beta_deg or direction")
    if fam["direction"] is not None and len(fam["direction"]) != dim:
        fail(f"'{where}.direction' = {fam['direction']} must have {dim} components")
    return fam


def check_fibers(raw: dict, table: dict, keys: dict[str, Key], dim: int) -> dict:
    """[fibers] (`table` its checked keys): the first family, then each `additional` one."""
    family_keys = {k: v for k, v in keys.items() if k != "additional"}
    first = _check_fiber_family("fibers", {k: v for k, v in raw.items() if k != "additional"},
                                family_keys, dim)
    return dict(first, additional=[_check_fiber_family(f"fibers.additional[{i}]", fam,
                                                       family_keys, dim)
                                   for i, fam in enumerate(table["additional"])])
