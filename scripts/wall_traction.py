"""The force the fluid exerts on the solid surface, node by node, at a run's last checkpoint:
how the contact line's pull is spread along the surface.

    python scripts/wall_traction.py RUN [--x 280e-6 330e-6] [--share 0.5] [--out DIR]
    python scripts/wall_traction.py --scene static_wetting [--set KEY=VALUE ...] --t-end T --out DIR

RUN is a run folder (its last checkpoint is read); with --scene the scene is first run to
--t-end into DIR/run. Writes DIR/wall_traction.csv (x and the two force components at every
velocity node of the fluid–solid interface, reference position, N/m per node) and prints,
over the window --x (default: the whole surface), the total vertical force and the shortest
stretch of nodes that carries --share of it (its length, node to node, and where it starts). A
diffuse interface of width ε spreads the pull over about ε; a stretch that shrinks with the
mesh is a load at the mesh's scale (docs/studies/contact-lines.md, "P3 at the tip").
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import scene as sc
from fibrotaxis.analysis import observables as O
from fibrotaxis.problem.boundary import fluid_solid_interface
from fibrotaxis.run.driver import restored, run_scene


def forces(problem) -> tuple[np.ndarray, np.ndarray]:
    """(x [m], force [N/m]) at the interface's velocity nodes, sorted by x, on every rank."""
    X, f = O.nodal_wall_forces(problem, fluid_solid_interface(problem))
    d = problem.dimless
    rows = np.column_stack([X[:, 0] * d.length, f * d.stress * d.length])
    rows = np.vstack(problem.mesh.comm.allgather(rows))
    rows = rows[np.argsort(rows[:, 0])]
    return rows[:, 0], rows[:, 1:]


def concentration(x, fy, window, share) -> tuple[float, float, float]:
    """(total vertical force in the window, the length of the shortest stretch of nodes that
    carries `share` of it, where that stretch starts)."""
    inside = (x >= window[0]) & (x <= window[1])
    x, fy = x[inside], fy[inside]
    total = float(fy.sum())
    before = np.concatenate([[0.0], np.cumsum(fy)])
    best = (x[-1] - x[0], x[0])
    for i in range(len(x)):
        held = np.flatnonzero((before[i + 1:] - before[i]) / total >= share)
        if held.size:
            best = min(best, (x[i + held[0]] - x[i], x[i]))
    return total, float(best[0]), float(best[1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", nargs="?", type=Path, help="run folder (with a checkpoint)")
    ap.add_argument("--scene", help="run this scene first, into OUT/run")
    ap.add_argument("--set", action="append", default=[], dest="overrides", metavar="KEY=VALUE")
    ap.add_argument("--t-end", type=float, help="with --scene: its end time [s]")
    ap.add_argument("--x", nargs=2, type=float, metavar=("FROM", "TO"), help="window [m]")
    ap.add_argument("--share", type=float, default=0.5,
                    help="the share of the window's vertical force the stretch carries")
    ap.add_argument("--out", type=Path, default=Path("results/wall_traction"))
    args = ap.parse_args(argv)
    if (args.run is None) == (args.scene is None):
        ap.error("give a run folder or --scene (not both)")
    run = args.run
    if args.scene:
        run = args.out / "run"
        run_scene(sc.load(args.scene, args.overrides), run, args.t_end, progress=False)
    x, f = forces(restored(run))
    window = args.x or (x[0], x[-1])
    total, length, start = concentration(x, f[:, 1], window, args.share)
    if MPI.COMM_WORLD.rank == 0:
        args.out.mkdir(parents=True, exist_ok=True)
        with open(args.out / "wall_traction.csv", "w", newline="") as out:
            w = csv.writer(out)
            w.writerow(["x_m", "fx_N_per_m", "fy_N_per_m"])
            w.writerows(np.column_stack([x, f]).tolist())
        print(f"{run}: vertical force on the surface over x = {window[0] * 1e6:.1f}-"
              f"{window[1] * 1e6:.1f} um: {total:.4g} N/m; {args.share:.0%} of it within "
              f"{length * 1e6:.2f} um from x = {start * 1e6:.2f} um")
        print(f"{args.out / 'wall_traction.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
