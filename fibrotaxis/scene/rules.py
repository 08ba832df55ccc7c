"""Validation: the blocks and sections a scene has, each table against its keys (`sections`),
then the cross-key rules, one function each, in the order of :data:`RULES` on the complete
scene (defaults filled in). Every failure is a :class:`SceneError` with one line naming the
key, the value and what is allowed.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

from fibrotaxis.geometry import (MIN_POINTS_PER_EPS, THETA0_WITHOUT_WETTING_DEG, cap_extent,
                                 mesh_sizes, relaxed_radius)

from fibrotaxis.scene.load import apply_overrides
from fibrotaxis.scene.schema import (SceneError, block_needs, fail, physics_blocks, schema, section_keys,
                     wanted_sections)
from fibrotaxis.scene.sections import check_fibers, check_table, nearest

__all__ = ["validate", "sweep_points", "strip_none"]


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
    _check_sweep(out)
    return out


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


# --- the cross-key rules ----------------------------------------------------------------------

def _missing(section: str, key: str):
    fail(f"missing key '{section}.{key}': {section_keys(section)[key].doc}")


def _required_numbers(s: dict) -> None:
    """Outside the channel eps (and gamma, eta2 with a fluid); with a phase field M.

    The droplet geometries are scaled with the surface tension and meshed from eps."""
    needed = [] if s["geometry"]["kind"] == "turek_hron" else [("numerics", "eps")] + (
        [("fluid", "gamma"), ("fluid", "eta2")] if "fluid" in s else [])
    phase_field = "cahn_hilliard" in s["scene"]["physics"]
    for section, key in needed + ([("numerics", "M")] if phase_field else []):
        if s[section][key] is None:
            _missing(section, key)


def _time_keys(s: dict) -> None:
    """A time-stepped scene has dt and t_end; a phase field is never solved steady."""
    if not s["numerics"]["steady"]:
        for key in ("dt", "t_end"):
            if s["numerics"][key] is None:
                _missing("numerics", key)
    elif "cahn_hilliard" in s["scene"]["physics"]:
        fail("'numerics.steady' = true: a scene with a phase field is solved in time only")
    if s["numerics"]["initial_relaxation"] > 0 and "cahn_hilliard" not in s["scene"]["physics"]:
        fail(f"'numerics.initial_relaxation' = {s['numerics']['initial_relaxation']:g} relaxes "
             f"the phase field, and scene.physics has no 'cahn_hilliard' block (use 0)")


_CHANNEL_KEYS = ("cylinder_centre", "cylinder_radius", "flag_size")


def _channel_keys(s: dict) -> None:
    """The cylinder and the flag belong to the turek_hron channel, which holds them and is
    loaded (see _channel)."""
    geo = s["geometry"]
    if geo["kind"] == "turek_hron":
        _channel(s)
        return
    for key in _CHANNEL_KEYS:
        if geo[key] is not None:
            fail(f"'geometry.{key}' is given but geometry.kind = {geo['kind']!r} "
                 "(it belongs to 'turek_hron')")


def _channel(s: dict) -> None:
    """The Turek-Hron channel: 2D, the cylinder and the flag inside it, something loading it."""
    geo = s["geometry"]
    for key in _CHANNEL_KEYS:
        if geo[key] is None:
            _missing("geometry", key)
    if len(geo["box"]) != 2:
        fail(f"'geometry.box' = {geo['box']}: the turek_hron channel is 2D (length, height)")
    if geo["solid_thickness"] is not None or geo["symmetric_mesh"]:
        fail("'geometry.solid_thickness' and 'geometry.symmetric_mesh' belong to the layer, "
             "not to the turek_hron channel")
    (L, H), (cx, cy), r = geo["box"], geo["cylinder_centre"], geo["cylinder_radius"]
    length, thickness = geo["flag_size"]
    if not (r < cx and cx + r + length < L and r < cy < H - r):
        fail(f"'geometry': the cylinder (centre {geo['cylinder_centre']}, radius {r:g}) and the "
             f"flag (length {length:g}) must lie inside the channel box = {geo['box']}")
    if not thickness < r:
        fail(f"'geometry.flag_size': thickness {thickness:g} must be smaller than the cylinder "
             f"radius {r:g}")
    gravity = s["solid"]["gravity"] if "solid" in s else None
    if gravity is not None and len(gravity) != 2:
        fail(f"'solid.gravity' = {gravity} must have 2 components in the 2D channel")
    if s["inflow"]["mean_velocity"] == 0 and not (gravity and any(gravity)):
        fail("'inflow.mean_velocity' = 0 and no 'solid.gravity': nothing loads the channel")


def _inflow(s: dict) -> None:
    """The tube's inflow is given by its capillary number, the channel's by its velocity."""
    if "inflow" not in s:
        return
    kind = s["geometry"]["kind"]
    own, other = ("Ca", "mean_velocity") if kind == "tube" else ("mean_velocity", "Ca")
    if s["inflow"][own] is None:
        _missing("inflow", own)
    if s["inflow"][other] is not None:
        fail(f"'inflow.{other}' does not apply to geometry.kind = {kind!r}")
    if kind == "tube" and s["inflow"]["outflow"] != "symmetric":
        fail("'inflow.outflow' applies to the turek_hron channel; the tube's outlet is symmetric")


def _tube(s: dict) -> None:
    """The tube: 2D, rigid, its interface inside it."""
    geo = s["geometry"]
    if geo["kind"] != "tube":
        return
    if len(geo["box"]) != 2:
        fail(f"'geometry.box' = {geo['box']}: the axisymmetric tube is 2D (length, radius)")
    if "solid" in s["scene"]["physics"]:
        fail("'scene.physics': the capillary tube is rigid, it has no 'solid' block")
    if geo["solid_thickness"] is not None:
        fail("'geometry.solid_thickness' is given but the tube has no solid")
    if "interface" in s and not s["interface"]["x0"] < geo["box"][0]:
        fail(f"'interface.x0' = {s['interface']['x0']:g} must be inside the tube "
             f"(< {geo['box'][0]:g})")


def _layer_solid(s: dict) -> None:
    """On the layer, a solid block and a solid thickness come together, the layer in the box."""
    geo = s["geometry"]
    if geo["kind"] != "layer":
        return
    t = geo["solid_thickness"]
    if "solid" not in s["scene"]["physics"]:
        if t is not None:
            fail("'geometry.solid_thickness' is given but scene.physics has no 'solid' block")
        return
    if t is None:
        fail("missing key 'geometry.solid_thickness': the scene has a solid")
    if t >= geo["box"][1]:
        fail(f"'geometry.solid_thickness' = {t:g} must be smaller than the box height "
             f"box[1] = {geo['box'][1]:g}")


def _stiffness(s: dict) -> None:
    """The solid's modulus: uniform E, or a linear profile from E_left to E_right."""
    if "solid" not in s["scene"]["physics"]:
        return
    solid = s["solid"]
    uniform = solid["E"] is not None
    profile = solid["E_left"] is not None or solid["E_right"] is not None
    if uniform == profile or (profile and None in (solid["E_left"], solid["E_right"])):
        fail("'solid': give either E (uniform) or both E_left and E_right (linear in x)")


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


def _resolution(s: dict) -> None:
    """The mesh resolves the interface width: h_interface <= eps / MIN_POINTS_PER_EPS."""
    eps, h = s["numerics"]["eps"], mesh_sizes(s)["h_interface"]
    if "cahn_hilliard" in s["scene"]["physics"] and h > eps / MIN_POINTS_PER_EPS * (1 + 1e-12):
        fail(f"'numerics.h_interface' = {h:g} does not resolve the interface width "
             f"'numerics.eps' = {eps:g}: must be <= eps/{MIN_POINTS_PER_EPS:g} = "
             f"{eps / MIN_POINTS_PER_EPS:g}")


def _droplet_extent(s: dict) -> tuple[float, float, float]:
    """x range and top of the initial droplet, a free one or a cap (its angle defaulted here)."""
    d, eps = s["droplet"], s["numerics"]["eps"]
    base = s["geometry"]["solid_thickness"] or 0.0
    if d["y0"] is None:
        if d["theta0_deg"] is None:
            d["theta0_deg"] = (s["wetting"]["theta_deg"] if "wetting" in s
                               else THETA0_WITHOUT_WETTING_DEG)
        return cap_extent(d["R"], d["theta0_deg"], d["x0"], base)
    if d["theta0_deg"] is not None:
        fail("'droplet': give theta0_deg (a cap on the surface) or y0 (a free droplet), not both")
    if d["y0"] - d["R"] - eps < 0:
        fail(f"'droplet.y0' = {d['y0']:g}: a free droplet of radius {d['R']:g} must clear "
             f"the surface by eps = {eps:g}")
    return d["x0"] - d["R"], d["x0"] + d["R"], base + d["y0"] + d["R"]


def _droplet_fits(s: dict) -> None:
    """The initial droplet, with eps around it, inside the box."""
    if "droplet" not in s:
        return
    d, eps, (Lx, Ly) = s["droplet"], s["numerics"]["eps"], s["geometry"]["box"][:2]
    x_lo, x_hi, top = _droplet_extent(s)
    if x_lo - eps < 0 or x_hi + eps > Lx:
        fail(f"'droplet': the cap (x0 = {d['x0']:g}, R = {d['R']:g}, theta0 = "
             f"{d['theta0_deg']:g} deg) spans x in [{x_lo:g}, {x_hi:g}]; with eps it must fit "
             f"in [0, box[0] = {Lx:g}]")
    if top + eps > Ly:
        fail(f"'droplet': the cap reaches y = {top:g} (+ eps); the box height box[1] is {Ly:g}")


def _clear_of_walls(s: dict) -> None:
    """A cap's contact lines start farther from the side walls than the run's stop there
    (after _droplet_fits, which defaults theta0_deg)."""
    if "droplet" not in s or s["droplet"]["y0"] is not None:
        return
    d, eps, Lx = s["droplet"], s["numerics"]["eps"], s["geometry"]["box"][0]
    half = d["R"] * math.sin(math.radians(d["theta0_deg"]))
    x_lo, x_hi = d["x0"] - half, d["x0"] + half
    gap = min(x_lo, Lx - x_hi) / eps
    if gap <= d["stop_at_wall"]:
        fail(f"'droplet.stop_at_wall' = {d['stop_at_wall']:g}: the cap's contact lines (x in "
             f"[{x_lo:g}, {x_hi:g}]) start {gap:.3g} eps from a side wall, so the run would end "
             f"at once; move 'droplet.x0' = {d['x0']:g} or lower 'droplet.stop_at_wall'")


def _relaxed_cap_fits(s: dict) -> None:
    """A cap started away from its contact angle still fits the box once relaxed to it."""
    if "droplet" not in s or "wetting" not in s:
        return
    d, eps, geo = s["droplet"], s["numerics"]["eps"], s["geometry"]
    theta = s["wetting"]["theta_deg"]
    if d["y0"] is not None or theta == d["theta0_deg"]:
        return
    R_eq = relaxed_radius(d["R"], d["theta0_deg"], theta, len(geo["box"]))
    x_lo, x_hi, top = cap_extent(R_eq, theta, d["x0"], geo["solid_thickness"] or 0.0)
    if x_lo - eps < 0 or x_hi + eps > geo["box"][0] or top + eps > geo["box"][1]:
        fail(f"'droplet.theta0_deg' = {d['theta0_deg']:g}: relaxed to 'wetting.theta_deg' = "
             f"{theta:g} the cap spans x in [{x_lo:g}, {x_hi:g}], y up to {top:g}; with eps "
             f"it must fit in the box {geo['box']}")


#: a cap thinner than this many interface widths dissolves into the diffuse interface: across a
#: film of thickness d the tanh profile's largest c is about tanh(d/ε) (< 1/2 below d = 0.55 ε);
#: measured: θ = 15° at ε = 40 µm (height 0.14 ε) dissolves within a few steps (scripts/stability.py)
MIN_CAP_HEIGHT_PER_EPS = 1.0


def _droplet_thick(s: dict) -> None:
    """A cap on the surface, as started and as relaxed to its contact angle, is at least
    MIN_CAP_HEIGHT_PER_EPS interface widths high."""
    if "droplet" not in s or s["droplet"]["y0"] is not None:
        return
    d, eps = s["droplet"], s["numerics"]["eps"]
    shapes = [(d["R"], d["theta0_deg"], "droplet.theta0_deg")]
    if "wetting" in s and s["wetting"]["theta_deg"] != d["theta0_deg"]:
        theta = s["wetting"]["theta_deg"]
        shapes.append((relaxed_radius(d["R"], d["theta0_deg"], theta, len(s["geometry"]["box"])),
                       theta, "wetting.theta_deg"))
    for R, theta, key in shapes:
        height = R * (1 - math.cos(math.radians(theta)))
        if height < MIN_CAP_HEIGHT_PER_EPS * eps:
            fail(f"'{key}' = {theta:g}: the cap of radius {R:g} is {height:.3g} high, less than "
                 f"{MIN_CAP_HEIGHT_PER_EPS:g} x 'numerics.eps' = {eps:g}: the phase field would "
                 f"dissolve it; lower eps or enlarge 'droplet.R'")


def _droplet_path(s: dict) -> None:
    """The droplet's path is an x range inside the box."""
    if "droplet" not in s or not s["droplet"]["path"]:
        return
    a, b = s["droplet"]["path"]
    Lx = s["geometry"]["box"][0]
    if not (0 <= a < b <= Lx):
        fail(f"'droplet.path' = {s['droplet']['path']} must satisfy 0 <= a < b <= box[0] = {Lx:g}")


def _follow_interface(s: dict) -> None:
    """Remeshing around the interface: a droplet on a layer (time-stepped: a phase field is),
    unmirrored mesh."""
    if not s["numerics"]["follow_interface"]:
        return
    why = ("the scene has no droplet" if "droplet" not in s else
           f"geometry.kind is {s['geometry']['kind']!r}, not 'layer'"
           if s["geometry"]["kind"] != "layer" else
           "geometry.symmetric_mesh is true (a remesh is not mirrored)"
           if s["geometry"]["symmetric_mesh"] else None)
    if why:
        fail(f"'numerics.follow_interface' = true needs a droplet on a layer: {why}")


def _symmetric_mesh(s: dict) -> None:
    """The mirrored mesh: a 2D layer with the droplet and its path centred."""
    geo = s["geometry"]
    if not geo["symmetric_mesh"]:
        return
    Lx, mid = geo["box"][0], geo["box"][0] / 2
    if "droplet" in s:
        d = s["droplet"]
        a, b = d["path"] or (mid, mid)
        if abs(d["x0"] - mid) > 1e-12 * Lx or abs(a + b - Lx) > 1e-12 * Lx:
            fail(f"'geometry.symmetric_mesh' = true needs the droplet (x0 = {d['x0']:g}) and "
                 f"its path centred at box[0]/2 = {mid:g}")
    if len(geo["box"]) != 2:
        fail("'geometry.symmetric_mesh' = true is available in 2D only")
    if geo["kind"] == "tube":
        fail("'geometry.symmetric_mesh' applies to the layer box, not the tube")


def _half_domain(s: dict) -> None:
    """The half domain: a 3D layer whose scene is symmetric about z = box[2]/2 (the droplet
    is centred there; a fiber family must lie in the x-y plane or along z)."""
    geo = s["geometry"]
    if not geo["half_domain"]:
        return
    if geo["kind"] != "layer" or len(geo["box"]) != 3:
        fail(f"'geometry.half_domain' = true needs a 3D layer box (kind {geo['kind']!r}, "
             f"box {geo['box']})")
    for i, fam in enumerate([s["fibers"]] + s["fibers"]["additional"] if "fibers" in s else []):
        a = fam["direction"]
        if a is not None and abs(a[2]) > 1e-12 * math.hypot(*a) and math.hypot(a[0], a[1]) > 0:
            where = "fibers" if i == 0 else f"fibers.additional[{i - 1}]"
            fail(f"'{where}.direction' = {a} is neither in the x-y plane nor along z: the "
                 f"layer is not symmetric about z = box[2]/2, so 'geometry.half_domain' = true "
                 f"would be wrong")


def _mesh_motion(s: dict) -> None:
    """A solid in a fluid needs the mesh_motion block: the fluid's equations are in ALE form
    on the mesh the solid moves."""
    physics = s["scene"]["physics"]
    if "solid" in physics and "navier_stokes" in physics and "mesh_motion" not in physics:
        fail("a deformable solid in a fluid needs the 'mesh_motion' block")


def _solid_alone(s: dict) -> None:
    """A solid without a fluid is the channel's flag (the CSM cases), loaded by gravity alone:
    the other geometries' boundaries belong to a fluid."""
    physics = s["scene"]["physics"]
    if "solid" not in physics or "navier_stokes" in physics:
        return
    if s["geometry"]["kind"] != "turek_hron":
        fail(f"a solid without a fluid ('scene.physics' = {physics}) is available on the "
             f"turek_hron channel only, not on geometry.kind = {s['geometry']['kind']!r}")
    if s["inflow"]["mean_velocity"] != 0:
        fail(f"'inflow.mean_velocity' = {s['inflow']['mean_velocity']:g}: without a fluid "
             "('navier_stokes') nothing flows; it must be 0")


def _static_wetting(s: dict) -> None:
    """On a solid the wall condition is static (D_w = 0): the dynamic one is implemented on
    rigid walls only."""
    if "solid" in s["scene"]["physics"] and "wetting" in s and s["wetting"]["D_w"] > 0:
        fail("on a deformable solid the wetting condition is static ('wetting.D_w' = 0)")


def _surface_energy(s: dict) -> None:
    """The surface stress needs a solid surface energy that is nowhere negative: under the
    liquid γ_SL = γ_SV − γ cos θ ≥ 0 (a negative surface stress compresses the surface, whose
    short waves then grow without bound)."""
    if "surface_stress" not in s:
        return
    gamma_sv, gamma = s["surface_stress"]["gamma_sv"], s["fluid"]["gamma"]
    theta = s["wetting"]["theta_deg"]
    gamma_sl = gamma_sv - gamma * math.cos(math.radians(theta))
    if gamma_sl < 0:
        fail(f"'surface_stress.gamma_sv' = {gamma_sv:g} N/m: the wetted surface's energy "
             f"gamma_SV - gamma cos(theta) = {gamma_sl:.3g} N/m is negative at "
             f"'wetting.theta_deg' = {theta:g}; gamma_sv must be >= "
             f"{gamma * math.cos(math.radians(theta)):.4g} N/m")


def field_groups(physics: list) -> list[list[str]]:
    """The unknown fields of the blocks `physics` in the residual's order, grouped: the fields
    of one block together, and blocks that share a field (the fluid's and the solid's v) as
    one group, e.g. [["v", "p", "u"], ["c", "mu"]]. The fieldsplit preconditioner's default
    blocks: a shared field is a strong coupling (split apart, the fluid and the solid take
    GMRES hundreds of iterations; the phase field apart 6-16; docs/studies/block-preconditioning.md)."""
    from fibrotaxis.blocks import BLOCKS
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


#: the cross-key rules, in the order they are checked (the first failure is reported)
RULES = (_required_numbers, _time_keys, _channel_keys, _inflow, _tube, _layer_solid, _stiffness,
         _step_sizes, _resolution, _droplet_fits, _clear_of_walls, _relaxed_cap_fits,
         _droplet_thick, _droplet_path, _follow_interface, _symmetric_mesh, _half_domain,
         _mesh_motion, _solid_alone, _static_wetting, _surface_energy, _fieldsplit,
         _fieldsplit_schur)
