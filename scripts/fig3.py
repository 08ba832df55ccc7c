"""Fig. 3: the mechanism of fibrotaxis for a non-wetting droplet (θ = 105°, β = 60°).

    python scripts/fig3.py [--resolution fine] [--eps 20e-6] [--t-end 6] [--out results/fig3]
                           [--jobs N] [--ranks K] [--quick]

Runs the fig3 scene (reused when finished; a killed run resumes from its checkpoint), draws
fig3.png as the paper's panels (A, B: the droplet at the first and last field times with the
ridges magnified 10x, C: u_y along the surface, D: v_d and the apparent angles' moving
averages), writes fig3.csv (the time series drawn) and prints the text's claims against ours.
At the defaults (the paper's eps = 20 um, fine mesh following the droplet, 6 s) the droplet's
right contact line comes within 1.5 eps of the right wall at about 5.1 s, after about 1.3 h with
--ranks 2 on 2 cores, and the run ends there (`droplet.stop_at_wall`; nearer, the wall draws
the droplet in and the steps collapse; docs/studies/figure-runs.md#fig-3).
"""

import math
import sys

import numpy as np

from fibrotaxis.analysis import figure_data as D, figures as F
from fibrotaxis.studies import reproduce as R


def mechanism(figure: str, doc: str, argv=None) -> int:
    """Figs. 3 and 5 (the same panels and claims, the ridge order reversed)."""
    args = R.parser(figure, doc).parse_args(argv)
    plan = R.plan(args, figure)
    run = R.execute_one(plan, args.jobs)
    F.mechanism_figure(run, args.out / f"{figure}.png")
    hist = D.smoothed_history(run)
    D.write_csv(args.out / f"{figure}.csv", hist)
    s, t = run.summary, hist["t_s"]
    late = t >= t[-1] / 2
    spread = max(float(np.nanmax(np.abs(a[late] - np.nanmean(a[late])) / np.nanmean(a[late])))
                 for a in (hist["alpha_L_avg_deg"], hist["alpha_R_avg_deg"])) * 100
    L = D.geometry_um(run)[1]
    t_last, surface = run.point_sets("interface")[-1]
    x_right = D.contact_points(run.point_sets("droplet")[-1][1], surface)[1]
    v = s["velocity_um_per_s"]
    arrival = t_last + (L - x_right) / v if v > 0 else math.inf
    uy_L, uy_R = hist["uy_L_um"][-1], hist["uy_R_um"][-1]
    paper = R.PAPER[figure]
    # judged: the arrival within 25 % of the paper's "about 6 s"; "much more" as > 1.5x;
    # energy "non-increasing" to 1e-5 of the initial energy per step (Newton tolerance). The
    # arrival and the angles' variation are stated for Fig. 3 only: Fig. 5 prints them unjudged
    fig3 = R.PAPER["fig3"]
    arrives, steady = abs(arrival / fig3["time_to_right_end_s"] - 1) < 0.25, \
        spread < fig3["alpha_variation_percent"]

    def stated(text, verdict):
        return (text, verdict) if figure == "fig3" else (f"not stated (Fig. 3: {text})",)

    larger = uy_L / uy_R > 1.5 if figure == "fig3" else uy_R > uy_L
    lines = [("direction", "+x" if v > 0 else "-x", paper["direction"], v > 0),
             ("velocity over the last half [um/s]", f"{v:.4g}", ""),
             ("right contact line at the right end [s]", f"{arrival:.3g}",
              *stated(f"about {fig3['time_to_right_end_s']:g}; 25 %", arrives)),
             ("u_y(L) / u_y(R) at the end", f"{uy_L / uy_R:.3g}", paper["ridges"], larger),
             ("apparent angles, max |a - mean| / mean, 2nd half [%]", f"{spread:.2g}",
              *stated(f"< ~{fig3['alpha_variation_percent']:g}", steady)),
             ("largest energy rise per step (relative)", f"{s['energy_increase_max']:.2g}",
              "non-increasing (1e-5)", s["energy_increase_max"] < 1e-5)]
    R.compare(f"{figure} ({run.status}; t = {s['t_end_s']:.3g} s, {s['dofs']} dofs, "
              f"eps = {run.scene['numerics']['eps'] * 1e6:g} um, "
              f"{run.scene['numerics']['resolution']}, {s['wall_s']:.0f} s wall)", lines,
              args.out, run)
    if s.get("ended"):
        R.say(f"\nthe run ended before t_end: {s['ended']}")
    R.say(f"\n{args.out / (figure + '.png')}, {args.out / (figure + '.csv')}")
    return 0


if __name__ == "__main__":
    sys.exit(mechanism("fig3", __doc__))
