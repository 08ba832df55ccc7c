"""Scenes: the TOML description of one simulation, validated before any compute.

A scene is a nested table in SI units (angles in degrees, keys ending in ``_deg``). Every key
is declared once in :data:`SCHEMA` with its type, default, allowed range and meaning; anything
else is an error naming the key and the closest valid one. Cross-key rules (the droplet fits
the box, the mesh resolves the interface, the physics blocks agree with the sections given)
are checked in :func:`validate`.

This module knows units and ranges, nothing of dolfinx.
"""

from __future__ import annotations

import copy
import difflib
import itertools
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Callable

__all__ = [
    "SceneError", "Scene", "load", "read_raw", "builtin_names", "apply_overrides", "validate",
    "sweep_points",
    "PHYSICS_BLOCKS", "GEOMETRY_KINDS", "SOLID_MATERIALS", "RESOLUTIONS", "MIN_POINTS_PER_EPS",
]


class SceneError(ValueError):
    """A scene that cannot be run: the message names the key, the value and what is allowed."""


# --- the schema -------------------------------------------------------------------------------

_REQUIRED = object()


@dataclass(frozen=True)
class Key:
    kind: type | tuple[type, ...]
    default: Any = _REQUIRED
    check: Callable[[Any], str | None] | None = None  # returns the allowed range if violated
    doc: str = ""


def _positive(v):
    return None if v > 0 else "> 0"


def _non_negative(v):
    return None if v >= 0 else ">= 0"


def _finite(v):
    return None if math.isfinite(v) else "finite"


def _open(lo, hi):
    def check(v):
        return None if lo < v < hi else f"in ({lo:g}, {hi:g})"
    return check


def _closed(lo, hi):
    def check(v):
        return None if lo <= v <= hi else f"in [{lo:g}, {hi:g}]"
    return check


def _choice(*options):
    def check(v):
        return None if v in options else "one of " + ", ".join(repr(o) for o in options)
    return check


def _each(check_one, lengths=None):
    def check(v):
        if lengths is not None and len(v) not in lengths:
            return "a list of " + " or ".join(str(n) for n in lengths) + " numbers"
        for x in v:
            if not isinstance(x, (int, float)) or isinstance(x, bool):
                return "a list of numbers"
            bad = check_one(x)
            if bad:
                return "a list of numbers " + bad
        return None
    return check


def _unit_vector(v):
    if len(v) not in (2, 3) or not all(isinstance(x, (int, float)) for x in v):
        return "a list of 2 or 3 numbers"
    return None if abs(math.hypot(*v) - 1.0) < 1e-12 else "a unit vector (|d| = 1)"


#: geometry kinds, each with its mesh builder (fibrotaxis.meshes) and boundary conditions
GEOMETRY_KINDS = ("layer", "tube", "turek_hron")
#: matrix strain energies of the solid (fibrotaxis.forms.solid)
SOLID_MATERIALS = ("neo_hookean", "saint_venant_kirchhoff")
#: physics blocks a scene may compose; each maps to one function in ``fibrotaxis.forms``
PHYSICS_BLOCKS = ("navier_stokes", "cahn_hilliard", "wetting", "solid", "fibers", "mesh_motion")
#: what each block needs to be present as well
_BLOCK_NEEDS = {
    "wetting": ("cahn_hilliard",),
    "fibers": ("solid",),
    "mesh_motion": ("solid", "navier_stokes"),
    "cahn_hilliard": ("navier_stokes",),
}
#: mesh size at the interface as a fraction of eps, per preset (refinement ratio 1.5)
RESOLUTIONS = {"coarse": 2.0, "medium": 3.0, "fine": 4.5}
#: the rule enforced for any mesh: h_interface <= eps / MIN_POINTS_PER_EPS. The 10 %–90 % width
#: of the equilibrium profile c = (1 + tanh(2 x / eps)) / 2 is 1.1 eps, so this keeps at least
#: two elements across it; the "medium" preset is the usual h <= eps/3.
MIN_POINTS_PER_EPS = 2.0

_FLOAT = (int, float)

_FIBER_FAMILY = {
    "k1": Key(_FLOAT, _REQUIRED, _non_negative, "fiber stiffness k1 [Pa]"),
    "k2": Key(_FLOAT, _REQUIRED, _positive, "fiber exponent k2 [-]"),
    "beta_deg": Key(_FLOAT, None, _closed(0.0, 180.0),
                    "fiber angle from +x in the x-y plane [deg] (2D and 3D)"),
    "direction": Key(list, None, _unit_vector, "fiber unit vector in the reference configuration"),
    "switch_delta": Key(_FLOAT, 0.0, _non_negative,
                        "width of the smoothed tension switch in H - 1 (0: sharp, as the paper)"),
}

SCHEMA: dict[str, dict[str, Key]] = {
    "scene": {
        "name": Key(str, "", None, "short name"),
        "description": Key(str, "", None, "what the scene shows"),
        "physics": Key(list, _REQUIRED, None, "physics blocks used: " + ", ".join(PHYSICS_BLOCKS)),
    },
    "fluid": {
        "gamma": Key(_FLOAT, None, _positive, "liquid-air surface tension [N/m] (with cahn_hilliard)"),
        "rho": Key(_FLOAT, _REQUIRED, _positive, "density of both fluids [kg/m^3]"),
        "eta1": Key(_FLOAT, _REQUIRED, _positive,
                    "dynamic viscosity [Pa s]: the liquid's (c = 1) with cahn_hilliard"),
        "eta2": Key(_FLOAT, None, _positive, "air viscosity (c = 0) [Pa s] (with cahn_hilliard)"),
    },
    "solid": {
        "rho_s": Key(_FLOAT, _REQUIRED, _positive, "solid reference density [kg/m^3]"),
        "E": Key(_FLOAT, None, _positive, "Young's modulus of the matrix [Pa] (uniform)"),
        "E_left": Key(_FLOAT, None, _positive, "Young's modulus at x = 0 [Pa] (linear profile)"),
        "E_right": Key(_FLOAT, None, _positive, "Young's modulus at x = box[0] [Pa] (linear profile)"),
        "nu": Key(_FLOAT, _REQUIRED, _open(-1.0, 0.5), "Poisson's ratio of the matrix"),
        "material": Key(str, "neo_hookean", _choice(*SOLID_MATERIALS),
                        "matrix strain energy: the paper's neo-Hookean, or St. Venant-Kirchhoff "
                        "(Lame constants of E, nu; plane strain in 2D)"),
        "gravity": Key(list, None, _each(_finite, (2, 3)),
                       "body force per unit mass on the solid [m/s^2], a vector (default none)"),
    },
    "fibers": dict(_FIBER_FAMILY, additional=Key(
        list, [], None, "further fiber families, each a table with the keys above")),
    "wetting": {
        "theta_deg": Key(_FLOAT, _REQUIRED, _open(0.0, 180.0), "static contact angle [deg]"),
        "form": Key(str, "variational", _choice("variational", "gradient"),
                    "wall condition: (4/eps) c (1-c) cos(theta) or |grad c| cos(theta)"),
        "D_w": Key(_FLOAT, 0.0, _non_negative, "dynamic wall mobility [kg/(m s)]; 0: static"),
    },
    "geometry": {
        "kind": Key(str, "layer", _choice(*GEOMETRY_KINDS),
                    "layer: box with a solid layer at the bottom; tube: axisymmetric capillary; "
                    "turek_hron: channel with a cylinder and an elastic flag (FSI benchmark)"),
        "box": Key(list, _REQUIRED, _each(_positive, (2, 3)),
                   "box size [m]: x, y (vertical) and, in 3D, z"),
        "solid_thickness": Key(_FLOAT, None, _positive, "solid layer thickness [m]"),
        "symmetric_mesh": Key(bool, False, None, "mirror the mesh about x = box[0]/2"),
        "cylinder_centre": Key(list, None, _each(_positive, (2,)),
                               "turek_hron: centre of the rigid cylinder [m]"),
        "cylinder_radius": Key(_FLOAT, None, _positive, "turek_hron: cylinder radius [m]"),
        "flag_size": Key(list, None, _each(_positive, (2,)),
                         "turek_hron: flag length (from the cylinder's rightmost point) and "
                         "thickness [m]"),
    },
    "droplet": {
        "R": Key(_FLOAT, _REQUIRED, _positive, "radius of the circular cap [m]; the length scale"),
        "theta0_deg": Key(_FLOAT, None, _open(0.0, 180.0),
                          "initial cap angle [deg] (default: wetting.theta_deg; otherwise the "
                          "mesh is refined along the caps it relaxes through)"),
        "x0": Key(_FLOAT, _REQUIRED, None, "x of the cap's centre [m]"),
        "y0": Key(_FLOAT, None, _positive,
                  "a free droplet: height of its centre above the surface [m] (default: a cap)"),
        "path": Key(list, None, _each(_non_negative, (2,)),
                    "x range [m] the droplet may travel, refined (default: the cap itself)"),
    },
    "interface": {
        "x0": Key(_FLOAT, _REQUIRED, _positive, "initial position of the flat interface [m] (tube)"),
    },
    "inflow": {
        "Ca": Key(_FLOAT, None, _positive, "tube: capillary number Vbar eta1 / gamma of the inflow"),
        "profile": Key(str, "parabolic", _choice("parabolic"), "inlet velocity profile"),
        "mean_velocity": Key(_FLOAT, None, _non_negative,
                             "turek_hron: mean inflow velocity Ubar [m/s] (peak 1.5 Ubar)"),
        "ramp_s": Key(_FLOAT, 2.0, _non_negative,
                      "turek_hron: the inflow rises as (1 - cos(pi t / ramp_s)) / 2 for "
                      "t < ramp_s [s] (0: none)"),
    },
    "boundary": {
        "top": Key(str, "no_slip", _choice("no_slip", "slip"), "fluid top wall"),
        "sides": Key(str, "slip", _choice("slip", "no_slip"),
                     "lateral walls: slip = zero normal velocity and tangential traction"),
        "bottom": Key(str, "clamped", _choice("clamped", "roller"),
                      "solid bottom: clamped (u = 0) or roller (u_y = 0)"),
    },
    "numerics": {
        "eps": Key(_FLOAT, None, _positive, "interface width eps [m] (with cahn_hilliard)"),
        "M": Key(_FLOAT, None, _positive, "Cahn-Hilliard mobility [m^3 s/kg] (with cahn_hilliard)"),
        "resolution": Key(str, "coarse", _choice(*RESOLUTIONS), "mesh preset"),
        "h_interface": Key(_FLOAT, None, _positive,
                           "mesh size at the interfaces [m] (default: eps / preset factor; "
                           "turek_hron: at the cylinder and flag, flag thickness / factor)"),
        "h_far": Key(_FLOAT, None, _positive, "mesh size far from the interfaces [m]"),
        "steady": Key(bool, False, None,
                      "solve for the steady state (zero time derivatives, Newton with "
                      "continuation in the load) instead of time stepping"),
        "dt": Key(_FLOAT, None, _positive,
                  "time step [s] (unless steady): the step (fixed), or the first step (adaptive)"),
        "t_end": Key(_FLOAT, None, _positive, "end time [s] (unless steady)"),
        "time_stepping": Key(str, "adaptive", _choice("adaptive", "fixed"),
                             "error-controlled steps, or fixed ones (reached by a start-up ramp)"),
        "time_tolerance": Key(_FLOAT, 1e-3, _open(0.0, 1.0),
                              "adaptive: local error per step, relative to each field's size"),
        "dt_min": Key(_FLOAT, None, _positive,
                      "adaptive: smallest step [s] before the run stops (default dt / 10^6)"),
        "dt_max": Key(_FLOAT, None, _positive, "adaptive: largest step [s] (default t_end / 10)"),
        "rho_inf": Key(_FLOAT, 0.5, _closed(0.0, 1.0), "generalized-alpha spectral radius"),
        "quadrature_degree": Key(int, 4, _positive, "quadrature degree of every form"),
        "newton_rtol": Key(_FLOAT, 1e-3, _positive, "Newton: per-field residual relative to the first"),
        "newton_atol": Key(_FLOAT, 5e-6, _positive, "Newton: per-field residual, absolute"),
        "newton_stol": Key(_FLOAT, 1e-3, _non_negative, "Newton: step norm (0: off)"),
        "newton_max_it": Key(int, 25, _positive, "Newton: iterations per attempt"),
        "newton_linesearch": Key(str, "bt", _choice("bt", "basic"),
                                 "Newton: backtracking line search, or full steps"),
        "mesh_extension": Key(_FLOAT, 1e-9, _positive,
                              "weight of the fluid mesh's harmonic extension (small: the "
                              "kinematic condition holds to that relative accuracy)"),
        "mesh_stiffening": Key(_FLOAT, 0.0, _closed(0.0, 3.0),
                               "exponent chi of the mesh extension's weight (cell area)^-chi: "
                               "stiffer small cells near the solid (0: harmonic)"),
        "capillary_force": Key(str, "potential", _choice("potential", "korteweg"),
                               "surface tension as c grad(mu) (with the Korteweg traction on a "
                               "deformable wall), or as the paper's Korteweg stress"),
    },
    "outputs": {
        "every": Key(int, 10, _positive, "write fields every n accepted steps"),
        "fields": Key(bool, True, None, "write fields for ParaView"),
        "pictures": Key(bool, True, None, "draw pictures"),
    },
    "sweep": {
        "grid": Key(dict, {}, None, "key -> list of values; the figure scripts run the product"),
    },
}

#: sections every scene has (others are present only when the scene's physics needs them)
_ALWAYS = ("scene", "geometry", "numerics", "outputs", "sweep")


# --- loading ----------------------------------------------------------------------------------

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
    applied. Unknown keys are caught by :func:`validate`, not here."""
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


def load(name_or_path: str | Path, overrides=None) -> "Scene":
    """Read a built-in scene by name (or a TOML file by path), apply overrides, validate."""
    data, label = read_raw(name_or_path)
    return Scene(validate(apply_overrides(data, overrides)), label)


# --- validation -------------------------------------------------------------------------------

def _nearest(name: str, options) -> str:
    near = difflib.get_close_matches(name, list(options), n=1, cutoff=0.5)
    return f" (closest valid: '{near[0]}')" if near else f" (valid: {', '.join(options)})"


def _check_table(where: str, table: Any, keys: dict[str, Key]) -> dict:
    if not isinstance(table, dict):
        raise SceneError(f"'{where}' must be a table")
    for name in table:
        if name not in keys:
            raise SceneError(f"unknown key '{where}.{name}'"
                             + _nearest(f"{where}.{name}", [f"{where}.{k}" for k in keys]))
    out = {}
    for name, key in keys.items():
        full = f"{where}.{name}"
        if name not in table:
            if key.default is _REQUIRED:
                raise SceneError(f"missing key '{full}': {key.doc}")
            out[name] = copy.deepcopy(key.default)
            continue
        value = table[name]
        kinds = key.kind if isinstance(key.kind, tuple) else (key.kind,)
        if isinstance(value, bool) and bool not in kinds or not isinstance(value, kinds):
            wanted = " or ".join(k.__name__ for k in kinds)
            raise SceneError(f"'{full}' = {value!r} has type {type(value).__name__}; "
                             f"expected {wanted} ({key.doc})")
        if key.check is not None:
            bad = key.check(value)
            if bad:
                raise SceneError(f"'{full}' = {value!r} is outside the allowed range: must be {bad}")
        out[name] = float(value) if key.kind == _FLOAT else value
    return out


def _fail(message: str):
    raise SceneError(message)


def _check_fiber_family(where: str, table: dict, dim: int) -> dict:
    fam = _check_table(where, table, _FIBER_FAMILY)
    if (fam["beta_deg"] is None) == (fam["direction"] is None):
        _fail(f"'{where}' needs exactly one of beta_deg or direction")
    if fam["direction"] is not None and len(fam["direction"]) != dim:
        _fail(f"'{where}.direction' = {fam['direction']} must have {dim} components")
    return fam


def validate(data: dict) -> dict:
    """Check a raw scene table and return it complete (defaults filled in, floats as float).

    Raises :class:`SceneError` with one line naming the key, the value and the allowed range.
    """
    if not isinstance(data, dict):
        _fail("a scene must be a TOML table")
    for section in data:
        if section not in SCHEMA:
            _fail(f"unknown section '[{section}]'" + _nearest(section, SCHEMA))

    out = {"scene": _check_table("scene", data.get("scene", {}), SCHEMA["scene"])}
    physics = out["scene"]["physics"]
    for block in physics:
        if block not in PHYSICS_BLOCKS:
            _fail(f"'scene.physics' has unknown block {block!r}" + _nearest(str(block), PHYSICS_BLOCKS))
        for need in _BLOCK_NEEDS.get(block, ()):
            if need not in physics:
                _fail(f"'scene.physics': block '{block}' needs '{need}' as well")

    # a section is wanted exactly when a block (or the geometry kind) uses it
    kind = data.get("geometry", {}).get("kind", "layer")
    if kind == "turek_hron" and "cahn_hilliard" in physics:
        _fail("'scene.physics': the turek_hron channel is single phase (no 'cahn_hilliard')")
    wanted = set(_ALWAYS)
    if "navier_stokes" in physics:
        wanted.add("fluid")
    if "solid" in physics:
        wanted.add("solid")
    if "fibers" in physics:
        wanted.add("fibers")
    if "wetting" in physics:
        wanted.add("wetting")
    if "cahn_hilliard" in physics:
        wanted.add("droplet" if kind == "layer" else "interface")
    # the tube's and the channel's boundaries are fixed: they have an inflow instead
    wanted.add("boundary" if kind == "layer" else "inflow")
    for section in data:
        if section not in wanted:
            _fail(f"section '[{section}]' is given but the scene does not use it "
                  f"(scene.physics = {physics}, geometry.kind = {kind!r})")
    for section in wanted:
        if section != "scene":
            out[section] = _check_table(section, data.get(section, {}), SCHEMA[section])
    if "fibers" in wanted:
        dim = len(out["geometry"]["box"])
        families = [_check_fiber_family("fibers", {k: v for k, v in data["fibers"].items()
                                                   if k != "additional"}, dim)]
        for i, fam in enumerate(out["fibers"]["additional"]):
            families.append(_check_fiber_family(f"fibers.additional[{i}]", fam, dim))
        out["fibers"] = dict(families[0], additional=families[1:])
    _check_consistency(out)
    _check_sweep(out)
    return out


def sweep_points(s: dict) -> list[dict[str, Any]]:
    """The overrides of every point of the scene's sweep grid (their product), in order."""
    grid = s["sweep"]["grid"]
    keys = list(grid)
    return [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]


def _check_sweep(s: dict) -> None:
    if not s["sweep"]["grid"]:
        return
    for dotted, values in s["sweep"]["grid"].items():
        section, _, key = dotted.partition(".")
        if section not in SCHEMA or key not in SCHEMA[section]:
            _fail(f"'sweep.grid' key '{dotted}' is not a scene key")
        if not isinstance(values, list) or not values:
            _fail(f"'sweep.grid.\"{dotted}\"' must be a non-empty list of values")
    base = {k: v for k, v in s.items() if k != "sweep"}
    for point in sweep_points(s):
        try:
            validate(apply_overrides(_strip_none(base), point))
        except SceneError as err:
            raise SceneError(f"sweep point {point}: {err}") from None


def _check_consistency(s: dict) -> None:
    geo, num = s["geometry"], s["numerics"]
    dim = len(geo["box"])
    Lx, Ly = geo["box"][0], geo["box"][1]
    physics = s["scene"]["physics"]

    phase_field = "cahn_hilliard" in physics
    # the droplet geometries are scaled with the surface tension and meshed from eps
    needed = [] if geo["kind"] == "turek_hron" else [("numerics", "eps")] + (
        [("fluid", "gamma"), ("fluid", "eta2")] if "fluid" in s else [])
    for section, key in needed + ([("numerics", "M")] if phase_field else []):
        if s[section][key] is None:
            _fail(f"missing key '{section}.{key}': {SCHEMA[section][key].doc}")
    if num["steady"]:
        if phase_field:
            _fail("'numerics.steady' = true: a scene with a phase field is solved in time only")
    else:
        for key in ("dt", "t_end"):
            if num[key] is None:
                _fail(f"missing key 'numerics.{key}': {SCHEMA['numerics'][key].doc}")
    if geo["kind"] == "turek_hron":
        _check_channel(s)
    else:
        for key in _CHANNEL_KEYS:
            if geo[key] is not None:
                _fail(f"'geometry.{key}' is given but geometry.kind = {geo['kind']!r} "
                      "(it belongs to 'turek_hron')")
    if "inflow" in s:
        own, other = ("Ca", "mean_velocity") if geo["kind"] == "tube" else ("mean_velocity", "Ca")
        if s["inflow"][own] is None:
            _fail(f"missing key 'inflow.{own}': {SCHEMA['inflow'][own].doc}")
        if s["inflow"][other] is not None:
            _fail(f"'inflow.{other}' does not apply to geometry.kind = {geo['kind']!r}")

    if geo["kind"] == "tube":
        if dim != 2:
            _fail(f"'geometry.box' = {geo['box']}: the axisymmetric tube is 2D (length, radius)")
        if "solid" in physics:
            _fail("'scene.physics': the capillary tube is rigid, it has no 'solid' block")
        if geo["solid_thickness"] is not None:
            _fail("'geometry.solid_thickness' is given but the tube has no solid")
        if "interface" in s and not s["interface"]["x0"] < Lx:
            _fail(f"'interface.x0' = {s['interface']['x0']:g} must be inside the tube (< {Lx:g})")

    if "solid" in physics and geo["kind"] == "layer":
        t = geo["solid_thickness"]
        if t is None:
            _fail("missing key 'geometry.solid_thickness': the scene has a solid")
        if t >= Ly:
            _fail(f"'geometry.solid_thickness' = {t:g} must be smaller than the box height "
                  f"box[1] = {Ly:g}")
    if "solid" in physics:
        solid = s["solid"]
        uniform = solid["E"] is not None
        profile = solid["E_left"] is not None or solid["E_right"] is not None
        if uniform == profile or (profile and None in (solid["E_left"], solid["E_right"])):
            _fail("'solid': give either E (uniform) or both E_left and E_right (linear in x)")
    elif geo["kind"] == "layer" and geo["solid_thickness"] is not None:
        _fail("'geometry.solid_thickness' is given but scene.physics has no 'solid' block")

    if not num["steady"] and num["dt"] > num["t_end"]:
        _fail(f"'numerics.dt' = {num['dt']:g} must not exceed 'numerics.t_end' = {num['t_end']:g}")
    if not num["steady"] and num["dt_min"] is not None and num["dt_min"] > num["dt"]:
        _fail(f"'numerics.dt_min' = {num['dt_min']:g} must not exceed 'numerics.dt' = {num['dt']:g}")
    if not num["steady"] and num["dt_max"] is not None and num["dt_max"] < num["dt"]:
        _fail(f"'numerics.dt_max' = {num['dt_max']:g} must be at least 'numerics.dt' = {num['dt']:g}")

    eps = num["eps"]
    h = mesh_sizes(s)["h_interface"]
    if phase_field and h > eps / MIN_POINTS_PER_EPS * (1 + 1e-12):
        _fail(f"'numerics.h_interface' = {h:g} does not resolve the interface width "
              f"'numerics.eps' = {eps:g}: must be <= eps/{MIN_POINTS_PER_EPS:g} = "
              f"{eps / MIN_POINTS_PER_EPS:g}")

    if "droplet" in s:
        d = s["droplet"]
        base = geo["solid_thickness"] or 0.0
        if d["y0"] is not None:
            if d["theta0_deg"] is not None:
                _fail("'droplet': give theta0_deg (a cap on the surface) or y0 (a free droplet), not both")
            if d["y0"] - d["R"] - eps < 0:
                _fail(f"'droplet.y0' = {d['y0']:g}: a free droplet of radius {d['R']:g} must clear "
                      f"the surface by eps = {eps:g}")
            x_lo, x_hi, top = d["x0"] - d["R"], d["x0"] + d["R"], base + d["y0"] + d["R"]
        else:
            if d["theta0_deg"] is None:
                d["theta0_deg"] = s["wetting"]["theta_deg"] if "wetting" in s else 90.0
            x_lo, x_hi, top = cap_extent(d["R"], d["theta0_deg"], d["x0"], base)
        if x_lo - eps < 0 or x_hi + eps > Lx:
            _fail(f"'droplet': the cap (x0 = {d['x0']:g}, R = {d['R']:g}, theta0 = "
                  f"{d['theta0_deg']:g} deg) spans x in [{x_lo:g}, {x_hi:g}]; with eps it must fit "
                  f"in [0, box[0] = {Lx:g}]")
        if top + eps > Ly:
            _fail(f"'droplet': the cap reaches y = {top:g} (+ eps); the box height box[1] is {Ly:g}")
        if d["y0"] is None and "wetting" in s and s["wetting"]["theta_deg"] != d["theta0_deg"]:
            theta = s["wetting"]["theta_deg"]
            R_eq = relaxed_radius(d["R"], d["theta0_deg"], theta, len(geo["box"]))
            x_lo, x_hi, top = cap_extent(R_eq, theta, d["x0"], base)
            if x_lo - eps < 0 or x_hi + eps > Lx or top + eps > Ly:
                _fail(f"'droplet.theta0_deg' = {d['theta0_deg']:g}: relaxed to 'wetting.theta_deg' = "
                      f"{theta:g} the cap spans x in [{x_lo:g}, {x_hi:g}], y up to {top:g}; with eps "
                      f"it must fit in the box {geo['box']}")
        if d["path"] is not None:
            a, b = d["path"]
            if not (0 <= a < b <= Lx):
                _fail(f"'droplet.path' = {d['path']} must satisfy 0 <= a < b <= box[0] = {Lx:g}")
        if geo["symmetric_mesh"]:
            mid = Lx / 2
            a, b = d["path"] if d["path"] is not None else (mid, mid)
            if abs(d["x0"] - mid) > 1e-12 * Lx or abs(a + b - Lx) > 1e-12 * Lx:
                _fail(f"'geometry.symmetric_mesh' = true needs the droplet (x0 = {d['x0']:g}) and "
                      f"its path centred at box[0]/2 = {mid:g}")
    if geo["symmetric_mesh"] and dim != 2:
        _fail("'geometry.symmetric_mesh' = true is available in 2D only")
    if geo["symmetric_mesh"] and geo["kind"] == "tube":
        _fail("'geometry.symmetric_mesh' applies to the layer box, not the tube")


_CHANNEL_KEYS = ("cylinder_centre", "cylinder_radius", "flag_size")


def _check_channel(s: dict) -> None:
    """The Turek-Hron channel: 2D, single phase, the cylinder and the flag inside the channel."""
    geo = s["geometry"]
    for key in _CHANNEL_KEYS:
        if geo[key] is None:
            _fail(f"missing key 'geometry.{key}': {SCHEMA['geometry'][key].doc}")
    if len(geo["box"]) != 2:
        _fail(f"'geometry.box' = {geo['box']}: the turek_hron channel is 2D (length, height)")
    if geo["solid_thickness"] is not None or geo["symmetric_mesh"]:
        _fail("'geometry.solid_thickness' and 'geometry.symmetric_mesh' belong to the layer, "
              "not to the turek_hron channel")
    (L, H), (cx, cy), r = geo["box"], geo["cylinder_centre"], geo["cylinder_radius"]
    length, thickness = geo["flag_size"]
    if not (r < cx and cx + r + length < L and r < cy < H - r):
        _fail(f"'geometry': the cylinder (centre {geo['cylinder_centre']}, radius {r:g}) and the "
              f"flag (length {length:g}) must lie inside the channel box = {geo['box']}")
    if not thickness < r:
        _fail(f"'geometry.flag_size': thickness {thickness:g} must be smaller than the cylinder "
              f"radius {r:g}")
    gravity = s["solid"]["gravity"] if "solid" in s else None
    if gravity is not None and len(gravity) != 2:
        _fail(f"'solid.gravity' = {gravity} must have 2 components in the 2D channel")
    if s["inflow"]["mean_velocity"] == 0 and not (gravity and any(gravity)):
        _fail("'inflow.mean_velocity' = 0 and no 'solid.gravity': nothing loads the channel")


def _strip_none(v):
    if isinstance(v, dict):
        return {k: _strip_none(x) for k, x in v.items() if x is not None}
    if isinstance(v, list):
        return [_strip_none(x) for x in v]
    return v


def cap_extent(R: float, theta_deg: float, x0: float, base: float) -> tuple[float, float, float]:
    """x range and top of a circular cap of radius R meeting the line y = base at angle theta."""
    th = math.radians(theta_deg)
    half = R if th > math.pi / 2 else R * math.sin(th)
    return x0 - half, x0 + half, base + R * (1 - math.cos(th))


def resolved_length(s: dict) -> tuple[str, float]:
    """The length the mesh presets divide [m], and its name."""
    if s["geometry"]["kind"] == "turek_hron":
        return "flag thickness", s["geometry"]["flag_size"][1]
    return "eps", s["numerics"]["eps"]


def cap_size(theta_deg: float, dim: int) -> float:
    """Area (2D) or volume (3D) of a circular cap of unit radius meeting a plane at theta."""
    th = math.radians(theta_deg)
    if dim == 2:
        return th - math.sin(th) * math.cos(th)
    return math.pi * (1 - math.cos(th)) ** 2 * (2 + math.cos(th)) / 3


def relaxed_radius(R: float, theta0_deg: float, theta_deg: float, dim: int) -> float:
    """Radius of the cap at theta with the area (volume) of the cap of radius R at theta0."""
    return R * (cap_size(theta0_deg, dim) / cap_size(theta_deg, dim)) ** (1.0 / dim)


def mesh_sizes(s: dict) -> dict[str, float]:
    """Mesh sizes [m] at the interfaces and far away, from the preset or the explicit keys.

    The preset divides the length the mesh must resolve: the interface width eps with a phase
    field; in the turek_hron channel the flag thickness (coarse: 2 elements across it)."""
    num = s["numerics"]
    h_int = num["h_interface"] or resolved_length(s)[1] / RESOLUTIONS[num["resolution"]]
    h_far = num["h_far"] or min(8 * h_int, max(s["geometry"]["box"]) / 8)
    return {"h_interface": h_int, "h_far": max(h_far, h_int)}


# --- the validated scene ----------------------------------------------------------------------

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
        if "fibers" not in self.data:
            return []
        f = self.data["fibers"]
        return [{k: v for k, v in f.items() if k != "additional"}] + list(f["additional"])

    def mesh_sizes(self) -> dict[str, float]:
        return mesh_sizes(self.data)

    def resolved_length(self) -> tuple[str, float]:
        return resolved_length(self.data)

    def with_overrides(self, overrides) -> "Scene":
        return Scene(validate(apply_overrides(self.as_toml_dict(), overrides)), self.label)

    def as_toml_dict(self) -> dict:
        """The scene as TOML-writable data (None-valued optional keys dropped)."""
        return _strip_none(self.data)

    def sweep_points(self) -> list[dict[str, Any]]:
        return sweep_points(self.data)

    def __repr__(self) -> str:
        return f"Scene({self.name!r}, physics={list(self.physics)})"
