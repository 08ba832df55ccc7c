"""Cost of a scene at two resolutions: the rigid-wall droplet (fluid blocks only), Fig. 3 or
Fig. 2 in 3D.

    .venv/bin/python scripts/benchmark.py [--scene rigid_droplet|fig3|fig2_3d] [--time 10]
        [--resolutions coarse medium] [--ordering N] [--set key=value ...] [--out DIR]

Prints the BLAS the process loaded, the MUMPS ordering asked for (ICNTL(7)) and the MPI ranks,
then per resolution: dofs, steps, Newton iterations and LU factorisations per step, the
ordering MUMPS used (INFOG(7): it falls back when a library is missing; "-" for an iterative
solver without one), Krylov iterations per Newton iteration (1 with LU), seconds per step
split into residual + Jacobian assembly, the linear solves (of which LU factorisation, MUMPS
numeric + symbolic) and the rest (line search, diagnostics, Python), the peak resident memory
of the process and the droplet velocity over the last half of the run (with --out, also
as DIR/benchmark.csv). With
`--set numerics.linear_solver=fieldsplit` the blocks' approximations of their Schur
complements are used as in a run. Another BLAS for one run:
LD_PRELOAD=/usr/lib/x86_64-linux-gnu/blas/libblas.so.3 (Debian's reference BLAS) or
.../openblas-serial/libblas.so.3. Defaults: fig3 with eps = 40 um and a fixed 5 ms step
(the CI runs' settings), the rigid droplet with a fast mobility (Pe ~ 9) started 15 deg off
equilibrium, Fig. 2 at its coarsest setting (eps = 80 um) on the half domain with its own
solver (no LU; `--time 0.061`: the three start-up steps to 0.3 ms).
"""

import argparse
import resource
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import problem as P, scene as sc
from fibrotaxis.analysis import observables as O
from fibrotaxis.run.output import blas_library, say
from fibrotaxis.time.stepping import march

from convergence import write_csv

EVENTS = {"assembly": ("SNESFunctionEval", "SNESJacobianEval"), "linear": ("KSPSolve",),
          "factorisation": ("MatLUFactorNum", "MatLUFactorSym")}
DEFAULTS = {"rigid_droplet": ["numerics.M=2e-9", "numerics.dt=5e-3", "droplet.theta0_deg=90",
                              "numerics.time_stepping=fixed"],
            # the fine band over the droplet's path, on which docs/studies/cost.md's tables were
            # measured (--set numerics.follow_interface=true: the scene's default band)
            "fig3": ["numerics.eps=40e-6", "numerics.dt=5e-3", "numerics.time_stepping=fixed",
                     "numerics.follow_interface=false"],
            "fig2_3d": ["numerics.eps=80e-6", "geometry.half_domain=true", "numerics.dt=5e-3",
                        "numerics.time_stepping=fixed"]}


def seconds(names):
    return sum(PETSc.Log.Event(n).getPerfInfo()["time"] for n in names)


def factorisations() -> int:
    return PETSc.Log.Event("MatLUFactorNum").getPerfInfo()["count"]


#: MUMPS' orderings (ICNTL(7), INFOG(7))
ORDERINGS = {0: "AMD", 2: "AMF", 3: "SCOTCH", 4: "PORD", 5: "METIS", 6: "QAMD", 7: "auto"}


def used_ordering(solver) -> int | None:
    """The ordering MUMPS' analysis used (INFOG(7)) in the solver's last factorisation (None
    when the solver is not one LU)."""
    pc = solver.snes.getKSP().getPC()
    return pc.getFactorMatrix().getMumpsInfog(7) if pc.getType() == "lu" else None


def measure(args, res: str) -> dict:
    """One resolution's run for --time: its row of the table (costs per step)."""
    s = sc.load(args.scene, DEFAULTS[args.scene] + args.overrides + [f"numerics.resolution={res}"])
    problem = P.build(s)
    d = problem.dimless
    P.set_initial_state(problem)
    options = P.newton_options(s, problem.schur_approximations())
    options.petsc["mat_mumps_icntl_7"] = args.ordering
    solver = P.newton_solver(problem, options)
    track = []
    before = {k: seconds(v) for k, v in EVENTS.items()}
    lu_before = factorisations()
    t0 = time.perf_counter()

    def progress(result, step):
        track.append((problem.ga.t, O.centroid(problem)[0]))
        say(f"  step {len(track)}: t = {problem.ga.t * d.time:.4g} s, dt = "
            f"{step.dt * d.time:.3g} s, {result.iterations} Newton iterations, "
            f"{solver.linear_iterations} Krylov iterations so far, "
            f"{time.perf_counter() - t0:.0f} s")

    report = march(problem.ga, solver, args.time, P.time_policy(problem), on_step=progress)
    n = report.steps
    wall = (time.perf_counter() - t0) / n
    parts = {k: (seconds(v) - before[k]) / n for k, v in EVENTS.items()}
    t, x = np.array(track).T
    late = t >= t[-1] / 2
    # a velocity needs two steps in the last half of the run
    velocity = (np.polyfit(t[late], x[late], 1)[0] * d.velocity * 1e6 if late.sum() > 1
                else float("nan"))
    return {"resolution": res, "dofs": problem.dofs, "steps": n,
            "newton_per_step": report.newton_iterations / n,
            "lu_per_step": (factorisations() - lu_before) / n,
            "ordering": ORDERINGS.get(used_ordering(solver), "-"),
            "krylov_per_newton": solver.linear_iterations / report.newton_iterations,
            "s_per_step": wall, "assembly_s": parts["assembly"], "linear_s": parts["linear"],
            "factorisation_s": parts["factorisation"],
            "other_s": wall - parts["assembly"] - parts["linear"],
            "peak_rss_gib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20,
            "velocity_um_per_s": velocity, "rejected": report.rejected,
            "halvings": solver.halvings}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", default="fig3", choices=sorted(DEFAULTS))
    parser.add_argument("--time", type=float, default=10.0, help="simulated time [eta1 R / gamma]")
    parser.add_argument("--resolutions", nargs="*", default=["coarse", "medium"])
    parser.add_argument("--ordering", type=int, default=7, choices=sorted(ORDERINGS),
                        help="MUMPS ICNTL(7): " + ", ".join(f"{k} {v}" for k, v in ORDERINGS.items())
                        + " (default 7: MUMPS chooses)")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--out", type=Path, help="also write the table to OUT/benchmark.csv")
    args = parser.parse_args()
    PETSc.Log.begin()
    say(f"{args.scene}: {' '.join(DEFAULTS[args.scene] + args.overrides)}, {args.time:g} time units")
    say(f"BLAS {blas_library()}; MUMPS ordering asked ICNTL(7) = {args.ordering} "
        f"({ORDERINGS[args.ordering]}); {MPI.COMM_WORLD.size} MPI rank(s)")
    say(f"{'resolution':<10} {'dofs':>8} {'steps':>5} {'Newton/step':>11} {'LU/step':>7} "
        f"{'ordering':>8} {'KSP/Newton':>10} "
        f"{'s/step':>7} {'assembly':>9} {'linear':>7} {'of it LU':>8} {'other':>7} "
        f"{'peak RSS/GiB':>12} {'v/(um/s)':>9}")
    rows = []
    for res in args.resolutions:
        r = measure(args, res)
        rows.append(r)
        say(f"{res:<10} {r['dofs']:8d} {r['steps']:5d} {r['newton_per_step']:11.2f} "
            f"{r['lu_per_step']:7.2f} {r['ordering']:>8} {r['krylov_per_newton']:10.1f} "
            f"{r['s_per_step']:7.3f} {r['assembly_s']:9.3f} {r['linear_s']:7.3f} "
            f"{r['factorisation_s']:8.3f} {r['other_s']:7.3f} {r['peak_rss_gib']:12.2f} "
            f"{r['velocity_um_per_s']:9.3g}   (rejected {r['rejected']}; Newton steps halved by "
            f"the step limit {r['halvings']}; the first step includes the JIT)")
    if args.out is not None and MPI.COMM_WORLD.rank == 0:
        args.out.mkdir(parents=True, exist_ok=True)
        write_csv(args.out / "benchmark.csv", rows)


if __name__ == "__main__":
    main()
