"""The ``fibrotaxis`` command: thin over the library.

    fibrotaxis scenes                              list the built-in scenes
    fibrotaxis params SCENE [--set k=v ...] [--json]
    fibrotaxis mesh SCENE --out DIR [--set k=v ...] [--resolution coarse|medium|fine|finest]
    fibrotaxis run SCENE [--set k=v ...] [--out DIR] [--t-end SECONDS] [--resolution ...]
                   [--checkpoint-every N] [--max-wall SECONDS] [--overwrite]
    fibrotaxis run --restart DIR [--t-end SECONDS] [--max-wall SECONDS]
                                                   continue a run from its last checkpoint
    fibrotaxis plot DIR [DIR ...]                  redraw a run's pictures from its files

SCENE is a built-in name or a path to a TOML file. A scene that cannot be run, a flag out of its
range and an --out that holds a run (without --overwrite) are reported in one line on stderr with
exit status 2, before any compute. A run that did not reach its end (a
guard, the step floor, the wall limit) exits with status 1, its summary saying why; one whose
outputs could not be written (a full disk) with status 3, naming its last checkpoint.
"""

from __future__ import annotations

import argparse
import json
import sys

from fibrotaxis.flags import Parser, positive, positive_int
from fibrotaxis.parameters import dissolution
from fibrotaxis.run.folder import held_run, move_aside
from fibrotaxis.scene import RESOLUTIONS, SceneError, builtin_names, load

#: interface widths per mesh size at the contact lines below which they pin on a deformable wall
#: (measured: docs/studies/convergence.md#convergence-in-ε; the coarse preset eps/2 pins, eps/3
#: moves)
PINNING_POINTS_PER_EPS = 3.0
#: the velocity of a slow droplet on a soft layer (Fig. 3, ~70 um/s) converges in h at the contact
#: lines where h <= eps / this and h <= the Cahn-Hilliard diffusion length sqrt(M eta1) times
#: DIFFUSION_LENGTHS_PER_H (-0.7 % at eps = 20 um, h = eps/4.5 = 0.83 of it; -1.5 % at 40 um,
#: eps/6 = 1.26 of it; -14 % at eps/4.5 = 1.68 of it; -32 % at 20 um, eps/3;
#: docs/studies/convergence.md#convergence-in-h). A fast one has no converged value: Fig. 6B's
#: (300-500 um/s) rises by 30 % from eps/4.5 to eps/8 and again to eps/12, as its ridge tip
#: sharpens (docs/studies/contact-lines.md), which its scenes say up front ([scene] unresolved).
CONVERGED_POINTS_PER_EPS = RESOLUTIONS["fine"]
DIFFUSION_LENGTHS_PER_H = 1.3
#: k1/E above which the sharp fiber switch stalls Newton: Fig. 3's set-up ran at k1/E = 100
#: (5.3 Newton iterations per step) and stalled at 1000 (11.4;
#: docs/studies/stability.md#the-stability-catalogue); the bound is their geometric mean
SHARP_SWITCH_MAX_K1_PER_E = 300.0


def _scene_args(p: argparse.ArgumentParser, optional: bool = False) -> None:
    p.add_argument("scene", help="built-in scene name or path to a TOML file",
                   **({"nargs": "?"} if optional else {}))
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene key, e.g. --set solid.E=10e3 (repeatable)")
    p.add_argument("--resolution", choices=list(RESOLUTIONS), help="mesh preset (numerics.resolution)")
    p.add_argument("--with", dest="add", action="append", default=[], metavar="BLOCK",
                   help="add a physics block to scene.physics, e.g. --with surface_stress "
                        "(repeatable; its keys by --set)")
    p.add_argument("--without", dest="remove", action="append", default=[], metavar="BLOCK",
                   help="take a physics block and its sections out, e.g. --without fibers")


def _load(args):
    overrides = list(args.overrides)
    if getattr(args, "resolution", None):
        overrides.append(f"numerics.resolution={args.resolution}")
    return load(args.scene, overrides, args.add, args.remove)


def cmd_scenes(args) -> int:
    for name in builtin_names():
        print(f"{name:<16} {load(name)['scene']['description']}")
    return 0


def cmd_params(args) -> int:
    from fibrotaxis.parameters import dimensionless
    scene = _load(args)
    dimless = dimensionless(scene)
    if args.json:
        print(json.dumps(dict(dimless.eight(), **{k: v for k, v in dimless.as_dict().items()
                                                  if k not in dimless.eight()})))
    else:
        print(f"scene {scene.name}: physics {', '.join(scene.physics)}")
        print(dimless.describe())
    return 0


def cmd_mesh(args) -> int:
    scene = _load(args)
    _claim_folder(args.out, args.overwrite)
    from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
    from fibrotaxis.run import output
    from fibrotaxis.problem.mesh import build_mesh
    from fibrotaxis.parameters import dimensionless
    dimless = dimensionless(scene)
    out = output.prepare(args.out, scene, dimless)
    md = build_mesh(scene, dimless.length)
    m = md.mesh
    tdim = m.topology.dim
    ncells = m.topology.index_map(tdim).size_global
    nverts = m.topology.index_map(0).size_global
    xdmf = output.write_mesh(md, out / "mesh.xdmf")
    sizes = scene.mesh_sizes()
    name, resolved = scene.resolved_length()
    strip = (f", at the contact lines {sizes['h_contact_line'] * 1e6:.3g} um = {name}/"
             f"{resolved / sizes['h_contact_line']:.3g}"
             if sizes["h_contact_line"] < sizes["h_interface"] else "")
    output.say(f"scene {scene.name}: {tdim}D mesh, {ncells} cells, {nverts} vertices; h at the "
               f"interfaces {sizes['h_interface'] * 1e6:.3g} um = {name}/"
               f"{resolved / sizes['h_interface']:.3g}{strip}, far {sizes['h_far'] * 1e6:.3g} um"
               f" (length unit {dimless.length * 1e6:.4g} um)")
    output.say(f"  {xdmf}")
    if m.comm.rank == 0 and m.comm.size == 1 and scene["outputs"]["pictures"]:
        from fibrotaxis.analysis.plotting import mesh_picture
        output.say(f"  {mesh_picture(md, out / 'mesh.png', title=f'{scene.name}: mesh and tags')}")
    return 0


def converged_h(scene) -> float:
    """The largest h at the interfaces [m] at which a droplet's velocity on a soft layer is
    converged (to ~1.5 %, as measured for Fig. 3)."""
    num = scene["numerics"]
    diffusion = (num["M"] * scene["fluid"]["eta1"]) ** 0.5
    return min(num["eps"] / CONVERGED_POINTS_PER_EPS, DIFFUSION_LENGTHS_PER_H * diffusion)


def stiff_fiber_warning(scene) -> str | None:
    """A warning, said before any compute, when a fiber family is so much stiffer than the
    matrix that the sharp tension switch (the paper's) stalls Newton: its tangent jumps by 2 k1
    where a fiber goes slack, and Newton cycles across it."""
    if not scene.uses("fibers"):
        return None
    families = [scene["fibers"], *scene["fibers"]["additional"]]
    solid = scene["solid"]   # the softest matrix where E varies (E_left, E_right)
    E = min(solid[k] for k in ("E", "E_left", "E_right") if solid[k] is not None)
    ratio = max((f["k1"] / E for f in families if f["switch_delta"] == 0), default=0.0)
    if ratio < SHARP_SWITCH_MAX_K1_PER_E:
        return None
    return (f"warning: fibers.k1 / solid.E = {ratio:.3g} with the sharp tension switch: Newton "
            f"stalls above k1/E ~ {SHARP_SWITCH_MAX_K1_PER_E:g} (the stability catalogue, k1/E = "
            f"1000: 11 iterations per step, steps shrinking to 0.5 us); set fibers.switch_delta = "
            f"1e-3 or 1e-2 (it then runs; 1e-2 moves Fig. 3's velocity by +3 %)")


def contact_line_warning(scene) -> str | None:
    """A warning, said before any compute, when a droplet on a deformable wall is meshed coarser
    than its contact lines need: to move at all (they pin), and for a converged velocity."""
    if not (scene.uses("solid") and scene.uses("wetting")):
        return None
    eps, h, good = scene["numerics"]["eps"], scene.mesh_sizes()["h_contact_line"], converged_h(scene)
    if h <= good * (1 + 1e-12):
        return None
    fix = f"set numerics.h_contact_line = {good:.3g} (with a droplet.path to cover)"
    if h > eps / PINNING_POINTS_PER_EPS * (1 + 1e-12):
        return (f"warning: h = eps/{eps / h:.3g} at the contact lines: on a deformable wall the "
                f"contact lines pin on meshes coarser than eps/{PINNING_POINTS_PER_EPS:g}, and "
                f"the droplet's velocity is wrong; {fix}")
    return (f"warning: h = {h * 1e6:.3g} um = eps/{eps / h:.3g} at the contact lines: they "
            f"move, but the droplet's velocity converges only for h <= eps/"
            f"{CONVERGED_POINTS_PER_EPS:g} and <= {DIFFUSION_LENGTHS_PER_H:g} sqrt(M eta1), here "
            f"{good * 1e6:.3g} um (Fig. 3: -32 % at eps/3, eps = 20 um; -14 % at eps/4.5, "
            f"eps = 40 um); {fix}")


def _claim_folder(out, overwrite: bool) -> None:
    """Stop before any compute if `out` holds a run, unless asked to replace it: then the old run
    is moved aside to `out`.previous (rank 0), whole until the user removes it. Rank 0 decides
    for all: another rank looking later would see the new run's first files."""
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    held = comm.bcast(held_run(out) if comm.rank == 0 else None, root=0)
    if held is None:
        return
    if not overwrite:
        raise SceneError(f"{out} holds a run ({held}): --restart {out} goes on from it, "
                         f"--overwrite replaces it (keeping it as {out}.previous), or give "
                         "another --out")
    if comm.rank == 0:
        print(f"fibrotaxis: the run in {out} ({held}) moved to {move_aside(out)}", flush=True)
    comm.barrier()


def cmd_run(args) -> int:
    if args.restart:
        return _restart(args)
    if args.scene is None:
        raise SceneError("give a scene, or --restart DIR")
    if args.checkpoint_every is not None:
        args.overrides.append(f"outputs.checkpoint_every={args.checkpoint_every}")
    scene = _load(args)
    from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
    from fibrotaxis.run import output
    from fibrotaxis.parameters import dimensionless
    from fibrotaxis.run.driver import OutputFailure, run_scene
    out = args.out or f"results/{scene.name}"
    _claim_folder(out, args.overwrite)
    output.say(f"scene {scene.name}: physics {', '.join(scene.physics)}\n"
               + dimensionless(scene).describe())
    unresolved = scene["scene"]["unresolved"] and f"note: {scene['scene']['unresolved']}"
    for warning in (unresolved, contact_line_warning(scene), stiff_fiber_warning(scene),
                    dissolution.warning(scene)):
        if warning:
            output.say(warning)
    try:
        summary = run_scene(scene, out, args.t_end, max_wall_s=args.max_wall)
    except OutputFailure as err:
        return _error(err, 3)
    return _report(scene, summary, out)


def _restart(args) -> int:
    """`run --restart DIR`: the run in DIR continued; its scene is DIR/scene.toml, unchanged."""
    given = [flag for flag, value in (("SCENE", args.scene), ("--set", args.overrides),
                                      ("--resolution", args.resolution), ("--out", args.out),
                                      ("--with", args.add), ("--without", args.remove),
                                      ("--checkpoint-every", args.checkpoint_every),
                                      ("--overwrite", args.overwrite)) if value]
    if given:
        raise SceneError(f"--restart continues the run as it was set up: {', '.join(given)} "
                         "cannot be given with it (only --t-end and --max-wall)")
    from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
    from fibrotaxis.run.checkpoint import CheckpointError
    from fibrotaxis.run.driver import OutputFailure, resume
    try:
        summary = resume(args.restart, args.t_end, max_wall_s=args.max_wall)
    except CheckpointError as err:
        raise SceneError(str(err)) from None
    except OutputFailure as err:
        return _error(err, 3)
    return _report(load(f"{args.restart}/scene.toml"), summary, args.restart)


def _report(scene, summary: dict, out) -> int:
    """The closing lines of a run; exit status 0 when it completed."""
    from fibrotaxis.run import output
    ended = f" ({summary['ended']})" if summary.get("ended") else ""
    output.say(f"scene {scene.name}: {summary['status']}{ended}; {summary['steps']} steps, "
               f"{summary['newton_iterations']} Newton iterations"
               + (f" (+{summary['newton_iterations_rejected']} in attempts redone)"
                  if summary.get("newton_iterations_rejected") else "")
               + f", {summary['wall_s']:.0f} s wall, "
               f"{summary['dofs']} dofs")
    if "drag_N_per_m" in summary:
        tip, force = ([summary[k] for k in keys] for keys in
                      (("ux_A_m", "uy_A_m"), ("drag_N_per_m", "lift_N_per_m")))
        output.say(f"  tip displacement u(A) = {'-' if None in tip else f'({tip[0]:.6g}, {tip[1]:.6g}) m'}"
                   f"; drag, lift {'-' if None in force else f'{force[0]:.6g}, {force[1]:.6g} N/m'}")
    elif "velocity_um_per_s" in summary:
        output.say(f"  droplet velocity {summary['velocity_um_per_s']:+.4g} um/s over the last half of "
                   f"{summary['t_end_s']:.4g} s; mass drift {summary['mass_drift_rel']:.2e}, largest "
                   f"energy rise {summary['energy_increase_max']:.2e}")
    output.say(f"  {out}/summary.json, timeseries.csv, fields-all.xdmf, *.png")
    return 0 if summary["status"] == "completed" else 1


def cmd_plot(args) -> int:
    from fibrotaxis.analysis.pictures import plot_run
    for folder in args.folders:
        try:
            drawn = plot_run(folder)
        except FileNotFoundError as err:
            raise SceneError(str(err)) from None
        print(f"{folder}: " + (", ".join(p.name for p in drawn) or "nothing to draw (no steps)"))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="fibrotaxis", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("scenes", help="list the built-in scenes").set_defaults(func=cmd_scenes)
    p = sub.add_parser("params", help="print the dimensionless numbers of a scene")
    _scene_args(p)
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.set_defaults(func=cmd_params)
    p = sub.add_parser("mesh", help="build a scene's mesh; write XDMF with tags and a PNG")
    _scene_args(p)
    p.add_argument("--out", required=True, help="output folder")
    _overwrite_arg(p)
    p.set_defaults(func=cmd_mesh)
    p = sub.add_parser("run", help="run a scene; write summary, time series, fields, pictures")
    _scene_args(p, optional=True)
    p.add_argument("--out", help="output folder (default results/SCENE)")
    p.add_argument("--t-end", type=positive("seconds"), help="end time [s] (default "
                   "numerics.t_end; with --restart the run's own)")
    p.add_argument("--checkpoint-every", type=positive_int("accepted steps"), metavar="N",
                   help="a checkpoint every N accepted steps (outputs.checkpoint_every)")
    p.add_argument("--max-wall", type=positive("seconds of wall time"), metavar="SECONDS",
                   help="stop after the step that passes this much wall time, a checkpoint "
                   "written (exit status 1; --restart goes on)")
    p.add_argument("--restart", metavar="DIR",
                   help="continue the run in DIR from its last checkpoint, writing into DIR")
    _overwrite_arg(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("plot", help="redraw the pictures of run folders from their files "
                       "(no dolfinx needed): history.png, droplet.png")
    p.add_argument("folders", nargs="+", metavar="DIR", help="run output folder")
    p.set_defaults(func=cmd_plot)
    return parser


def _overwrite_arg(p) -> None:
    p.add_argument("--overwrite", action="store_true",
                   help="replace the run the output folder holds (it is moved to DIR.previous)")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except SceneError as err:
        return _error(err, 2)


def _error(err, status: int) -> int:
    from mpi4py import MPI
    if MPI.COMM_WORLD.rank == 0:
        print(f"fibrotaxis: error: {err}", file=sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
