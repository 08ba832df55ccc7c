"""The validated scene, and :func:`load`, which reads, overrides and validates one.

`load` lives here rather than in `load.py`: the validation (`rules`) applies overrides to
check the sweep points, so `load.py` must not depend on it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fibrotaxis.geometry import mesh_sizes, resolved_length

from fibrotaxis.blocks import fibers

from fibrotaxis.scene.load import apply_overrides, edit_physics, read_raw
from fibrotaxis.scene.rules import strip_none, sweep_points, validate

__all__ = ["Scene", "load"]


class Scene:
    """A validated scene: ``scene["solid"]["E"]``, ``scene.physics``, ``scene.dim`` ...

    Immutable in spirit: :meth:`with_overrides` returns a new, re-validated scene.
    """

    def __init__(self, data: dict, label: str = ""):
        self.data = data
        self.label = label

    def __getitem__(self, section: str) -> dict:
        return self.data[section]

    def __contains__(self, section: str) -> bool:
        return section in self.data

    @property
    def name(self) -> str:
        return self.data["scene"]["name"] or Path(self.label).stem

    @property
    def physics(self) -> tuple[str, ...]:
        return tuple(self.data["scene"]["physics"])

    def uses(self, block: str) -> bool:
        return block in self.data["scene"]["physics"]

    @property
    def dim(self) -> int:
        return len(self.data["geometry"]["box"])

    @property
    def fiber_families(self) -> list[dict]:
        return fibers.families(self.data)

    def mesh_sizes(self) -> dict[str, float]:
        return mesh_sizes(self.data)

    def resolved_length(self) -> tuple[str, float]:
        return resolved_length(self.data)

    def with_overrides(self, overrides) -> "Scene":
        return Scene(validate(apply_overrides(self.as_toml_dict(), overrides)), self.label)

    def as_toml_dict(self) -> dict:
        """The scene as TOML-writable data (None-valued optional keys dropped)."""
        return strip_none(self.data)

    def sweep_points(self) -> list[dict[str, Any]]:
        return sweep_points(self.data)

    def __repr__(self) -> str:
        return f"Scene({self.name!r}, physics={list(self.physics)})"


def load(name_or_path: str | Path, overrides=None, add=(), remove=()) -> Scene:
    """Read a built-in scene by name (or a TOML file by path), add and remove physics blocks
    (`edit_physics`), apply overrides, validate."""
    data, label = read_raw(name_or_path)
    if add or remove:
        data = edit_physics(data, add, remove)
    return Scene(validate(apply_overrides(data, overrides)), label)
