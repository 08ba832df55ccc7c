"""Reading a scene as written: the built-in TOMLs (package `fibrotaxis.scenes`) or a file, and
``section.key=value`` overrides on the raw data. Nothing here validates (see `rules`)."""

from __future__ import annotations

import copy
import difflib
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from fibrotaxis.blocks import BLOCKS
from fibrotaxis.scene.schema import SceneError, wanted_sections

__all__ = ["builtin_names", "read_raw", "parse_override", "apply_overrides", "edit_physics"]


def builtin_names() -> list[str]:
    """Names of the scenes shipped with the package (one per paper figure and validation)."""
    folder = resources.files("fibrotaxis.scenes")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_raw(name_or_path: str | Path) -> tuple[dict, str]:
    """The scene as written (TOML data, not validated) and its label."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise SceneError(f"scene file '{path}' does not exist")
        text, label = path.read_text(), str(path)
    else:
        names = builtin_names()
        if str(name_or_path) not in names:
            near = difflib.get_close_matches(str(name_or_path), names, n=1)
            hint = f" (closest: '{near[0]}')" if near else ""
            raise SceneError(f"unknown scene '{name_or_path}'{hint}; built-in scenes: "
                             + ", ".join(names) + ", or a path to a .toml file")
        text = resources.files("fibrotaxis.scenes").joinpath(f"{name_or_path}.toml").read_text()
        label = str(name_or_path)
    try:
        return tomllib.loads(text), label
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"scene '{label}' is not valid TOML: {err}") from None


def parse_override(text: str) -> tuple[str, Any]:
    """``"section.key=value"`` → (``"section.key"``, value); the value is read as TOML, and as a
    bare string when it is not TOML (so ``numerics.resolution=fine`` needs no quotes)."""
    if "=" not in text:
        raise SceneError(f"--set '{text}' is not of the form section.key=value")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def apply_overrides(data: dict, overrides: dict[str, Any] | list[str] | None) -> dict:
    """Return a copy of the raw scene with ``{"section.key": value}`` (or ``--set`` strings)
    applied. Unknown keys are caught by validation, not here."""
    data = copy.deepcopy(data)
    if not overrides:
        return data
    if isinstance(overrides, (list, tuple)):
        overrides = dict(parse_override(s) for s in overrides)
    for dotted, value in overrides.items():
        section, _, key = dotted.partition(".")
        if not key:
            raise SceneError(f"--set key '{dotted}' must be section.key")
        table = data.setdefault(section, {})
        if not isinstance(table, dict):
            raise SceneError(f"'{section}' is not a table")
        table[key] = value
    return data


def edit_physics(data: dict, add=(), remove=()) -> dict:
    """A copy of the raw scene with the blocks `add` put into its `scene.physics` (in the
    registry's order) and `remove` taken out, with the sections only the removed blocks had
    (and the layer's thickness with the solid).
    Unknown names are kept for validation to report."""
    data = copy.deepcopy(data)
    scene = data.setdefault("scene", {})
    before = list(scene.get("physics", []))
    for name in remove:
        if name not in before:
            raise SceneError(f"--without {name}: the scene has no block {name!r} "
                             f"(scene.physics = {before})")
    kept = [b for b in before + [a for a in add if a not in before] if b not in remove]
    scene["physics"] = [b for b in BLOCKS if b in kept] + [b for b in kept if b not in BLOCKS]
    kind = data.get("geometry", {}).get("kind", "layer")
    known = [b for b in scene["physics"] if b in BLOCKS]
    dropped = {s for b in remove if b in BLOCKS for s in BLOCKS[b].sections}
    for section in dropped - wanted_sections(known, kind):
        data.pop(section, None)
    if "solid" in remove and kind == "layer":
        # the layer's thickness is its solid's: without it the droplet sits on a rigid floor
        data.get("geometry", {}).pop("solid_thickness", None)
    return data
