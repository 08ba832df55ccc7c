"""The stability catalogue: the coupled Fig. 3 set-up run for a fixed short time with one
parameter at a time off the base case (and the paper's corners together), each case either
completed, with its costs and health, or stopped by a named guard with its last good state kept.

    python scripts/stability.py [--t-end 0.05] [--resolution medium] [--jobs 2] [--out DIR]
                                [--max-wall 900] [--only solid.E fibers.k1 ...] [--quick]

Base: Fig. 3 (θ = 105°, β = 60°, E = 5 kPa, k₁ = 50 kPa) at ε = 40 µm on the medium mesh
(h = ε/3: the contact lines move), error-controlled steps (tol 3e-2), 0.05 s. The cases are
the paper's parameter ranges and beyond (solid, fluid, numerics; fixed steps run 20 steps).
Each case is a run folder under DIR/runs (a sweep: Snakemake, finished cases reused); the
table (stability.csv, and printed) gives status, steps, rejected, Newton per step, min det F,
the c range, the largest energy rise, the mass drift and the wall time (also as stability.md,
the table of docs/studies/stability.md). A case still running after --max-wall seconds stops there ("by
the wall limit", its checkpoint kept: `fibrotaxis run --restart` goes on), so that one slow
corner does not hold up the catalogue. --quick: four cases on the coarse mesh for 5 ms (CI; one
of them refused by a scene rule).
"""

import argparse
import math
import sys
from pathlib import Path

from fibrotaxis.run.output import say
from fibrotaxis.studies.reproduce import execute
from fibrotaxis.scene import SceneError, load
from fibrotaxis.studies.sweep import Plan

from convergence import write_csv

ETA1 = 1.412
SURFACE_STRESS = ["navier_stokes", "cahn_hilliard", "wetting", "solid", "fibers", "mesh_motion",
                  "surface_stress"]
#: (label, overrides): one parameter at a time, then the corners
CASES = (
    [(f"E = {E / 1e3:g} kPa", {"solid.E": E}) for E in (1e3, 2.5e3, 100e3, 1000e3)]
    + [(f"nu = {nu:g}", {"solid.nu": nu}) for nu in (0.0, 0.45, 0.49, 0.499)]
    + [(f"k1 = {k / 1e3:g} kPa", {"fibers.k1": k}) for k in (0.0, 1e3, 500e3, 5000e3)]
    # the sharp switch stalls Newton at k1 = 5000 kPa; smoothed, it runs
    + [("k1 = 5000 kPa, switch_delta = 1e-2", {"fibers.k1": 5000e3, "fibers.switch_delta": 1e-2})]
    # the isotropic layer's ridge runs away without the solid's surface stress
    + [(f"k1 = 0, surface stress gamma_SV = {g:g} N/m",
        {"fibers.k1": 0.0, "scene.physics": SURFACE_STRESS, "surface_stress.gamma_sv": g})
       for g in (0.0, 0.023)]
    + [(f"k2 = {k:g}", {"fibers.k2": k}) for k in (1.0, 50.0)]
    + [(f"rho_s = {r:g} kg/m3", {"solid.rho_s": r}) for r in (10.0, 1e5)]
    + [(f"theta = {t:g} deg", {"wetting.theta_deg": t, "droplet.theta0_deg": t})
       for t in (15.0, 30.0, 45.0, 90.0, 135.0, 150.0, 165.0)]
    + [(f"eta_hat = {e:g}", {"fluid.eta2": ETA1 / e}) for e in (1.0, 1e6)]
    + [(f"M x {f:g}", {"numerics.M": 2e-11 * f}) for f in (100.0, 0.01)]
    + [(f"Cn = {eps / 160e-6:g}", {"numerics.eps": eps}) for eps in (10e-6, 20e-6, 80e-6)]
    + [(f"h = eps/{r}", {"numerics.resolution": name})
       for r, name in (("2", "coarse"), ("4.5", "fine"), ("6", "finest"))]
    + [(f"tol = {t:g}", {"numerics.time_tolerance": t}) for t in (1e-1, 1e-3, 1e-4)]
    + [(f"fixed dt = {dt:g} s", {"numerics.time_stepping": "fixed", "numerics.dt": dt,
                                 "numerics.t_end": 20 * dt}) for dt in (1e-7, 1e-5, 1e-3, 1e-2)]
    + [(f"rho_inf = {r:g}", {"numerics.rho_inf": r}) for r in (0.0, 1.0)]
    + [(f"Fig. 6A corner theta = {t:g}, beta = {b:g}",
        {"wetting.theta_deg": t, "droplet.theta0_deg": t, "fibers.beta_deg": b})
       for t in (45.0, 135.0) for b in (0.0, 180.0)]
    + [(f"Fig. 6C E = {E / 1e3:g} kPa (theta 120, R 180 um)",
        {"solid.E": E, "wetting.theta_deg": 120.0, "droplet.theta0_deg": 120.0,
         "droplet.R": 180e-6}) for E in (2.5e3, 100e3)]
)
QUICK_CASES = ("E = 1 kPa", "theta = 15 deg", "fixed dt = 0.01 s", "rho_inf = 0")


def markdown(table) -> str:
    """The catalogue as the Markdown table of docs/studies/stability.md."""
    fmt = lambda x, f: "" if isinstance(x, float) and math.isnan(x) else format(x, f)  # noqa: E731
    lines = ["| case | steps (rejected) | Newton/step | min det F | c range | energy rise | "
             "mass drift | v µm/s | wall s | status |", "|" + "---|" * 10]
    for t in table:
        steps = "" if math.isnan(t["steps"]) else f"{t['steps']:.0f} ({t['rejected']:.0f})"
        c_range = "" if math.isnan(t["c_min"]) else f"{t['c_min']:.3f} … {t['c_max']:.3f}"
        lines.append(
            f"| {t['case']} | {steps} | {fmt(t['newton_per_step'], '.2f')} | "
            f"{fmt(t['min_det_F'], '.3f')} | {c_range} | {fmt(t['energy_rise'], '.1e')} | "
            f"{fmt(t['mass_drift'], '.1e')} | {fmt(t['velocity_um_per_s'], '.3g')} | "
            f"{fmt(t['wall_s'], '.0f')} | {t['status']} |")
    return "\n".join(lines) + "\n"


def catalogue(refused, rows, labels) -> list[dict]:
    """One row per case: the refused ones (a scene rule's message, no numbers), then the runs'
    rows (`labels`: point name → case label)."""
    nan = math.nan
    table = [{"case": label, "status": f"refused: {why}", "steps": nan, "rejected": nan,
              "newton_per_step": nan, "min_det_F": nan, "c_min": nan, "c_max": nan,
              "energy_rise": nan, "mass_drift": nan, "velocity_um_per_s": nan, "wall_s": nan,
              "completed": False} for label, why in refused]
    for r in rows:
        ok = r["status"] == "completed"
        per_step = r["newton_iterations"] / r["steps"] if r["steps"] else math.nan
        table.append({"case": labels[r["point"]], "status": r["status"], "steps": r["steps"],
                      "rejected": r["rejected_steps"], "newton_per_step": per_step,
                      "min_det_F": r["min_det_F"], "c_min": r["c_min"], "c_max": r["c_max"],
                      "energy_rise": r["energy_increase_max"], "mass_drift": r["mass_drift_rel"],
                      "velocity_um_per_s": r["velocity_um_per_s"], "wall_s": r["wall_s"],
                      "completed": ok})
    return table


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--t-end", type=float, default=0.05, help="simulated time per case [s]")
    p.add_argument("--resolution", default="medium")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--out", type=Path, default=Path("results/stability"))
    p.add_argument("--max-wall", type=float, default=900.0,
                   help="wall-time limit per case [s]")
    p.add_argument("--only", nargs="*", help="only the cases that change these keys")
    p.add_argument("--quick", action="store_true")
    args = p.parse_args(argv)
    cases = [(label, o) for label, o in CASES
             if (not args.quick or label in QUICK_CASES)
             and (not args.only or any(k in o for k in args.only))]
    resolution, t_end = ("coarse", 0.005) if args.quick else (args.resolution, args.t_end)
    base = ["numerics.eps=40e-6", f"numerics.resolution={resolution}",
            "numerics.follow_interface=false",          # the band the catalogue was run on
            "numerics.time_tolerance=3e-2", f"numerics.t_end={t_end!r}",
            "outputs.fields=false", "outputs.pictures=false"]
    # a case the scene's rules refuse is a result too: a limit named before any compute
    refused, runnable = [], []
    for label, o in cases:
        try:
            load("fig3", base + [f"{k}={v!r}" if not isinstance(v, str) else f"{k}={v}"
                                 for k, v in o.items()])
            runnable.append((label, o))
        except SceneError as err:
            refused.append((label, str(err)))
    plan = Plan("fig3", args.out, set=base, cases=[o for _, o in runnable],
                max_wall_s=args.max_wall)
    rows = execute(plan, args.jobs) if runnable else []
    labels = dict(zip(plan.points, (label for label, _ in runnable)))
    table = catalogue(refused, rows, labels)
    write_csv(args.out / "stability.csv", table)
    say(f"\nstability catalogue: fig3 at eps = 40 um, {resolution}, {t_end:g} s per case "
        "(fixed steps: 20 steps)")
    say(f"{'case':<44} {'steps':>5} {'rej':>4} {'N/step':>6} {'min detF':>8} {'c range':>15} "
        f"{'E rise':>8} {'mass':>8} {'v um/s':>8} {'wall s':>7}  status")
    for t in table:
        say(f"{t['case']:<44} {t['steps']:5.0f} {t['rejected']:4.0f} {t['newton_per_step']:6.2f} "
            f"{t['min_det_F']:8.3f} {t['c_min']:7.3f}..{t['c_max']:<6.3f} {t['energy_rise']:8.1e} "
            f"{t['mass_drift']:8.1e} {t['velocity_um_per_s']:8.3g} {t['wall_s']:7.0f}  "
            f"{t['status']}")
    done = sum(t["completed"] for t in table)
    (args.out / "stability.md").write_text(markdown(table))
    say(f"\n{done} of {len(table)} cases completed; {args.out / 'stability.csv'}, stability.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
