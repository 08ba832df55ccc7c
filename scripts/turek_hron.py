"""The Turek–Hron benchmark (CFD1, CSM1, FSI1): our values against the references, and the mesh
study behind the tests' tolerances.

    .venv/bin/python scripts/turek_hron.py [--cases cfd1 csm1 fsi1] [--levels 2 3 4.5 6.75]
        [--table-level 3] [--out results/turek_hron]

A level n meshes the cylinder and the flag with h = (flag thickness)/n (the presets: coarse 2,
medium 3, fine 4.5; ratio 1.5). Every run is a steady solve (`fibrotaxis run` on the scene
with numerics.h_interface set), written to OUT/CASE/hN. Prints the table at --table-level
(case, quantity, ours, reference, relative error, dofs, steps / Newton iterations, wall time)
and then, per case, every quantity on every level.
"""

import argparse
import json

from mpi4py import MPI

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import scene as sc
from fibrotaxis.verification.benchmarks import TUREK_HRON
from fibrotaxis.run.output import say
from fibrotaxis.run.driver import run_scene


def run(case: str, level: float, out: str) -> dict:
    name = f"turek_hron_{case}"
    base = sc.load(name)
    h = base["geometry"]["flag_size"][1] / level
    s = base.with_overrides({"numerics.h_interface": h, "outputs.fields": False,
                             "outputs.pictures": False})
    summary = run_scene(s, f"{out}/{case}/h{level:g}", progress=False)
    if summary["status"] != "completed":
        raise SystemExit(f"{name} at level {level:g}: {summary['status']}")
    return summary


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", nargs="+", default=["cfd1", "csm1", "fsi1"])
    p.add_argument("--levels", nargs="+", type=float, default=[2.0, 3.0, 4.5, 6.75])
    p.add_argument("--table-level", type=float, default=3.0)
    p.add_argument("--out", default="results/turek_hron")
    args = p.parse_args()
    levels = sorted(set(args.levels) | {args.table_level})
    results = {case: {lv: run(case, lv, args.out) for lv in levels} for case in args.cases}

    say(f"\nTurek-Hron, steady solves, h = flag thickness / {args.table_level:g} at cylinder and flag")
    say(f"{'case':<6} {'quantity':<14} {'ours':>12} {'reference':>12} {'rel. error':>11} "
        f"{'dofs':>8} {'steps/Newton':>13} {'wall [s]':>9}")
    for case in args.cases:
        r = results[case][args.table_level]
        for key, ref in TUREK_HRON[f"turek_hron_{case}"].items():
            say(f"{case:<6} {key:<14} {r[key]:>12.5g} {ref:>12.5g} {(r[key] - ref) / abs(ref):>+11.2%} "
                f"{r['dofs']:>8} {r['steps']:>6}/{r['newton_iterations']:<6} {r['wall_s']:>9.1f}")

    say("\nMesh study (relative error against the reference per level)")
    for case in args.cases:
        refs = TUREK_HRON[f"turek_hron_{case}"]
        say(f"{case}: " + ", ".join(refs))
        for lv in levels:
            r = results[case][lv]
            cells = "  ".join(f"{r[k]:>11.6g} ({(r[k] - v) / abs(v):+.2%})" for k, v in refs.items())
            say(f"  h = t/{lv:<6g} {r['dofs']:>7} dofs  {cells}")
    if MPI.COMM_WORLD.rank == 0:
        with open(f"{args.out}/study.json", "w") as f:
            json.dump({c: {f"{lv:g}": {k: results[c][lv][k] for k in
                                       list(TUREK_HRON[f"turek_hron_{c}"]) + ["dofs", "wall_s"]}
                           for lv in levels} for c in args.cases}, f, indent=2)


if __name__ == "__main__":
    main()
