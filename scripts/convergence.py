"""Convergence studies and the work–precision report (error against run time), one command each.

    .venv/bin/python scripts/convergence.py time --scene fig3 --t-end 0.2 \
        --fixed 4e-3 2e-3 1e-3 5e-4 --tolerances 1e-1 1e-2 1e-3 1e-4
    .venv/bin/python scripts/convergence.py mesh --scene fig3 --t-end 0.2 \
        --resolutions coarse medium fine
    .venv/bin/python scripts/convergence.py eps --scene fig3 --t-end 0.2 --eps 80e-6 40e-6 20e-6

Each run is an ordinary `fibrotaxis run` (its folder under --out keeps summary.json,
timeseries.csv, the scene and versions); a finished run is reused, so a study can be resumed or
extended, and studies sharing --out may run at once (a run in progress is waited for). The
quantities of interest: the droplet velocity (mean over the last half, the paper's measure;
fig3-like scenes), the distance travelled x_c(t_end) − x_c(0) [µm], α_L − α_R and the
triple-point displacements u_y(L), u_y(R) at t_end; for scenes without a solid the apparent
angle α_L at t_end.

`time`: fixed steps Δt, 2Δt, ... (observed order from three successive Δt, Richardson value
of the two finest as the reference, order 2 assumed when the observed one is erratic) and
adaptive runs at the tolerances; prints the table and writes runs.csv and work_precision.png
(error in the velocity against wall time, fixed and adaptive). `mesh`, `eps`: the same table
and observed orders in h (ratios of the presets) or in ε at fixed h/ε.
"""

from __future__ import annotations

import argparse
import csv
import fcntl
import json
import math
from pathlib import Path

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import scene as sc
from fibrotaxis.run.output import say
from fibrotaxis.run.record import mean_velocity
from fibrotaxis.run.driver import run_scene

QUIET = ["outputs.fields=false", "outputs.pictures=false"]
#: fig3 on the fine band over the droplet's path, as the studies of docs/studies/ were run (--set
#: numerics.follow_interface=true: the scene's default band)
DEFAULTS = {"fig3": ["numerics.eps=40e-6", "numerics.follow_interface=false"],
            "rigid_droplet": ["numerics.M=2e-9", "droplet.theta0_deg=90"]}


def run(out: Path, scene: str, overrides: list[str], t_end: float) -> dict:
    """One run (reused when its summary exists): its quantities of interest and costs."""
    summary_path = out / "summary.json"
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)   # another study running this one: wait, then reuse it
        if not summary_path.exists():
            s = sc.load(scene, DEFAULTS.get(scene, []) + QUIET + overrides)
            run_scene(s, out, t_end, progress=False)
    summary = json.loads(summary_path.read_text())
    with open(out / "timeseries.csv") as f:
        series = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    last = series[-1]
    velocity = mean_velocity([r["t_s"] for r in series], [r["x_c_um"] for r in series])
    return {"velocity": velocity, "travel": summary.get("travel_um", math.nan),
            "dalpha": last["alpha_L_deg"] - last["alpha_R_deg"],
            "alpha_L": last["alpha_L_deg"], "uy_L": last["uy_L_um"], "uy_R": last["uy_R_um"],
            "steps": summary["steps"], "rejected": summary.get("rejected_steps", 0),
            "newton": summary["newton_iterations"], "wall_s": summary["wall_s"],
            "dofs": summary.get("dofs"), "status": summary["status"]}


def observed_order(q1: float, q2: float, q3: float, ratio: float) -> float:
    """From three values at h, h/r, h/r²: p = log(|q1 − q2| / |q2 − q3|) / log r; nan when the
    differences change sign (not in the asymptotic range, or converged to round-off)."""
    d1, d2 = q1 - q2, q2 - q3
    return math.log(d1 / d2) / math.log(ratio) if d1 * d2 > 0 else float("nan")


def richardson(coarse: float, fine: float, ratio: float, order: float) -> float:
    return fine + (fine - coarse) / (ratio**order - 1)


def table(rows: list[dict], label: str, qois: list[str]) -> None:
    say(f"{label:>14} {'dofs':>7} {'steps':>6} {'rej':>4} {'Newton':>7} {'wall/s':>8} "
        + " ".join(f"{q:>11}" for q in qois) + "  err(" + qois[0] + ")")
    for r in rows:
        say(f"{r['label']:>14} {r['dofs'] or 0:7d} {r['steps']:6d} {r['rejected']:4d} "
            f"{r['newton']:7d} {r['wall_s']:8.1f} " + " ".join(f"{r[q]:11.5g}" for q in qois)
            + f"  {r.get('error', float('nan')):.3g}")


def refinement(rows: list[dict], qois: list[str], ratio: float) -> dict:
    """Observed orders from the three finest rows and the Richardson value of each QoI (from
    the two finest; with a single row, its own value)."""
    out = {}
    for q in qois:
        values = [r[q] for r in rows]
        p = observed_order(*values[-3:], ratio) if len(values) >= 3 else float("nan")
        p_used = p if 0.5 < p < 4 else 2.0
        out[q] = (p, richardson(values[-2], values[-1], ratio, p_used) if len(values) >= 2
                  else values[-1])   # one run: itself the reference
    return out


def write_csv(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def qois_of(scene: str) -> list[str]:
    return ["velocity", "travel", "dalpha", "uy_L", "uy_R"] if sc.load(scene).uses("solid") \
        else ["alpha_L"]


def study_time(args) -> None:
    qois = qois_of(args.scene)
    base = args.out / args.scene / "time"
    fixed = []
    for dt in sorted(args.fixed, reverse=True):
        r = run(base / f"fixed-{dt:g}", args.scene, args.overrides + [
            "numerics.time_stepping=fixed", f"numerics.dt={dt}"], args.t_end)
        fixed.append(dict(r, label=f"fixed {dt:g}", kind="fixed", setting=dt))
    adaptive = []
    for tol in sorted(args.tolerances, reverse=True):
        r = run(base / f"adaptive-{tol:g}", args.scene, args.overrides + [
            "numerics.time_stepping=adaptive", f"numerics.time_tolerance={tol}"], args.t_end)
        adaptive.append(dict(r, label=f"tol {tol:g}", kind="adaptive", setting=tol))
    ratio = fixed[0]["setting"] / fixed[1]["setting"] if len(fixed) > 1 else 2.0
    ref = refinement(fixed, qois, ratio)
    reference = ref[qois[0]][1]
    for r in fixed + adaptive:
        r["error"] = abs(r[qois[0]] - reference)
    say(f"time convergence, {args.scene}, t_end = {args.t_end:g} s, "
        f"{' '.join(args.overrides) or 'scene defaults'}")
    table(fixed + adaptive, "run", qois)
    for q, (p, value) in ref.items():
        say(f"  {q}: observed order in dt {p:.2f}, Richardson (time-converged) value {value:.6g}")
    write_csv(base / "runs.csv", fixed + adaptive)
    _plot(base / "work_precision.png", fixed, adaptive, qois[0], args.scene)
    say(f"  {base / 'runs.csv'}, {base / 'work_precision.png'}")


def study_space(args, key: str, values: list, label) -> None:
    qois = qois_of(args.scene)
    base = args.out / args.scene / args.study
    rows = []
    for v in values:
        r = run(base / f"{key.split('.')[-1]}-{v}", args.scene, args.overrides + [f"{key}={v}"],
                args.t_end)
        rows.append(dict(r, label=label(v), setting=v))
    ratio = _ratio(args, values)
    ref = refinement(rows, qois, ratio)
    for r in rows:
        r["error"] = abs(r[qois[0]] - ref[qois[0]][1])
    say(f"{args.study} convergence, {args.scene}, t_end = {args.t_end:g} s, ratio {ratio:.3g}")
    table(rows, key.split(".")[-1], qois)
    for q, (p, value) in ref.items():
        say(f"  {q}: observed order {p:.2f}, Richardson value {value:.6g}")
    write_csv(base / "runs.csv", rows)


def _ratio(args, values) -> float:
    if args.study == "eps":
        return values[0] / values[1]
    s = [sc.load(args.scene, DEFAULTS.get(args.scene, []) + args.overrides +
                 [f"numerics.resolution={v}"]).mesh_sizes()["h_interface"] for v in values[:2]]
    return s[0] / s[1]


def _plot(path: Path, fixed, adaptive, qoi: str, scene: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for rows, style, name in ((fixed, "o-", "fixed Δt"), (adaptive, "s--", "adaptive (tol)")):
        rows = [r for r in rows if r["error"] > 0]
        if rows:
            ax.loglog([r["wall_s"] for r in rows], [r["error"] for r in rows], style, label=name)
            for r in rows:
                ax.annotate(f"{r['setting']:g}", (r["wall_s"], r["error"]), fontsize=7,
                            textcoords="offset points", xytext=(4, 4))
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel(f"|{qoi} − time-converged| [µm/s]" if qoi == "velocity" else f"|{qoi} error|")
    ax.set_title(f"{scene}: error against run time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=150)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("study", choices=["time", "mesh", "eps"])
    parser.add_argument("--scene", default="fig3", choices=sorted(DEFAULTS))
    parser.add_argument("--t-end", type=float, default=0.2, help="simulated time [s]")
    parser.add_argument("--fixed", type=float, nargs="*", default=[4e-3, 2e-3, 1e-3, 5e-4])
    parser.add_argument("--tolerances", type=float, nargs="*", default=[1e-1, 1e-2, 1e-3])
    parser.add_argument("--resolutions", nargs="*", default=["coarse", "medium", "fine"])
    parser.add_argument("--eps", type=float, nargs="*", default=[80e-6, 40e-6, 20e-6])
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--out", type=Path, default=Path("results/convergence"))
    args = parser.parse_args()
    if args.study == "time":
        study_time(args)
    elif args.study == "mesh":
        study_space(args, "numerics.resolution", args.resolutions, str)
    else:
        study_space(args, "numerics.eps", args.eps, lambda v: f"eps {v * 1e6:g} um")


if __name__ == "__main__":
    main()
