"""Fig. 2: 3D fibrotaxis, a droplet (θ = 120°) on a fiber-reinforced prism (β = 60°).

    python scripts/fig2.py [--eps 20e-6] [--resolution coarse] [--out results/fig2] [--quick]
                           [--whole] [--run [--t-end 1.38] [--ranks K]]

Prints the scene's dimensionless numbers against the caption's, builds the 3D mesh and the
problem at the requested setting and reports their size and the memory its solver needs (the
scene's: GMRES with the nested Schur complements, no LU). The run is on the half domain
z <= box[2]/2 (geometry.half_domain: half the dofs, the same solution as the whole box to the
Newton tolerance, docs/numerics.md) unless --whole. Even the coarsest setting (eps = 80 um,
h = eps/2: 170k dofs on the half domain) takes 2.2 GB and 120 s per start-up step (4-5 Newton
iterations) on one core, 65 s on two ranks (LU: 6.4 GB, 181 s; docs/results.md), and its
contact lines pin; the smallest that moves is the medium mesh with the cap's band alone
(--resolution medium --set 'droplet.path=[]': 363k dofs; its first steps take the scene's 100 us
once the interpolated cap is relaxed, numerics.initial_relaxation: docs/results.md, "Fig. 2 on
two ranks here"). So the run is made only
with --run (a bigger machine, --ranks K, or a cluster: docs/figures.md, "Fig. 2 on a SLURM
cluster"); it then reports the direction and the two ridges, and rerunning the same command
resumes a run that was stopped. --quick: the coarsest setting, no run.
"""

import sys

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import reproduce as R

#: the measured points, the coarsest setting's half domain on one rank: 169,920 dofs, peak
#: 2.20 GB without LU (2026-12-21), 6.36 GB with LU (2026-12-18)
DOFS, GB, LU_GB = 169_920, 2.20, 6.36
COARSEST_EPS = 80e-6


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
    run = R.execute_one(plan, args.jobs)
    s, series = run.summary, run.series()
    v, uy_L, uy_R = s["velocity_um_per_s"], series["uy_L_um"][-1], series["uy_R_um"][-1]
    lines += [("direction", "+x" if v > 0 else "-x", paper["direction"], v > 0),
              ("u_y(L) / u_y(R) at the end", f"{uy_L / uy_R:.3g}", paper["ridges"], uy_L > uy_R),
              ("symmetry about the mid-plane", "half domain" if not args.whole else
               "mirrored mesh", paper["symmetry"])]
    R.compare(f"fig2_3d ({run.status}; t = {s['t_end_s']:.3g} s, {s['dofs']} dofs)", lines,
              args.out, run)
    return 0


if __name__ == "__main__":
    sys.exit(main())
