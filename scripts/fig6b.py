"""Fig. 6B: the droplet velocity against the anisotropy strength k1 (θ = 120°, β = 40°).

    python scripts/fig6b.py [--resolution fine] [--eps 25e-6] [--t-end 0.5] [--out results/fig6b]
                            [--jobs N] [--ranks K] [--quick]

Runs the fig6b scene at every k1 of its [sweep.grid] (Snakemake; finished runs reused), draws
fig6b.png, writes fig6b.csv and prints the text's claims (v = 0 at k1 = 0, about +200 % from
1 to 6 kPa, a plateau near 280 um/s) against ours. --quick: k1 = 1 and 6 kPa.
"""

import sys

import numpy as np

from fibrotaxis.analysis import figure_data as D, figures as F
from fibrotaxis.studies import reproduce as R

K1 = "fibers.k1"
#: the paper's plateau: judged only where the sweep reaches it (its Fig. 6B flattens from ~35 kPa)
PLATEAU_K1 = 35e3


def at(rows, key, value):
    """The completed row whose `key` is `value`, or None."""
    return next((r for r in rows if r["status"] == "completed" and abs(r[key] - value) <= 1e-9 * max(1, abs(value))), None)


def main(argv=None) -> int:
    args = R.parser("fig6b", __doc__, follow=False).parse_args(argv)
    plan = R.plan(args, "fig6b", quick_grid={K1: [1e3, 6e3]})
    rows = R.execute(plan, args.jobs)
    done = [r for r in rows if r["status"] == "completed"]
    k1 = np.array([r[K1] for r in done]) / 1e3
    v = np.array([r["velocity_um_per_s"] for r in done])
    F.sweep_curve(k1, v, args.out / "fig6b.png", "$k_1$ [kPa]", "velocity against anisotropy strength",
                  failed=[r[K1] / 1e3 for r in rows if r["status"] != "completed"])
    D.write_csv(args.out / "fig6b.csv", {"k1_kPa": k1, "v_um_per_s": v})
    fmt = lambda r: f"{r['velocity_um_per_s']:.3g}" if r else "not run"
    low, high, zero = at(rows, K1, 1e3), at(rows, K1, 6e3), at(rows, K1, 0.0)
    top = max(done, key=lambda r: r[K1]) if done else None
    paper = R.PAPER["fig6b"]
    rise = R.ratio_percent(high["velocity_um_per_s"], low["velocity_um_per_s"]) if low and high else None
    # judged: v = 0 as below 5 % of the plateau, "about" as within 25 %, "near" within 10 %
    plateau = paper["plateau_um_per_s"]
    R.compare(f"fig6b ({len(done)} of {len(rows)} runs completed)", [
        ("v at k1 = 0 [um/s]", fmt(zero), f"{paper['v_at_k1_0_um_per_s']:g} (5 % of the plateau)",
         abs(zero["velocity_um_per_s"]) < 0.05 * plateau if zero else None),
        ("v from k1 = 1 to 6 kPa [%]", f"{rise:+.3g}" if rise is not None else "not run",
         f"about +{paper['rise_1_to_6_kPa_percent']:g} (25 %)",
         abs(rise / paper["rise_1_to_6_kPa_percent"] - 1) < 0.25 if rise is not None else None),
        (f"v at the largest k1 ({top[K1] / 1e3:g} kPa) [um/s]" if top else "plateau", fmt(top),
         f"plateau near {plateau:g} (10 %)",
         abs(top["velocity_um_per_s"] / plateau - 1) < 0.1 if top and top[K1] >= PLATEAU_K1
         else None)],
              args.out, plan.runs()[done[0]["point"]] if done else None)
    R.say(f"\n{args.out / 'fig6b.png'}, {args.out / 'fig6b.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
