"""Mesh sizes and build times of every built-in scene at each resolution preset.

    .venv/bin/python scripts/mesh_table.py [--resolutions coarse medium] [--scenes fig3 fig6a]
        [--out DIR]

The cost of a run scales with these counts: use it to choose a resolution before running.
--out: the table also as DIR/mesh_table.csv.
"""

import argparse
import time
from pathlib import Path

from mpi4py import MPI

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import scene
from fibrotaxis.problem.mesh import build_mesh
from fibrotaxis.run.output import say
from fibrotaxis.parameters import dimensionless

from convergence import write_csv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", nargs="*", default=scene.builtin_names())
    parser.add_argument("--resolutions", nargs="*", default=["coarse", "medium"],
                        choices=list(scene.RESOLUTIONS))
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    rows = []
    say(f"{'scene':<16} {'resolution':<10} {'h/um':>7} {'eps/h':>6} {'cells':>9} {'vertices':>9} "
        f"{'build/s':>8}")
    for name in args.scenes:
        for res in args.resolutions:
            s = scene.load(name, {"numerics.resolution": res})
            t0 = time.perf_counter()
            md = build_mesh(s, dimensionless(s).length, MPI.COMM_WORLD)
            wall = time.perf_counter() - t0
            top = md.mesh.topology
            h = s.mesh_sizes()["h_interface"]
            rows.append({"scene": name, "resolution": res, "h_um": h * 1e6,
                         "eps_over_h": s["numerics"]["eps"] / h,
                         "cells": top.index_map(md.dim).size_global,
                         "vertices": top.index_map(0).size_global, "build_s": wall})
            say(f"{name:<16} {res:<10} {h * 1e6:7.3g} {s['numerics']['eps'] / h:6.2g} "
                f"{rows[-1]['cells']:9d} {rows[-1]['vertices']:9d} {wall:8.2f}")
    if args.out is not None and MPI.COMM_WORLD.rank == 0:
        args.out.mkdir(parents=True, exist_ok=True)
        write_csv(args.out / "mesh_table.csv", rows)


if __name__ == "__main__":
    main()
