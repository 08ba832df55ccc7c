"""Fluid verification tables on rigid walls (fixed mesh).

    .venv/bin/python scripts/verify_fluid.py [--quick] [--t-end T]

Laplace pressure of a free droplet against Cn and h (with the observed rate in h); parasitic
currents (max |v| η₁/γ) for the Korteweg and the c∇μ forms; a flat interface at rest; sessile
droplets started at 90° relaxing to θ ∈ {45, 60, 90, 120, 135}° at three resolutions, with the
angle's change over the last 2 time units, the mass drift and the largest energy rise of each
run. --quick: coarse only, two angles; --t-end: every run that long (a smoke test).
"""

import argparse
import math

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis.verification import fluid as FV
from fibrotaxis.analysis import observables as O
from fibrotaxis.run.output import say


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--t-end", type=float,
                        help="simulated time of every run [eta1 R / gamma] (default: each study's)")
    args = parser.parse_args()
    t = {} if args.t_end is None else {"t_end": args.t_end}
    resolutions = ["coarse"] if args.quick else ["coarse", "medium", "fine"]

    say("Laplace pressure of a free droplet (R = 160 um): dp = (p_in - p_out) / (gamma / R), R_eq the"
        " radius of the relaxed c = 1/2 circle, and dp R_eq (1 for a sharp interface):")
    cahn = [40e-6] if args.quick else [40e-6, 20e-6, 10e-6]
    error = {}
    for eps in cahn:
        for res in resolutions:
            r = FV.free_droplet(res, eps, **t)
            dp, R_eq = FV.laplace_pressure(r), FV.droplet_radius(r)
            error[eps, res] = abs(1 - dp * R_eq)
            say(f"  Cn = {eps / 160e-6:.4g} {res:<7} dp = {dp:.5f}  R_eq = {R_eq:.5f}  dp R_eq = "
                f"{dp * R_eq:.5f}  max|v| = {O.max_speed(r.problem):.3e}  mass drift {r.mass_drift:.1e}")
    rate = lambda a, b, ratio: f"{math.log(a / b) / math.log(ratio):.2f}"  # noqa: E731
    for eps in cahn if len(resolutions) > 1 else []:
        say(f"    Cn = {eps / 160e-6:.4g}, observed rate of 1 - dp R_eq in h: " + ", ".join(
            rate(error[eps, a], error[eps, b], 1.5) for a, b in zip(resolutions, resolutions[1:])))
    say("\nparasitic currents, free droplet (coarse, t = 8): max |v| eta1/gamma")
    for form in ("korteweg", "potential"):
        r = FV.free_droplet(capillary_force=form, **t)
        say(f"  {form:<10} all {O.max_speed(r.problem):.3e}  liquid {O.max_speed(r.problem, 'liquid'):.3e}"
            f"  energy rise {r.energy_increase:.1e}")
    say("\nflat interface (potential form): max |v| at t = 5, 20")
    say("  " + ", ".join(f"{O.max_speed(FV.flat_interface(t_end=T).problem):.3e}"
                         for T in ((5.0, 20.0) if args.t_end is None else (args.t_end,))))
    say(f"\nsessile droplet started at 90 deg (Cn = 0.125, t = {FV.SESSILE_T_END:g}), measured angle"
        " (error) [change over the last 2 time units]:")
    worst = {res: 0.0 for res in resolutions}
    for theta in ([60.0, 120.0] if args.quick else [45.0, 60.0, 90.0, 120.0, 135.0]):
        cells = []
        for res in resolutions:
            angle, r = FV.sessile_angle(theta, res, **t)
            worst[res] = max(worst[res], abs(angle - theta))
            cells.append(f"{res} {angle:7.2f} ({angle - theta:+.2f}) [{r.change_over(2.0):.3f}]"
                         f" mass {r.mass_drift:.0e} dE+ {r.energy_increase:.0e}")
        say(f"  theta = {theta:5.1f}: " + "; ".join(cells))
    say("  max |error|: " + ", ".join(f"{res} {e:.2f}" for res, e in worst.items()))

if __name__ == "__main__":
    main()
