"""Validation: the blocks and sections a scene has, each table against its keys (`sections`),
then the cross-key rules on the complete scene (defaults filled in), in the order of
:func:`checked_rules`: the scene's own on its geometry and numerics (:data:`RULES`, those of the
geometry in `geometry_rules`), each block's own (`fibrotaxis.blocks`, `Block.rules`), those of
the linear solver (:data:`SOLVER_RULES`), and every point of the sweep. Every failure is a
:class:`SceneError` with one line naming the key, the value and what is allowed.
"""

from __future__ import annotations

import itertools
from typing import Any

from fibrotaxis.blocks import BLOCKS

from fibrotaxis.scene.geometry_rules import (channel_keys, clear_of_walls, contact_line_size,
                                             droplet_fits, droplet_path, droplet_thick,
                                             follow_interface, half_domain, inflow, layer_solid,
                                             relaxed_cap_fits, resolution, solid_alone,
                                             symmetric_mesh, tube)
from fibrotaxis.scene.load import apply_overrides
from fibrotaxis.scene.schema import (SceneError, block_needs, fail, missing, physics_blocks, schema,
                                     wanted_sections)
from fibrotaxis.scene.sections import check_fibers, check_table, nearest

__all__ = ["validate", "sweep_points", "strip_none", "checked_rules", "RULES", "SOLVER_RULES",
           "field_groups", "schur_groups", "schur_container"]


def _check_blocks(physics: list) -> None:
    known = physics_blocks()
    for block in physics:
        if block not in known:
            fail(f"'scene.physics' has unknown block {block!r}" + nearest(str(block), known))
        for need in block_needs(block):
            if need not in physics:
                fail(f"'scene.physics': block '{block}' needs '{need}' as well")


def validate(data: dict) -> dict:
    """Check a raw scene table and return it complete (defaults filled in, floats as float).

    Raises :class:`SceneError` with one line naming the key, the value and the allowed range.
    """
    if not isinstance(data, dict):
        fail("a scene must be a TOML table")
    sections = schema()
    for section in data:
        if section not in sections:
            fail(f"unknown section '[{section}]'" + nearest(section, sections))

    out = {"scene": check_table("scene", data.get("scene", {}), sections["scene"])}
    physics = out["scene"]["physics"]
    _check_blocks(physics)
    kind = data.get("geometry", {}).get("kind", "layer")
    if kind == "turek_hron" and "cahn_hilliard" in physics:
        fail("'scene.physics': the turek_hron channel is single phase (no 'cahn_hilliard')")
    wanted = wanted_sections(physics, kind)
    for section in data:
        if section not in wanted:
            fail(f"section '[{section}]' is given but the scene does not use it "
                 f"(scene.physics = {physics}, geometry.kind = {kind!r})")
    for section, keys in sections.items():
        if section in wanted and section != "scene":
            out[section] = check_table(section, data.get(section, {}), keys)
    if "fibers" in wanted:
        out["fibers"] = check_fibers(data["fibers"], out["fibers"], sections["fibers"],
                                     len(out["geometry"]["box"]))
    for rule in RULES:
        rule(out)
    _check_block_rules(out)
    for rule in SOLVER_RULES:
        rule(out)
    _check_sweep(out)
    return out


def _check_block_rules(s: dict) -> None:
    """The rules of the blocks the scene uses, in the registry's order: the first message fails."""
    for name, block in BLOCKS.items():
        if name in s["scene"]["physics"]:
            for rule in block.rules:
                message = rule(s)
                if message:
                    fail(message)


def sweep_points(s: dict) -> list[dict[str, Any]]:
    """The overrides of every point of the scene's sweep grid (their product), in order."""
    grid = s["sweep"]["grid"]
    keys = list(grid)
    return [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]


def _check_sweep(s: dict) -> None:
    """Every sweep key is a scene key, and every point of the grid a valid scene."""
    if not s["sweep"]["grid"]:
        return
    sections = schema()
    for dotted, values in s["sweep"]["grid"].items():
        section, _, key = dotted.partition(".")
        if section not in sections or key not in sections[section]:
            fail(f"'sweep.grid' key '{dotted}' is not a scene key")
        if not isinstance(values, list) or not values:
            fail(f"'sweep.grid.\"{dotted}\"' must be a non-empty list of values")
    base = {k: v for k, v in s.items() if k != "sweep"}
    for point in sweep_points(s):
        try:
            validate(apply_overrides(strip_none(base), point))
        except SceneError as err:
            raise SceneError(f"sweep point {point}: {err}") from None


def strip_none(v):
    """`v` without its None values (the optional keys left out): TOML has no null."""
    if isinstance(v, dict):
        return {k: strip_none(x) for k, x in v.items() if x is not None}
    if isinstance(v, list):
        return [strip_none(x) for x in v]
    return v


# --- the cross-key rules of the numerics and of the physics blocks together -------------------

def _required_numbers(s: dict) -> None:
    """Outside the channel eps (and gamma, eta2 with a fluid); with a phase field M.

    The droplet geometries are scaled with the surface tension and meshed from eps."""
    needed = [] if s["geometry"]["kind"] == "turek_hron" else [("numerics", "eps")] + (
        [("fluid", "gamma"), ("fluid", "eta2")] if "fluid" in s else [])
    phase_field = "cahn_hilliard" in s["scene"]["physics"]
    for section, key in needed + ([("numerics", "M")] if phase_field else []):
        if s[section][key] is None:
            missing(section, key)


def _time_keys(s: dict) -> None:
    """A time-stepped scene has dt and t_end; a phase field is never solved steady."""
    if not s["numerics"]["steady"]:
        for key in ("dt", "t_end"):
            if s["numerics"][key] is None:
                missing("numerics", key)
    elif "cahn_hilliard" in s["scene"]["physics"]:
        fail("'numerics.steady' = true: a scene with a phase field is solved in time only")
    if s["numerics"]["initial_relaxation"] > 0 and "cahn_hilliard" not in s["scene"]["physics"]:
        fail(f"'numerics.initial_relaxation' = {s['numerics']['initial_relaxation']:g} relaxes "
             f"the phase field, and scene.physics has no 'cahn_hilliard' block (use 0)")


def _step_sizes(s: dict) -> None:
    """dt_min <= dt <= dt_max, and dt <= t_end."""
    num = s["numerics"]
    if num["steady"]:
        return
    if num["dt"] > num["t_end"]:
        fail(f"'numerics.dt' = {num['dt']:g} must not exceed 'numerics.t_end' = {num['t_end']:g}")
    if num["dt_min"] is not None and num["dt_min"] > num["dt"]:
        fail(f"'numerics.dt_min' = {num['dt_min']:g} must not exceed 'numerics.dt' = {num['dt']:g}")
    if num["dt_max"] is not None and num["dt_max"] < num["dt"]:
        fail(f"'numerics.dt_max' = {num['dt_max']:g} must be at least "
             f"'numerics.dt' = {num['dt']:g}")


def _mesh_motion(s: dict) -> None:
    """A solid in a fluid needs the mesh_motion block: the fluid's equations are in ALE form
    on the mesh the solid moves."""
    physics = s["scene"]["physics"]
    if "solid" in physics and "navier_stokes" in physics and "mesh_motion" not in physics:
        fail("a deformable solid in a fluid needs the 'mesh_motion' block")


def _quadrature(s: dict) -> None:
    """The quadrature integrates a product of two velocity-degree polynomials exactly."""
    num = s["numerics"]
    if num["quadrature_degree"] < 2 * num["velocity_degree"]:
        fail(f"'numerics.quadrature_degree' = {num['quadrature_degree']} must be at least "
             f"{2 * num['velocity_degree']} (twice 'numerics.velocity_degree' = "
             f"{num['velocity_degree']})")


# --- the linear solver's ------------------------------------------------------------------------

def field_groups(physics: list) -> list[list[str]]:
    """The unknown fields of the blocks `physics` in the residual's order, grouped: the fields
    of one block together, and blocks that share a field (the fluid's and the solid's v) as
    one group, e.g. [["v", "p", "u"], ["c", "mu"]]. The fieldsplit preconditioner's default
    blocks: a shared field is a strong coupling (split apart, the fluid and the solid take
    GMRES hundreds of iterations; the phase field apart 6-16; docs/studies/block-preconditioning.md)."""
    groups: list[list[str]] = []
    for block in (BLOCKS[b] for b in BLOCKS if b in physics):
        names = [f.name for f in block.fields]
        if not names:
            continue
        sharing = [i for i, g in enumerate(groups) if set(g) & set(names)]
        merged = list(dict.fromkeys([n for i in sharing for n in groups[i]] + names))
        at = sharing[0] if sharing else len(groups)
        groups = [g for i, g in enumerate(groups) if i not in sharing]
        groups.insert(at, merged)
    return groups


def _fieldsplit(s: dict) -> None:
    """The fieldsplit blocks partition the scene's fields: each field in exactly one block."""
    groups = s["numerics"]["fieldsplit"]
    if groups is None:
        return
    names = [n for g in field_groups(s["scene"]["physics"]) for n in g]
    key = f"'numerics.fieldsplit' = {groups}"
    if s["numerics"]["linear_solver"] != "fieldsplit":
        fail(f"{key} is given, but 'numerics.linear_solver' = "
             f"{s['numerics']['linear_solver']!r}: set it to 'fieldsplit' as well")
    if not (groups and all(isinstance(g, list) and g and all(isinstance(n, str) for n in g)
                           for g in groups)):
        fail(f"{key}: must be a list of non-empty lists of field names (of {names})")
    listed = [n for g in groups for n in g]
    unknown = [n for n in listed if n not in names]
    twice = sorted({n for n in listed if listed.count(n) > 1})
    missing = [n for n in names if n not in listed]
    if unknown or twice or missing:
        fail(f"{key}: every field of the scene ({names}) must be in exactly one block"
             + (f"; unknown {unknown}" if unknown else "") + (f"; twice {twice}" if twice else "")
             + (f"; missing {missing}" if missing else ""))


def schur_groups(entry) -> tuple[list[str], list[str]]:
    """A numerics.fieldsplit_schur entry as its two groups of fields: ["c", "mu"] (a block of
    two fields) or [["v", "u"], ["p"]]; ([], []) if it is neither."""
    if isinstance(entry, list) and len(entry) == 2:
        if all(isinstance(f, str) for f in entry):
            return [entry[0]], [entry[1]]
        if all(isinstance(g, list) and g and all(isinstance(f, str) for f in g) for g in entry):
            return list(entry[0]), list(entry[1])
    return [], []


def schur_container(entry, blocks, entries):
    """The fieldsplit block, or the group of another of the `entries` (each as its two groups),
    that `entry` (two groups) splits: the one with its fields; None if there is none."""
    fields = set(entry[0] + entry[1])
    groups = [g for other in entries for g in other if len(g) > 1]
    return next((g for g in blocks + groups if set(g) == fields), None)


def _fieldsplit_schur(s: dict) -> None:
    """Each block split as a Schur complement is one of the fieldsplit blocks, its fields in
    two groups. An empty list is none (e.g. to take LU in a scene that splits)."""
    entries, num = s["numerics"]["fieldsplit_schur"], s["numerics"]
    if not entries:
        return
    key = f"'numerics.fieldsplit_schur' = {entries}"
    if num["linear_solver"] != "fieldsplit":
        fail(f"{key} is given, but 'numerics.linear_solver' = {num['linear_solver']!r}: set "
             f"it to 'fieldsplit' as well, or 'numerics.fieldsplit_schur' to []")
    blocks = num["fieldsplit"] or field_groups(s["scene"]["physics"])
    split = [schur_groups(entry) for entry in entries]
    for entry, (first, second) in zip(entries, split):
        fields = first + second
        if not (first and second and len(set(fields)) == len(fields)
                and schur_container((first, second), blocks, split) is not None):
            fail(f"{key}: each entry must be one of the fieldsplit blocks {blocks} (or a group "
                 f"of another entry) with two fields (e.g. [\"c\", \"mu\"]: the complement of "
                 f"mu), or its fields in two groups (e.g. [[\"v\", \"u\"], [\"p\"]]: the "
                 f"complement of p); {entry!r} is not")


#: the scene's cross-key rules on its geometry and numerics, in the order they are checked (the
#: first failure is reported)
RULES = (_required_numbers, _time_keys, channel_keys, inflow, tube, layer_solid, _step_sizes,
         resolution, contact_line_size, droplet_fits, clear_of_walls, relaxed_cap_fits,
         droplet_thick, droplet_path, follow_interface, symmetric_mesh, half_domain, _mesh_motion,
         solid_alone, _quadrature)
#: the rules of the linear solver, checked after the blocks' own
SOLVER_RULES = (_fieldsplit, _fieldsplit_schur)


def checked_rules() -> list:
    """Every cross-key rule in the order :func:`validate` checks them (a block's only when the
    scene uses the block)."""
    return [*RULES, *(rule for block in BLOCKS.values() for rule in block.rules), *SOLVER_RULES]
