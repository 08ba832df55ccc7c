"""Fig. 4: durotaxis on an isotropic layer whose modulus rises linearly from 5 to 50 kPa (the
comparison case: motion up a stiffness gradient, slowing down).

    python scripts/fig4.py [--resolution fine] [--eps 25e-6] [--t-end 3.1] [--out results/fig4]
                           [--jobs N] [--ranks K] [--quick]

Runs the fig4_durotaxis scene (reused when finished), draws fig4.png (A: the droplet at the
start and at the end, B: u_y along the surface at two times, C: v_d(t)), writes fig4.csv and
prints the text's claims against ours.
"""

import sys

import numpy as np

from fibrotaxis.analysis import figure_data as D, figures as F
from fibrotaxis.studies import reproduce as R


def main(argv=None) -> int:
    args = R.parser("fig4", __doc__).parse_args(argv)
    plan = R.plan(args, "fig4_durotaxis")
    run = R.execute_one(plan, args.jobs)
    F.durotaxis_figure(run, args.out / "fig4.png")
    hist = D.smoothed_history(run)
    D.write_csv(args.out / "fig4.csv", hist)
    t, v = hist["t_s"], hist["v_d_um_per_s"]
    thirds = [np.nanmean(v[(t >= a * t[-1]) & (t <= b * t[-1])]) for a, b in ((1 / 3, 2 / 3), (2 / 3, 1))]
    s = run.summary
    paper = R.PAPER["fig4_durotaxis"]
    start = np.flatnonzero(t >= t[-1] / 3)[0]
    ridges = [hist[k][i] for i in (start, -1) for k in ("uy_L_um", "uy_R_um")]
    R.compare(f"fig4 ({run.status}; t = {s['t_end_s']:.3g} s, {s['dofs']} dofs, "
              f"{s['wall_s']:.0f} s wall)", [
                  ("direction", "+x" if s["velocity_um_per_s"] > 0 else "-x", paper["direction"],
                   s["velocity_um_per_s"] > 0),
                  ("v_d, 2nd and 3rd third of the run [um/s]", f"{thirds[0]:.3g}, {thirds[1]:.3g}",
                   paper["velocity"], thirds[1] < thirds[0]),
                  ("u_y(L), u_y(R) at t_end/3 and t_end [um]", ", ".join(f"{r:.3g}" for r in ridges),
                   paper["ridges"], ridges[2] < ridges[0] and ridges[3] < ridges[1])],
              args.out, run)
    R.say(f"\n{args.out / 'fig4.png'}, {args.out / 'fig4.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
