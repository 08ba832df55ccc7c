"""Fluid verification tables on rigid walls (fixed mesh).

    .venv/bin/python scripts/verify_fluid.py [--quick] [--t-end T] [--out DIR]

Laplace pressure of a free droplet against Cn and h (with the observed rate in h); parasitic
currents (max |v| η₁/γ) for the Korteweg and the c∇μ forms; a flat interface at rest; sessile
droplets started at 90° relaxing to θ ∈ {45, 60, 90, 120, 135}° at three resolutions, with the
angle's change over the last 2 time units, the mass drift and the largest energy rise of each
run. --quick: coarse only, two angles; --t-end: every run that long (a smoke test); --out:
the tables also as DIR/verify_fluid.json.
"""

import argparse
import json
import math
from pathlib import Path

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis.verification import fluid as FV
from fibrotaxis.analysis import observables as O
from fibrotaxis.run.output import say


def laplace(resolutions, cahn, t) -> list[dict]:
    say("Laplace pressure of a free droplet (R = 160 um): dp = (p_in - p_out) / (gamma / R), R_eq the"
        " radius of the relaxed c = 1/2 circle, and dp R_eq (1 for a sharp interface):")
    rows = []
    for eps in cahn:
        for res in resolutions:
            r = FV.free_droplet(res, eps, **t)
            dp, R_eq = FV.laplace_pressure(r), FV.droplet_radius(r)
            rows.append({"Cn": eps / 160e-6, "resolution": res, "dp": dp, "R_eq": R_eq,
                         "max_speed": O.max_speed(r.problem), "mass_drift": r.mass_drift})
            say(f"  Cn = {eps / 160e-6:.4g} {res:<7} dp = {dp:.5f}  R_eq = {R_eq:.5f}  dp R_eq = "
                f"{dp * R_eq:.5f}  max|v| = {rows[-1]['max_speed']:.3e}  mass drift {r.mass_drift:.1e}")
    error = {(r["Cn"], r["resolution"]): abs(1 - r["dp"] * r["R_eq"]) for r in rows}
    rate = lambda a, b, ratio: f"{math.log(a / b) / math.log(ratio):.2f}"  # noqa: E731
    for eps in cahn if len(resolutions) > 1 else []:
        Cn = eps / 160e-6
        say(f"    Cn = {Cn:.4g}, observed rate of 1 - dp R_eq in h: " + ", ".join(
            rate(error[Cn, a], error[Cn, b], 1.5) for a, b in zip(resolutions, resolutions[1:])))
    return rows


def parasitic(t) -> list[dict]:
    say("\nparasitic currents, free droplet (coarse, t = 8): max |v| eta1/gamma")
    rows = []
    for form in ("korteweg", "potential"):
        r = FV.free_droplet(capillary_force=form, **t)
        rows.append({"form": form, "max_speed": O.max_speed(r.problem),
                     "max_speed_liquid": O.max_speed(r.problem, "liquid"),
                     "energy_rise": r.energy_increase})
        say(f"  {form:<10} all {rows[-1]['max_speed']:.3e}  liquid {rows[-1]['max_speed_liquid']:.3e}"
            f"  energy rise {r.energy_increase:.1e}")
    return rows


def sessile(resolutions, thetas, t) -> list[dict]:
    say(f"\nsessile droplet started at 90 deg (Cn = 0.125, t = {FV.SESSILE_T_END:g}), measured angle"
        " (error) [change over the last 2 time units]:")
    rows, worst = [], {res: 0.0 for res in resolutions}
    for theta in thetas:
        cells = []
        for res in resolutions:
            angle, r = FV.sessile_angle(theta, res, **t)
            worst[res] = max(worst[res], abs(angle - theta))
            rows.append({"theta_deg": theta, "resolution": res, "angle_deg": angle,
                         "change": r.change_over(2.0), "mass_drift": r.mass_drift,
                         "energy_rise": r.energy_increase})
            cells.append(f"{res} {angle:7.2f} ({angle - theta:+.2f}) [{r.change_over(2.0):.3f}]"
                         f" mass {r.mass_drift:.0e} dE+ {r.energy_increase:.0e}")
        say(f"  theta = {theta:5.1f}: " + "; ".join(cells))
    say("  max |error|: " + ", ".join(f"{res} {e:.2f}" for res, e in worst.items()))
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--t-end", type=float,
                        help="simulated time of every run [eta1 R / gamma] (default: each study's)")
    parser.add_argument("--out", type=Path, help="also write the tables to OUT/verify_fluid.json")
    args = parser.parse_args()
    t = {} if args.t_end is None else {"t_end": args.t_end}
    resolutions = ["coarse"] if args.quick else ["coarse", "medium", "fine"]
    tables = {"laplace": laplace(resolutions, [40e-6] if args.quick else [40e-6, 20e-6, 10e-6], t),
              "parasitic": parasitic(t)}
    say("\nflat interface (potential form): max |v| at t = 5, 20")
    times = (5.0, 20.0) if args.t_end is None else (args.t_end,)
    tables["flat"] = [{"t_end": T, "max_speed": O.max_speed(FV.flat_interface(t_end=T).problem)}
                      for T in times]
    say("  " + ", ".join(f"{r['max_speed']:.3e}" for r in tables["flat"]))
    tables["sessile"] = sessile(resolutions, [60.0, 120.0] if args.quick else
                                [45.0, 60.0, 90.0, 120.0, 135.0], t)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "verify_fluid.json").write_text(json.dumps(tables, indent=2) + "\n")


if __name__ == "__main__":
    main()
