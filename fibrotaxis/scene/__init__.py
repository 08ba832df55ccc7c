"""Scenes: the TOML description of one simulation, validated before any compute.

A scene is a nested table in SI units (angles in degrees, keys ending in ``_deg``). Every key
is declared once with its type, default, allowed range and meaning (`fibrotaxis.blocks.keys`):
the core sections in `schema`, the physics blocks' own sections in their files in
`fibrotaxis.blocks`; anything else is an error naming the key and the closest valid one.
Cross-key rules are checked by :func:`validate` (`rules`): the scene's own, on what spans the
blocks (the droplet fits the box, the mesh resolves the interface, the blocks agree with the
geometry, the solver's splits, the sweep), then each block's own (`Block.rules`: the solid's
modulus, ...). docs/scenes.md lists every key and rule (scripts/scene_docs.py).

    schema    the sections and their keys      load      reading the TOML, overrides
    sections  a table against its keys         rules     validate(), the rules spanning blocks
    table     the validated Scene, load()      geometry_rules   the geometry's rules

This package knows units and ranges, nothing of dolfinx. It imports the blocks (a stage below:
they never import the scene) and passes a block's rules the validated table.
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
