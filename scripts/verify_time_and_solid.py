"""Order-of-accuracy and stiff-case tables of the time integrator and the solid.

    .venv/bin/python scripts/verify_time_and_solid.py [--out DIR]

Prints: observed orders of generalized-α (ρ∞ = 0, 0.5, 1, backward Euler) on a damped
oscillator; the stiff amplification factor against ρ∞; energy drift of an oscillating layer;
L2 orders of a manufactured finite-strain solution (P1, P2); the P1/P2 locking table at
ν = 0.499; the stiff and extreme solid cases with Newton counts. Each number is what a test
in tests/test_genalpha.py or tests/test_solid.py asserts on. --out: the tables also as
DIR/verify_time_and_solid.json.
"""

import argparse
import json
from pathlib import Path

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis import verification as V
from fibrotaxis.run.output import say


def time_tables() -> dict:
    dts = [0.1, 0.05, 0.025, 0.0125]
    say("generalized-alpha on x'' + 0.4 x' + 4 x = 0, error in x(2):")
    say(f"  {'method':<18}" + "".join(f"{'dt=' + str(dt):>12}" for dt in dts) + "   orders")
    orders = {}
    for label, rho in (("rho_inf = 0", 0.0), ("rho_inf = 0.5", 0.5), ("rho_inf = 1", 1.0),
                       ("backward Euler", None)):
        errors = [V.oscillator_error(dt, rho) for dt in dts]
        orders[label] = {"dt": dts, "error": errors, "order": V.observed_orders(errors, dts)}
        say(f"  {label:<18}" + "".join(f"{e:12.3e}" for e in errors) + "   "
            + ", ".join(f"{p:.3f}" for p in orders[label]["order"]))
    say("\nspectral radius at lambda dt = -1e8 against rho_inf:")
    radius = {}
    for rho in (0.0, 0.25, 0.5, 0.8, 1.0):
        radius[f"{rho:g}"] = V.amplification_factor(rho)
        say(f"  rho_inf = {rho:4.2f}: {radius[f'{rho:g}']:.6f}")
    return {"oscillator": orders, "spectral_radius": radius}


def solid_tables() -> dict:
    say("\noscillating layer (P2, 4x4), max |E/E0 - 1| over 2 time units:")
    drifts = {}
    for fibers in (False, True):
        for rho in (1.0, 0.5):
            drift = [abs(V.oscillating_layer_energy(rho, dt, round(2 / dt), fibers=fibers) - 1).max()
                     for dt in (0.1, 0.05, 0.025)]
            drifts[f"{'fibers' if fibers else 'isotropic'}, rho_inf = {rho}"] = drift
            say(f"  {'fibers' if fibers else 'isotropic':<9} rho_inf = {rho}: "
                + ", ".join(f"dt={dt}: {d:.2e}" for dt, d in zip((0.1, 0.05, 0.025), drift)))
    say("\nmanufactured finite-strain solution (fibers in tension), L2 error:")
    manufactured = {}
    for degree, ns in ((1, [8, 16, 32, 64]), (2, [4, 8, 16, 32])):
        errors = [V.manufactured_error(n, degree) for n in ns]
        orders = V.observed_orders(errors, [1 / n for n in ns])
        manufactured[f"P{degree}"] = {"n": ns, "error": errors, "order": orders}
        say(f"  P{degree}: " + ", ".join(f"n={n}: {e:.3e}" for n, e in zip(ns, errors))
            + "   orders " + ", ".join(f"{p:.3f}" for p in orders))
    say("\nlocking (ridge load, 8x8 mesh; reference P2 64x64), relative error of u_y at the load:")
    locking = V.locking_table()
    for r in locking:
        say(f"  nu = {r['nu']:<5} P{r['degree']}: u_y = {r['uy']:.5f} (ref {r['reference']:.5f}), "
            f"error {100 * r['error']:.1f} %")
    say("\nstiff and extreme cases (mu = 1):")
    stiff = V.stiff_cases()
    for r in stiff:
        say(f"  {r['case']:<66} Newton {r['newton']:>3}  max k2<H-1>^2 {r['exponent']:9.3g}  "
            f"min J {r['min_J']:8.3g}  {r['status']}")
    return {"energy_drift": drifts, "manufactured": manufactured, "locking": locking,
            "stiff": stiff}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, help="also write the tables to "
                        "OUT/verify_time_and_solid.json")
    args = parser.parse_args()
    tables = {**time_tables(), **solid_tables()}
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "verify_time_and_solid.json").write_text(
            json.dumps(tables, indent=2, default=float) + "\n")


if __name__ == "__main__":
    main()
