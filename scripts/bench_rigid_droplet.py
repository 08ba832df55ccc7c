"""Cost of the rigid-wall droplet (fluid blocks only) at two resolutions.

    .venv/bin/python scripts/bench_rigid_droplet.py [--steps 10] [--resolutions coarse medium]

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

EVENTS = {"assembly": ("SNESFunctionEval", "SNESJacobianEval"),
          "factorisation": ("MatLUFactorNum", "MatLUFactorSym")}


def seconds(names):
    return sum(PETSc.Log.Event(n).getPerfInfo()["time"] for n in names)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--resolutions", nargs="*", default=["coarse", "medium"])
    args = parser.parse_args()
    PETSc.Log.begin()
    say(f"{'resolution':<10} {'dofs':>8} {'steps':>5} {'Newton/step':>11} {'s/step':>7} "
        f"{'assembly':>9} {'LU':>7} {'other':>7} {'peak RSS/GiB':>12}")
    for res in args.resolutions:
        model = FV.build("rigid_droplet", dict(FV.FAST, **{"numerics.resolution": res}))
        model.set_initial_state()
        model.step()                                   # JIT and the start-up step, not timed
        before = {k: seconds(v) for k, v in EVENTS.items()}
        t0, its = time.perf_counter(), 0
        for _ in range(args.steps):
            its += model.step().iterations
        wall = (time.perf_counter() - t0) / args.steps
        parts = {k: (seconds(v) - before[k]) / args.steps for k, v in EVENTS.items()}
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
        say(f"{res:<10} {model.W.dofmap.index_map.size_global:8d} {args.steps:5d} "
            f"{its / args.steps:11.2f} {wall:7.3f} {parts['assembly']:9.3f} "
            f"{parts['factorisation']:7.3f} {wall - sum(parts.values()):7.3f} {rss:12.2f}")


if __name__ == "__main__":
    main()
