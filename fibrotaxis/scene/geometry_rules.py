"""The cross-key rules of the geometry: the channel's cylinder and flag, the tube, the layer
and its solid, the mesh's resolution of the interface, the initial droplet in its box, the
mirrored mesh, the half domain and a solid without a fluid. Each raises a :class:`SceneError` naming the key (`fail`);
`fibrotaxis.scene.rules` checks them, in its order, on the complete scene.
"""

from __future__ import annotations

import math

from fibrotaxis.geometry import (MIN_POINTS_PER_EPS, THETA0_WITHOUT_WETTING_DEG, cap_extent,
                                 mesh_sizes, relaxed_radius)

from fibrotaxis.scene.schema import fail, missing

__all__ = ["channel_keys", "inflow", "tube", "layer_solid", "resolution", "droplet_fits",
           "clear_of_walls", "relaxed_cap_fits", "droplet_thick", "droplet_path",
           "follow_interface", "symmetric_mesh", "half_domain", "solid_alone",
           "MIN_CAP_HEIGHT_PER_EPS"]

_CHANNEL_KEYS = ("cylinder_centre", "cylinder_radius", "flag_size")


def channel_keys(s: dict) -> None:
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
            missing("geometry", key)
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


def inflow(s: dict) -> None:
    """The tube's inflow is given by its capillary number, the channel's by its velocity."""
    if "inflow" not in s:
        return
    kind = s["geometry"]["kind"]
    own, other = ("Ca", "mean_velocity") if kind == "tube" else ("mean_velocity", "Ca")
    if s["inflow"][own] is None:
        missing("inflow", own)
    if s["inflow"][other] is not None:
        fail(f"'inflow.{other}' does not apply to geometry.kind = {kind!r}")
    if kind == "tube" and s["inflow"]["outflow"] != "symmetric":
        fail("'inflow.outflow' applies to the turek_hron channel; the tube's outlet is symmetric")


def tube(s: dict) -> None:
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


def layer_solid(s: dict) -> None:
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


def resolution(s: dict) -> None:
    """The mesh resolves the interface width: h_interface <= eps / MIN_POINTS_PER_EPS."""
    eps, h = s["numerics"]["eps"], mesh_sizes(s)["h_interface"]
    if "cahn_hilliard" in s["scene"]["physics"] and h > eps / MIN_POINTS_PER_EPS * (1 + 1e-12):
        fail(f"'numerics.h_interface' = {h:g} does not resolve the interface width "
             f"'numerics.eps' = {eps:g}: must be <= eps/{MIN_POINTS_PER_EPS:g} = "
             f"{eps / MIN_POINTS_PER_EPS:g}")


def contact_line_size(s: dict) -> None:
    """The contact lines' strip is a droplet's on a solid layer, and no coarser than the
    interfaces."""
    h_cl, h = s["numerics"]["h_contact_line"], mesh_sizes(s)["h_interface"]
    if h_cl is None:
        return
    on_layer = s["geometry"]["kind"] == "layer" and "droplet" in s
    if not (on_layer and "solid" in s["scene"]["physics"]):
        fail("'numerics.h_contact_line' refines a droplet's contact lines on a solid layer: "
             "this scene has none")
    if h_cl > h * (1 + 1e-12):
        fail(f"'numerics.h_contact_line' = {h_cl:g} must be <= 'numerics.h_interface' = {h:g}")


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


def droplet_fits(s: dict) -> None:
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


def clear_of_walls(s: dict) -> None:
    """A cap's contact lines start farther from the side walls than the run's stop there
    (after droplet_fits, which defaults theta0_deg)."""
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


def relaxed_cap_fits(s: dict) -> None:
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


def droplet_thick(s: dict) -> None:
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


def droplet_path(s: dict) -> None:
    """The droplet's path is an x range inside the box."""
    if "droplet" not in s or not s["droplet"]["path"]:
        return
    a, b = s["droplet"]["path"]
    Lx = s["geometry"]["box"][0]
    if not (0 <= a < b <= Lx):
        fail(f"'droplet.path' = {s['droplet']['path']} must satisfy 0 <= a < b <= box[0] = {Lx:g}")


def follow_interface(s: dict) -> None:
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


def symmetric_mesh(s: dict) -> None:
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


def half_domain(s: dict) -> None:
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


def solid_alone(s: dict) -> None:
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
