"""What a scene may contain: every section with its keys, and which sections a scene has.

The core sections are declared here; the physics blocks (`fibrotaxis.blocks`, a stage below:
they never import the scene) bring their own sections (fluid, solid, fibers, wetting,
surface_stress), added by :func:`schema`.
"""

from __future__ import annotations

from typing import NoReturn

from fibrotaxis.solve import tolerances as T
from fibrotaxis.geometry import RESOLUTIONS

from fibrotaxis.blocks import BLOCKS
from fibrotaxis.blocks.keys import (FLOAT, REQUIRED, Key, choice, closed_interval, each, non_negative,
                                    open_interval, positive)

__all__ = ["SceneError", "fail", "missing", "GEOMETRY_KINDS", "ALWAYS", "schema", "section_keys",
           "physics_blocks", "block_needs", "wanted_sections", "section_use"]


class SceneError(ValueError):
    """A scene that cannot be run: the message names the key, the value and what is allowed."""


def fail(message: str) -> NoReturn:
    raise SceneError(message)


def missing(section: str, key: str) -> NoReturn:
    """Fail on a key the scene needs and leaves out, saying what it is."""
    fail(f"missing key '{section}.{key}': {section_keys(section)[key].doc}")


#: geometry kinds, each with its mesh builder (fibrotaxis.meshes) and boundary conditions
GEOMETRY_KINDS = {
    "layer": "box with a solid layer at the bottom",
    "tube": "axisymmetric capillary",
    "turek_hron": "channel with a cylinder and an elastic flag (FSI benchmark)",
}

#: sections every scene has (others are present only when the scene's physics needs them)
ALWAYS = ("scene", "geometry", "numerics", "outputs", "sweep")
#: the core sections only some scenes have: section -> (block that needs it or None, whether
#: on the layer or on the other kinds). The tube's and the channel's boundaries are fixed:
#: they have an inflow instead; the phase field starts as a droplet on the layer.
_CONDITIONAL = {
    "droplet": ("cahn_hilliard", True),
    "interface": ("cahn_hilliard", False),
    "boundary": (None, True),
    "inflow": (None, False),
}

#: the [scene] table but its `physics` list, whose doc names the registered blocks
_SCENE = {
    "name": Key(str, "", None, "short name"),
    "description": Key(str, "", None, "what the scene shows"),
    "unresolved": Key(str, "", None, "what its default mesh leaves unresolved, measured, said "
                      "before any compute and beside its figure's claims (empty: resolved)"),
}

_CORE: dict[str, dict[str, Key]] = {
    "geometry": {
        "kind": Key(str, "layer", choice(*GEOMETRY_KINDS),
                    "; ".join(f"{kind}: {doc}" for kind, doc in GEOMETRY_KINDS.items())),
        "box": Key(list, REQUIRED, each(positive, (2, 3)),
                   "box size [m]: x, y (vertical) and, in 3D, z"),
        "solid_thickness": Key(FLOAT, None, positive, "solid layer thickness [m]"),
        "symmetric_mesh": Key(bool, False, None, "mirror the mesh about x = box[0]/2"),
        "half_domain": Key(bool, False, None,
                           "3D layer: mesh only z <= box[2]/2, the droplet's symmetry plane "
                           "z = box[2]/2 a boundary (no normal velocity or displacement, the "
                           "interface meets it at 90 degrees): half the dofs"),
        "cylinder_centre": Key(list, None, each(positive, (2,)),
                               "turek_hron: centre of the rigid cylinder [m]"),
        "cylinder_radius": Key(FLOAT, None, positive, "turek_hron: cylinder radius [m]"),
        "flag_size": Key(list, None, each(positive, (2,)),
                         "turek_hron: flag length (from the cylinder's rightmost point) and "
                         "thickness [m]"),
    },
    "droplet": {
        "R": Key(FLOAT, REQUIRED, positive, "radius of the circular cap [m]; the length scale"),
        "theta0_deg": Key(FLOAT, None, open_interval(0.0, 180.0),
                          "initial cap angle [deg] (default: wetting.theta_deg; otherwise the "
                          "mesh is refined along the caps it relaxes through)"),
        "x0": Key(FLOAT, REQUIRED, None, "x of the cap's centre [m]"),
        "y0": Key(FLOAT, None, positive,
                  "a free droplet: height of its centre above the surface [m] (default: a cap)"),
        "path": Key(list, None, each(non_negative, (0, 2)),
                    "x range [m] the droplet may travel, refined (default, or []: the cap "
                    "itself)"),
        "stop_at_wall": Key(FLOAT, 1.5, non_negative,
                            "end the run, completed, once a contact line is within this many "
                            "eps of a side wall, where the box and no longer the layer sets "
                            "the motion (0: run to t_end)"),
        # fibrotaxis.run.steady_motion
        "steady_window": Key(FLOAT, None, positive,
                             "end the run, completed, once the velocity over steady_windows "
                             "successive windows of this length [s] is steady (default: run to "
                             "t_end); summary.json's `steady_motion` gives v and its error bar"),
        "steady_windows": Key(int, 3, closed_interval(2, 100), "windows compared"),
        "steady_rtol": Key(FLOAT, 0.05, open_interval(0.0, 1.0),
                           "steady: each window's velocity within this fraction of their mean"),
        "steady_rest": Key(FLOAT, 1e-6, non_negative,
                           "at rest: every window's speed below this [m/s]"),
        "steady_after": Key(FLOAT, 0.0, non_negative,
                            "no window starts before this time [s] (the start-up)"),
    },
    "interface": {
        "x0": Key(FLOAT, REQUIRED, positive, "initial position of the flat interface [m] (tube)"),
    },
    "inflow": {
        "Ca": Key(FLOAT, None, positive, "tube: capillary number Vbar eta1 / gamma of the inflow"),
        "profile": Key(str, "parabolic", choice("parabolic"), "inlet velocity profile"),
        "mean_velocity": Key(FLOAT, None, non_negative,
                             "turek_hron: mean inflow velocity Ubar [m/s] (peak 1.5 Ubar)"),
        "ramp_s": Key(FLOAT, 2.0, non_negative,
                      "turek_hron: the inflow rises as (1 - cos(pi t / ramp_s)) / 2 for "
                      "t < ramp_s [s] (0: none)"),
        "outflow": Key(str, "symmetric", choice("symmetric", "gradient"),
                       "turek_hron outlet: sigma n = 0 with the symmetric viscous stress, or "
                       "(eta grad v - p I) n = 0, the benchmark's do-nothing condition"),
    },
    "boundary": {
        "top": Key(str, "no_slip", choice("no_slip", "slip"), "fluid top wall"),
        "sides": Key(str, "slip", choice("slip", "no_slip"),
                     "lateral walls: slip = zero normal velocity and tangential traction"),
        "bottom": Key(str, "clamped", choice("clamped", "roller"),
                      "solid bottom: clamped (u = 0) or roller (u_y = 0)"),
    },
    "numerics": {
        "eps": Key(FLOAT, None, positive, "interface width eps [m] (with cahn_hilliard)"),
        "M": Key(FLOAT, None, positive, "Cahn-Hilliard mobility [m^3 s/kg] (with cahn_hilliard)"),
        "resolution": Key(str, "coarse", choice(*RESOLUTIONS), "mesh preset"),
        "h_interface": Key(FLOAT, None, positive,
                           "mesh size at the interfaces [m] (default: eps / preset factor; "
                           "turek_hron: at the cylinder and flag, flag thickness / factor)"),
        "h_contact_line": Key(FLOAT, None, positive,
                              "mesh size in a strip along the solid surface over the droplet's "
                              "path (also when following the interface; without a path, its "
                              "initial base) [m], 1.5 eps to either side: the contact lines and "
                              "the ridge tips (default: h_interface; must not exceed it)"),
        "h_far": Key(FLOAT, None, positive, "mesh size far from the interfaces [m] "
                     "(default: far_size_ratio h_interface, at most the largest box side / 8)"),
        "far_size_ratio": Key(FLOAT, 8.0, closed_interval(1.0, 100.0),
                              "default h_far in units of h_interface (FSI2 sets 2: the wake and "
                              "the gaps beside its swinging flag)"),
        "follow_interface": Key(bool, False, None,
                                "refine around the droplet's present interface and remesh as it "
                                "moves, instead of over its whole path (droplet.path unused)"),
        "remesh_margin": Key(FLOAT, 1.5, positive,
                             "follow_interface: how far [in eps] the interface may move from "
                             "where the mesh was refined before a remesh (the fine band is "
                             "1.5 eps + this on either side of it)"),
        "remesh_relaxation": Key(FLOAT, 1e-4, non_negative,
                                 "follow_interface: after each remesh the carried phase field "
                                 "is relaxed by the phase field alone (fluid at rest, the mesh "
                                 "as deformed) for this long [s], so that its mesh-scale modes "
                                 "do not set the next steps (0: not relaxed)"),
        "initial_relaxation": Key(FLOAT, 0.0, non_negative,
                                  "with cahn_hilliard: the interpolated initial profile is "
                                  "relaxed by the phase field alone (fluid and solid at rest) "
                                  "for this long [s] before the first step, so that its "
                                  "mesh-scale modes do not set the first steps (0: not relaxed)"),
        "steady": Key(bool, False, None,
                      "solve for the steady state (zero time derivatives, Newton with "
                      "continuation in the load) instead of time stepping"),
        "dt": Key(FLOAT, None, positive,
                  "time step [s] (unless steady): the step (fixed), or the first step (adaptive)"),
        "t_end": Key(FLOAT, None, positive, "end time [s] (unless steady)"),
        "time_stepping": Key(str, "adaptive", choice("adaptive", "fixed"),
                             "error-controlled steps, or fixed ones (reached by a start-up ramp)"),
        "time_tolerance": Key(FLOAT, 1e-3, open_interval(0.0, 1.0),
                              "adaptive: local error per step, relative to each field's size"),
        "dt_min": Key(FLOAT, None, positive,
                      "adaptive: smallest step [s] before the run stops (default dt / 10^6)"),
        "dt_max": Key(FLOAT, None, positive, "adaptive: largest step [s] (default t_end / 10)"),
        "rho_inf": Key(FLOAT, 0.5, closed_interval(0.0, 1.0), "generalized-alpha spectral radius"),
        "quadrature_degree": Key(int, 4, positive,
                                 "quadrature degree of every form (at least twice "
                                 "velocity_degree)"),
        "velocity_degree": Key(int, 2, choice(2, 3),
                               "degree of the velocity v and the displacement u (the "
                               "pressure's is one less, Taylor-Hood; c and mu stay P1): 3 "
                               "is an order higher in v and u at twice the dofs "
                               "(docs/studies/contact-lines.md#p3-at-the-tip)"),
        "phase_degree": Key(int, 1, choice(1, 2),
                            "degree of the phase field c and the chemical potential mu: 2 "
                            "resolves the interface and the contact line an order higher "
                            "(docs/studies/contact-lines.md)"),
        "newton_rtol": Key(FLOAT, T.NEWTON_RTOL, positive,
                           "Newton: per-field residual relative to the first"),
        "newton_atol": Key(FLOAT, T.NEWTON_ATOL, positive, "Newton: per-field residual, absolute"),
        "newton_stol": Key(FLOAT, T.NEWTON_STOL, non_negative, "Newton: step norm (0: off)"),
        "newton_max_it": Key(int, T.NEWTON_MAX_IT, positive, "Newton: iterations per attempt"),
        "newton_reuse_lu": Key(int, 0, non_negative,
                               "Newton: 0 factorises the Jacobian at every iteration; N > 0 "
                               "reuses the last LU as GMRES preconditioner until a solve takes "
                               "more than N GMRES iterations"),
        "newton_max_growth": Key(FLOAT, 0.0, non_negative,
                                 "Newton: a full step that would raise the residual norm more "
                                 "than this many times is halved until it does not (0: off)"),
        "newton_linesearch": Key(str, "basic", choice("basic", "bt"),
                                 "Newton: full steps (a failed solve is redone with "
                                 "backtracking), or backtracking throughout"),
        "linear_solver": Key(str, "lu", choice("lu", "fieldsplit"),
                             "Newton's linear solves: MUMPS LU of the whole Jacobian, or GMRES "
                             "preconditioned block by block over the fields "
                             "(numerics.fieldsplit; each block by LU unless PETSc options "
                             "-fibrotaxis_fieldsplit_<block>_* say otherwise)"),
        "fieldsplit": Key(list, None, None,
                          "fieldsplit: the blocks, each a list of field names, together every "
                          "field once, e.g. [[\"v\", \"p\", \"u\"], [\"c\", \"mu\"]] "
                          "(default: each physics block's fields together, and blocks that "
                          "share a field in one, as in the example)"),
        "fieldsplit_schur": Key(list, None, None,
                                "fieldsplit: blocks split as the Schur complement of their "
                                "second group of fields in the first, a group of one field by "
                                "one algebraic multigrid cycle (BoomerAMG), of several by LU: "
                                "[\"c\", \"mu\"] (the phase field without LU), "
                                "[[\"v\", \"u\"], [\"p\"]] (the pressure's complement, "
                                "preconditioned by its mass and Laplacian)"),
        "amg_coarsening": Key(str, "auto", choice("auto", "falgout", "hmis"),
                              "fieldsplit: BoomerAMG's coarsening: falgout (hypre's default) or "
                              "hmis (with ext+i interpolation, at most 4 weights per row, "
                              "strong threshold 0.5: hypre's advice for 3D); auto: hmis in 3D, "
                              "falgout in 2D"),
        "fieldsplit_type": Key(str, "multiplicative",
                               choice("multiplicative", "additive", "symmetric_multiplicative"),
                               "fieldsplit: how the blocks are combined (block Gauss-Seidel, "
                               "Jacobi, symmetric Gauss-Seidel)"),
        "mesh_extension": Key(FLOAT, 1e-9, positive,
                              "weight of the fluid mesh's harmonic extension (small: the "
                              "kinematic condition holds to that relative accuracy)"),
        "mesh_stiffening": Key(FLOAT, 0.0, closed_interval(0.0, 3.0),
                               "exponent chi of the mesh extension's weight (cell area)^-chi: "
                               "stiffer small cells near the solid (0: harmonic)"),
        "mesh_jacobian_stiffening": Key(FLOAT, 0.0, closed_interval(0.0, 3.0),
                                        "exponent xi of the mesh extension's weight J^-xi (J = "
                                        "det F of the fluid mesh map): compressed cells stiffen "
                                        "and pass the compression on (0: off)"),
        "capillary_force": Key(str, "potential", choice("potential", "korteweg"),
                               "surface tension as c grad(mu) (with the Korteweg traction on a "
                               "deformable wall), or as the paper's Korteweg stress"),
        "ale_momentum": Key(str, "convective", choice("convective", "conservative"),
                            "the momentum's inertia: dt v + (grad v)(v - w) (the paper's), or "
                            "dt(J v)/J + div(v (v - w)), which adds (div v) v"),
    },
    "outputs": {
        "every": Key(int, 10, positive, "write fields every n accepted steps"),
        "fields": Key(bool, True, None, "write fields for ParaView"),
        "pictures": Key(bool, True, None, "draw pictures"),
        "checkpoint_every": Key(int, 0, non_negative,
                                "write a checkpoint every n accepted steps (0: by wall time "
                                "only); one is always written at the end"),
        "checkpoint_wall_s": Key(FLOAT, 1800.0, positive,
                                 "write a checkpoint every this many seconds of wall time"),
    },
    "sweep": {
        "grid": Key(dict, {}, None, "key -> list of values; the figure scripts run the product"),
    },
}


def physics_blocks() -> tuple[str, ...]:
    """The names of the physics blocks a scene may compose, in the residual's order."""
    return tuple(BLOCKS)


def block_needs(name: str) -> tuple[str, ...]:
    """The blocks that block `name` needs to be present as well."""
    return BLOCKS[name].needs


def schema() -> dict[str, dict[str, Key]]:
    """Every section's keys: [scene], the registered blocks' sections, the other core ones."""
    out = {"scene": dict(_SCENE, physics=Key(list, REQUIRED, None,
                                             "physics blocks used: " + ", ".join(BLOCKS)))}
    for block in BLOCKS.values():
        out.update({section: block.keys.get(section, {}) for section in block.sections})
    out.update(_CORE)
    return out


def section_keys(section: str) -> dict[str, Key]:
    """The keys of one section (KeyError for an unknown one)."""
    return schema()[section]


def wanted_sections(physics, kind: str) -> set[str]:
    """The sections a scene with these (known) blocks and geometry kind has, exactly."""
    wanted = set(ALWAYS)
    for name in physics:
        wanted.update(BLOCKS[name].sections)
    for section, (block, on_layer) in _CONDITIONAL.items():
        if (block is None or block in physics) and (kind == "layer") == on_layer:
            wanted.add(section)
    return wanted


def section_use(section: str) -> str:
    """Which scenes have the section, in words (for the docs)."""
    if section in ALWAYS:
        return "every scene"
    if section in _CONDITIONAL:
        block, on_layer = _CONDITIONAL[section]
        where = "geometry.kind = 'layer'" if on_layer else "geometry.kind other than 'layer'"
        return f"block '{block}' with {where}" if block else where
    return " and ".join(f"block '{b.name}'" for b in BLOCKS.values() if section in b.sections)
