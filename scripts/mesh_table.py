"""Mesh sizes and build times of every built-in scene at each resolution preset.

    .venv/bin/python scripts/mesh_table.py [--resolutions coarse medium] [--scenes fig3 fig6a]

The cost of a run scales with these counts: use it to choose a resolution before running.
"""

import argparse
import time

from mpi4py import MPI

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import scene
from fibrotaxis.problem.mesh import build_mesh
from fibrotaxis.run.output import say
from fibrotaxis.parameters import dimensionless


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenes", nargs="*", default=scene.builtin_names())
    parser.add_argument("--resolutions", nargs="*", default=["coarse", "medium"],
                        choices=list(scene.RESOLUTIONS))
    args = parser.parse_args()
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
            say(f"{name:<16} {res:<10} {h * 1e6:7.3g} {s['numerics']['eps'] / h:6.2g} "
                f"{top.index_map(md.dim).size_global:9d} {top.index_map(0).size_global:9d} "
                f"{wall:8.2f}")


if __name__ == "__main__":
    main()
