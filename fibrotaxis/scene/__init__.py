"""Scenes: the TOML description of one simulation, validated before any compute.

A scene is a nested table in SI units (angles in degrees, keys ending in ``_deg``). Every key
is declared once with its type, default, allowed range and meaning (`keys`): the core sections
in `schema`, the physics blocks' own sections in `fibrotaxis.blocks`; anything else is an error
naming the key and the closest valid one. Cross-key rules (the droplet fits the box, the mesh
resolves the interface, the physics blocks agree with the sections given) are checked by
:func:`validate` (`rules`). docs/scenes.md lists every key (scripts/scene_docs.py).

    keys     Key and the range checks        load      reading the TOML, overrides
    schema   the sections and their keys     sections  a table against its keys
    rules    validate(), the cross-key rules table     the validated Scene, load()

This package knows units and ranges, nothing of dolfinx; it reads `fibrotaxis.blocks` lazily
(the blocks import `keys`), so either may be imported first.
"""

from __future__ import annotations

from fibrotaxis.geometry import MIN_POINTS_PER_EPS, RESOLUTIONS

from fibrotaxis.blocks.keys import Key
from fibrotaxis.scene.load import apply_overrides, builtin_names, edit_physics, parse_override, read_raw
from fibrotaxis.scene.rules import sweep_points, validate
from fibrotaxis.scene.schema import GEOMETRY_KINDS, SceneError, physics_blocks, schema, section_keys
from fibrotaxis.scene.table import Scene, load

__all__ = [
    "SceneError", "Scene", "Key", "load", "read_raw", "builtin_names", "apply_overrides",
    "parse_override", "edit_physics", "validate", "sweep_points", "schema", "section_keys",
    "physics_blocks",
    "GEOMETRY_KINDS", "RESOLUTIONS", "MIN_POINTS_PER_EPS",
]
