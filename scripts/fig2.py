"""Fig. 2: 3D fibrotaxis, a droplet (θ = 120°) on a fiber-reinforced prism (β = 60°).

    python scripts/fig2.py [--eps 20e-6] [--resolution coarse] [--out results/fig2] [--quick]
                           [--whole] [--run [--t-end 1.38] [--ranks K]]

Prints the scene's dimensionless numbers against the caption's, builds the 3D mesh and the
problem at the requested setting and reports their size and the memory its solver needs (the
scene's: GMRES with the nested Schur complements, no LU). The run is on the half domain
z <= box[2]/2 (geometry.half_domain: half the dofs, the same solution as the whole box to the
Newton tolerance, docs/numerics.md) unless --whole. Even the coarsest setting (eps = 80 um,
h = eps/2: 170k dofs on the half domain) takes 2.2 GB and 120 s per start-up step (4-5 Newton
iterations) on one core, 65 s on two ranks (LU: 6.4 GB, 181 s; docs/studies/3d.md), and its
contact lines pin; the smallest that moves is the medium mesh with the cap's band alone
(--resolution medium --set 'droplet.path=[]': 363k dofs; its first steps take the scene's 100 us
once the interpolated cap is relaxed, numerics.initial_relaxation:
docs/studies/3d.md#fig-2-on-two-ranks-here). And at eps = 80 um the droplet dissolves (the Cahn-Hilliard shrinkage,
fibrotaxis.parameters.dissolution: in this box, to leading order in Cn, it has no rest state above
eps = 75 um; it loses 13 % of its volume at the paper's 20 um), receding on the right, where
its ridge pins it least: it moves -x there, which is not fibrotaxis (docs/results.md#fig-2-3d). So the
run is made only with --run (a bigger machine, --ranks K, or a cluster: docs/figures.md,
"Fig. 2 on a SLURM cluster"); it then reports the direction, the two ridges, the velocity
against the 2D section at the same setting (Fig. 3's 2D layer with Fig. 2's parameters, run
first: seconds to minutes) and the liquid volume kept, and rerunning the same command resumes
a run that was stopped. --quick: the coarsest setting, no run.
"""

import argparse
import json
import sys

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis.studies import reproduce as R

#: the measured points, the coarsest setting's half domain on one rank: 169,920 dofs, peak
#: 2.20 GB without LU (2026-12-21), 6.36 GB with LU (2026-12-18)
DOFS, GB, LU_GB = 169_920, 2.20, 6.36
COARSEST_EPS = 80e-6
#: what the 2D section takes of the 3D scene as run, over Fig. 3's 2D layer scene: the
#: physics, the box's x-y section, the interface width, the mesh and the time stepping
SECTION_KEYS = {"fluid": None, "solid": None, "fibers": None, "wetting": None, "droplet": None,
                "geometry": ("solid_thickness",),
                "numerics": ("eps", "M", "resolution", "dt", "time_tolerance")}


def section_plan(args, scene):
    """The 3D scene's mid-plane section as a 2D run (Fig. 3's scene with Fig. 2's keys), at the
    same ε, mesh and time tolerance: the 2D velocity the 3D one is held against."""
    sets = [f"geometry.box={json.dumps(list(scene['geometry']['box'][:2]))}"]
    for section, keys in SECTION_KEYS.items():
        for key, value in scene[section].items():
            if value is not None and (keys is None or key in keys):
                sets.append(f"{section}.{key}={json.dumps(value)}")
    section = argparse.Namespace(**{**vars(args), "overrides": sets, "ranks": 1, "add": [],
                                    "remove": [], "grid": [], "out": args.out / "section_2d",
                                    "t_end": args.t_end or scene["numerics"]["t_end"]})
    return R.plan(section, "fig3")


def main(argv=None) -> int:
    p = R.parser("fig2", __doc__, follow=False)
    p.set_defaults(resolution="coarse")
    p.add_argument("--run", action="store_true", help="make the 3D run (hours even at the "
                   "coarsest setting: see the module's doc)")
    p.add_argument("--whole", action="store_true",
                   help="the whole box instead of the half domain (twice the dofs, same answer)")
    args = p.parse_args(argv)
    if not args.whole:
        args.overrides = ["geometry.half_domain=true"] + list(args.overrides)
    if args.quick:
        args.eps = args.eps or COARSEST_EPS
    plan = R.plan(args, "fig2_3d")
    scene = plan.scenes["base"]
    from fibrotaxis.parameters import dimensionless
    numbers = dimensionless(scene).eight()
    paper = R.PAPER["fig2_3d"]
    lines = [(name, f"{numbers[name]:.5g}", printed, R.printed_agrees(numbers[name], printed))
             for name, printed in paper["numbers"].items()]
    from fibrotaxis.parameters import dissolution
    rest, shrink = dissolution.shrinkage(scene), dissolution.warning(scene)
    if shrink:   # a droplet that dissolves recedes where it is least pinned: no fibrotaxis
        R.say(shrink)
    from fibrotaxis.problem import build
    problem = build(scene)
    mesh = problem.mesh
    cells = mesh.topology.index_map(3).size_global
    R.say(f"fig2_3d at eps = {scene['numerics']['eps'] * 1e6:g} um, {scene['numerics']['resolution']}: "
          f"{cells} cells, {problem.dofs} dofs")
    if not args.run:
        # the iterative solver's memory grows as N, LU's fill in 3D about as N^(4/3) (nested
        # dissection): the measured points scaled
        ratio = problem.dofs / DOFS
        solver = scene["numerics"]["linear_solver"]
        measured, growth = (GB, 1.0) if solver == "fieldsplit" else (LU_GB, 4 / 3)
        R.say(f"not run: the {solver} solver needs about {measured * ratio ** growth:.2g} GB "
              f"here (measured: {measured:g} GB at {DOFS} dofs); pass --run on a machine "
              f"that has it")
        lines += [(claim, "not run", paper[claim]) for claim in ("direction", "ridges", "symmetry")]
        R.compare("fig2_3d (not run: the mesh and the numbers only)", lines, args.out)
        return 0
    section = R.execute_one(section_plan(args, scene), args.jobs)   # seconds to minutes
    run = R.execute_one(plan, args.jobs)
    s, series = run.summary, run.series()
    v, uy_L, uy_R = s["velocity_um_per_s"], series["uy_L_um"][-1], series["uy_R_um"][-1]
    v2 = section.summary["velocity_um_per_s"]
    lines += [("direction", "+x" if v > 0 else "-x", paper["direction"], v > 0),
              ("v against the 2D section (same eps, h)",
               f"{v:.3g} um/s, 2D {v2:.3g} um/s ({R.ratio_percent(v, v2):+.0f} %)",
               "(the paper gives no number)"),
              ("u_y(L), u_y(R) at the end", f"{uy_L:.3g}, {uy_R:.3g} um", paper["ridges"],
               uy_L > uy_R),
              ("liquid volume at the end / at the start",
               f"{series['liquid_volume_rel'][-1]:.3g}", "predicted at rest: " +
               ("0 (it dissolves)" if rest.dissolves else f"{1 - rest.loss:.3g}")),
              ("symmetry about the mid-plane", "half domain" if not args.whole else
               "mirrored mesh", paper["symmetry"])]
    R.compare(f"fig2_3d ({run.status}; t = {s['t_end_s']:.3g} s, {s['dofs']} dofs)", lines,
              args.out, run)
    return 0


if __name__ == "__main__":
    sys.exit(main())
