"""Figs. 6C and 6D: the droplet velocity against the elastocapillary number ζ = γ/(E R) (E from
2.5 to 100 kPa, θ = 120°, β = 60°), and the ridges at ζ = 0.068 and 0.0026.

    python scripts/fig6c.py [--resolution fine] [--eps 25e-6] [--t-end 0.5] [--out results/fig6c]
                            [--jobs N] [--ranks K] [--quick]

Runs the fig6c scene at every E of its [sweep.grid] (Snakemake; finished runs reused), draws
fig6c.png (v against ζ) and fig6d.png (the left and right ridges, solid only, u x10), writes
fig6c.csv and prints the text's claims (about -46 % from ζ = 0.102 to 0.068, nearly stationary
at 0.0026, the left ridge ~1300 % and ~40 % above the right one) against ours.
--quick: E = 3.76 and 98 kPa (ζ = 0.068 and 0.0026).
"""

import sys

import numpy as np

from fig6b import at
from fibrotaxis.analysis import figure_data as D, figures as F
from fibrotaxis.studies import reproduce as R

E = "solid.E"
#: the moduli at which the paper quotes ζ (R = 180 um): 0.102, 0.068, 0.0026
QUOTED = {0.102: 2.5e3, 0.068: 3.76e3, 0.0026: 98e3}


def main(argv=None) -> int:
    args = R.parser("fig6c", __doc__, follow=False).parse_args(argv)
    plan = R.plan(args, "fig6c", quick_grid={E: [QUOTED[0.068], QUOTED[0.0026]]})
    rows = R.execute(plan, args.jobs)
    done = [r for r in rows if r["status"] == "completed"]
    zeta = np.array([r["zeta"] for r in done])
    v = np.array([r["velocity_um_per_s"] for r in done])
    F.sweep_curve(zeta, v, args.out / "fig6c.png", r"elastocapillary number $\zeta$",
                  "velocity against the elastocapillary number", logx=True,
                  failed=[r["zeta"] for r in rows if r["status"] != "completed"])
    D.write_csv(args.out / "fig6c.csv", {"E_Pa": [r[E] for r in done], "zeta": zeta,
                                         "v_um_per_s": v})
    quoted = {z: at(rows, E, modulus) for z, modulus in QUOTED.items()}
    runs = plan.runs()
    ridged = [(f"zeta = {z:g}", runs[r["point"]]) for z, r in quoted.items() if r and z != 0.102]
    if ridged:
        F.ridges_figure(ridged, args.out / "fig6d.png")
    paper = R.PAPER["fig6c"]
    a, b, c = (quoted[z] for z in (0.102, 0.068, 0.0026))
    # judged: "about" and "~" as within 25 % (30 % for the ridge ratios), "nearly stationary"
    # as below 10 % of the largest velocity of the sweep
    drop = R.ratio_percent(b["velocity_um_per_s"], a["velocity_um_per_s"]) if a and b else None
    still = c["velocity_um_per_s"] / np.abs(v).max() if c else None
    lines = [("v from zeta = 0.102 to 0.068 [%]", f"{drop:+.3g}" if drop is not None else "not run",
              f"about {paper['drop_0.102_to_0.068_percent']:g} (25 %)",
              abs(drop / paper["drop_0.102_to_0.068_percent"] - 1) < 0.25 if drop is not None else None),
             ("v at zeta = 0.0026 / largest v", f"{still:.2g}" if still is not None else "not run",
              "nearly stationary (0.1)", abs(still) < 0.1 if still is not None else None)]
    for z, r in ((0.068, b), (0.0026, c)):
        ratio = R.ratio_percent(r["uy_L_um"], r["uy_R_um"]) if r else None
        lines.append((f"u_y(L) over u_y(R) at zeta = {z:g} [%]",
                      f"{ratio:+.3g}" if ratio is not None else "not run",
                      f"~+{paper['ridge_ratio_percent'][z]:g} (30 %)",
                      abs(ratio / paper["ridge_ratio_percent"][z] - 1) < 0.3 if ratio is not None else None))
    R.compare(f"fig6c ({len(done)} of {len(rows)} runs completed)", lines,
              args.out, plan.runs()[done[0]["point"]] if done else None)
    R.say(f"\n{args.out / 'fig6c.png'}, {args.out / 'fig6d.png'}, {args.out / 'fig6c.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
