"""The unsteady Turek–Hron benchmarks (CFD3: vortex shedding from the rigid flag at Re = 200;
CSM3: the flag alone falling under gravity; FSI2, FSI3: the self-excited flag at Re = 100, 200)
to their periodic state, against Turek & Hron (2006) and, for FSI3, the same group's values
of 2010: mean ± amplitude [frequency] of u_x(A), u_y(A), drag and lift over the last periods.

    python scripts/turek_hron_periodic.py [--cases cfd3 csm3 fsi2 fsi3] [--resolution medium]
        [--dt SECONDS] [--t-end SECONDS] [--periods 2] [--set KEY=VALUE ...]
        [--max-wall SECONDS] [--out results/turek_hron_periodic]

Each case is one `fibrotaxis run` of `turek_hron_<case>` in OUT/<case>-<resolution>-dt<dt>
(followed by the --set overrides, e.g. `_rho_inf-1`), with a checkpoint every 100 steps.
Rerunning the command reuses a finished run and resumes an unfinished one (killed, or stopped by
--max-wall) from its last checkpoint; a folder that holds another scene is refused. The table
gives our value and the reference for each quantity, the relative errors of amplitude and
frequency, and the run's steps and wall time; OUT/periodic.json keeps it.
"""

import argparse
import json
from pathlib import Path

import numpy as np

from mpi4py import MPI

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import scene as sc
from fibrotaxis.verification.benchmarks import TUREK_HRON_PERIODIC, TUREK_HRON_PERIODIC_2010
from fibrotaxis.analysis.diagnostics import oscillation
from fibrotaxis.run.output import say
from fibrotaxis.run.driver import resume, run_scene
from fibrotaxis.analysis.rundata import RunData
from fibrotaxis.studies.sweep import holds_scene, point_name


def run(case: str, args) -> tuple[dict, Path]:
    """The case's run folder, finished (reused, resumed or run)."""
    name = f"turek_hron_{case}"
    sets = dict(sc.parse_override(text) for text in args.set)
    overrides = dict(sets)
    overrides.update({"numerics.resolution": args.resolution, "outputs.fields": False,
                      "outputs.checkpoint_every": 100})
    if args.dt is not None:
        overrides["numerics.dt"] = args.dt
    s = sc.load(name, overrides)
    t_end = args.t_end if args.t_end is not None else s["numerics"]["t_end"]
    out = Path(args.out) / f"{case}-{args.resolution}-dt{s['numerics']['dt']:g}"
    if sets:
        out = out.with_name(f"{out.name}_{point_name(sets)}")
    if out.exists() and not holds_scene(out, s):
        raise SystemExit(f"{out} holds a run of another scene: move it away or choose --out")
    summary_file = out / "summary.json"
    if summary_file.exists():
        summary = json.loads(summary_file.read_text())
        if summary["status"] == "completed" and summary["t_end_s"] >= t_end * (1 - 1e-12):
            return summary, out
    if (out / "checkpoint.json").exists():
        return resume(out, t_end, progress=False, max_wall_s=args.max_wall), out
    return run_scene(s, out, t_end, progress=False, max_wall_s=args.max_wall), out


def measure(case: str, out: Path, periods: int) -> dict:
    """quantity → oscillation() of its series (None where the case has no such quantity or the
    series holds too few periods)."""
    series = RunData(out).series()
    result = {}
    for key in TUREK_HRON_PERIODIC[f"turek_hron_{case}"]:
        q = series[key]
        try:
            result[key] = None if np.isnan(q).any() else oscillation(series["t_s"], q, periods)
        except ValueError as err:
            say(f"{case} {key}: {err}")
            result[key] = None
    return result


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    cases = [name.removeprefix("turek_hron_") for name in TUREK_HRON_PERIODIC]
    p.add_argument("--cases", nargs="+", default=cases, choices=cases)
    p.add_argument("--resolution", default="medium", choices=["coarse", "medium", "fine", "finest"])
    p.add_argument("--dt", type=float, help="time step [s] (default: the scene's)")
    p.add_argument("--t-end", type=float, help="end time [s] (default: the scene's)")
    p.add_argument("--periods", type=int, default=2, help="periods measured at the end")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--max-wall", type=float, help="wall-time limit per invocation [s]")
    p.add_argument("--out", default="results/turek_hron_periodic")
    args = p.parse_args()

    table = {}
    for case in args.cases:
        summary, out = run(case, args)
        status = summary["status"]
        table[case] = {"status": status, "steps": summary["steps"], "wall_s": summary["wall_s"],
                       "dofs": summary["dofs"], "folder": str(out),
                       "measured": measure(case, out, args.periods) if summary["steps"] else {}}
        if status != "completed":
            say(f"{case}: {status}")

    say(f"\nTurek-Hron periodic states, {args.resolution} mesh, the last {args.periods} periods: "
        "mean +- amplitude [frequency]")
    say(f"{'case':<5} {'quantity':<13} {'ours':>32} {'reference':>32} {'ampl.':>8} {'freq.':>8} "
        f"{'steps':>6} {'wall [s]':>9}")
    for case, row in table.items():
        for key in TUREK_HRON_PERIODIC[f"turek_hron_{case}"]:
            m = row["measured"].get(key)
            ours = "-" if m is None else f"{m['mean']:.4g} +- {m['amplitude']:.4g} [{m['frequency']:.4g}]"
            # the 2006 reference, then the 2010 one where it is held
            for refs, label in ((TUREK_HRON_PERIODIC, key), (TUREK_HRON_PERIODIC_2010, "  (2010)")):
                if key not in refs.get(f"turek_hron_{case}", {}):
                    continue
                mean, amp, freq = refs[f"turek_hron_{case}"][key]
                errors = ("-", "-") if m is None else (f"{m['amplitude'] / amp - 1:+.1%}",
                                                       f"{m['frequency'] / freq - 1:+.1%}")
                say(f"{case:<5} {label:<13} {ours:>32} {f'{mean:.4g} +- {amp:.4g} [{freq:.4g}]':>32} "
                    f"{errors[0]:>8} {errors[1]:>8} {row['steps']:>6} {row['wall_s']:>9.0f}")
                ours = ""
    if MPI.COMM_WORLD.rank == 0:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        with open(Path(args.out) / "periodic.json", "w") as f:
            json.dump(table, f, indent=2)


if __name__ == "__main__":
    main()
