"""Cost of the rigid-wall droplet (fluid blocks only) at two resolutions.

    .venv/bin/python scripts/bench_rigid_droplet.py [--time 10] [--resolutions coarse medium]

Prints dofs, Newton iterations per step, seconds per step split into residual + Jacobian
assembly, LU factorisation (MUMPS numeric + symbolic) and the rest (triangular solves, line
search, Python), and the peak resident memory of the process.
"""

import argparse
import resource
import time

from petsc4py import PETSc

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import fluid_verification as FV
from fibrotaxis.output import say
from fibrotaxis.stepping import march

EVENTS = {"assembly": ("SNESFunctionEval", "SNESJacobianEval"),
          "factorisation": ("MatLUFactorNum", "MatLUFactorSym")}


def seconds(names):
    return sum(PETSc.Log.Event(n).getPerfInfo()["time"] for n in names)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--time", type=float, default=10.0, help="simulated time [eta1 R / gamma]")
    parser.add_argument("--resolutions", nargs="*", default=["coarse", "medium"])
    args = parser.parse_args()
    PETSc.Log.begin()
    say(f"{'resolution':<10} {'dofs':>8} {'steps':>5} {'Newton/step':>11} {'s/step':>7} "
        f"{'assembly':>9} {'LU':>7} {'other':>7} {'peak RSS/GiB':>12}")
    for res in args.resolutions:
        # started 15 deg away from equilibrium, as the droplets of the figures are
        model = FV.build("rigid_droplet", dict(FV.FAST, **{"numerics.resolution": res,
                                                            "droplet.theta0_deg": 90.0}))
        model.set_initial_state()
        before = {k: seconds(v) for k, v in EVENTS.items()}
        t0 = time.perf_counter()
        report = march(model, args.time, model.dimless.scaled["dt"])
        n = report.steps
        wall = (time.perf_counter() - t0) / n
        parts = {k: (seconds(v) - before[k]) / n for k, v in EVENTS.items()}
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
        say(f"{res:<10} {model.W.dofmap.index_map.size_global:8d} {n:5d} "
            f"{report.newton_iterations / n:11.2f} {wall:7.3f} {parts['assembly']:9.3f} "
            f"{parts['factorisation']:7.3f} {wall - sum(parts.values()):7.3f} {rss:12.2f}"
            f"   (rejected {report.rejected}; first step includes the JIT)")


if __name__ == "__main__":
    main()
