"""Capillary-tube validation (Zhao et al. 2018 as set up in the paper's Appendix): Table 1.

    .venv/bin/python scripts/capillary_tube.py [--out results/capillary_tube] [--resolution coarse]
        [--Ca 3e-3 6e-3 1.2e-2] [--t-end T]

For Ca in {3e-3, 6e-3, 1.2e-2}: Ca_cl (contact line on the wall) and Ca_tip (interface on the
axis) from the slopes of their positions over the second half of the run, beside the paper's;
the interface profiles at the end (plot), the positions against time (CSV), and claims.json
for scripts/paper_claims.py (each speed within 2 % of Ca, as the paper's are).
"""

import argparse
import csv

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis.verification import fluid as FV
from fibrotaxis import scene
from fibrotaxis.run import output
from fibrotaxis.studies import reproduce as R
from fibrotaxis.parameters import dimensionless

PAPER = R.PAPER["capillary_tube"]["table1"]
WITHIN = R.PAPER["capillary_tube"]["within_percent"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="results/capillary_tube")
    parser.add_argument("--resolution", default="coarse")
    parser.add_argument("--Ca", type=float, nargs="+", default=list(PAPER),
                        help="capillary numbers (the paper's: " + ", ".join(map(str, PAPER)) + ")")
    parser.add_argument("--t-end", type=float, help="simulated time [eta1 Rc / gamma] "
                        "(default: the meniscus travels 0.8 Rc)")
    args = parser.parse_args()
    s = scene.load("capillary_tube", {"numerics.resolution": args.resolution})
    out = output.prepare(args.out, s, dimensionless(s))
    results = []
    output.say(f"{'Ca':>8} {'Ca_cl':>10} {'paper':>9} {'err':>7} {'Ca_tip':>10} {'paper':>9} "
               f"{'err':>7} {'steps':>6} {'Newton':>7}")
    for Ca in args.Ca:
        cl, tip = PAPER.get(Ca, (float("nan"), float("nan")))
        r = FV.capillary_tube(Ca, t_end=args.t_end, resolution=args.resolution)
        results.append(r)
        output.say(f"{Ca:8.2e} {r.Ca_cl:10.4e} {cl:9.2e} {100 * (r.Ca_cl / Ca - 1):6.2f}% "
                   f"{r.Ca_tip:10.4e} {tip:9.2e} {100 * (r.Ca_tip / Ca - 1):6.2f}% "
                   f"{r.steps:6d} {r.newton:7d}")
    with open(out / "positions.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["Ca", "t", "x_contact_line", "x_tip"])
        for r in results:
            for row in zip(r.times, r.contact_line, r.tip):
                w.writerow([r.Ca, *row])
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 4))
    for r in results:
        p = r.profile[r.profile[:, 1].argsort()]
        ax.plot(p[:, 0] - r.tip[-1], p[:, 1], ".", ms=3, label=f"Ca = {r.Ca:g}")
    ax.set_xlabel("x − x_tip  [R_c]")
    ax.set_ylabel("r  [R_c]")
    ax.set_title("air–glycerol interface (c = 1/2) at the end")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "profiles.png", dpi=150)
    output.say(f"  {out / 'positions.csv'}\n  {out / 'profiles.png'}")
    lines = []
    for r in results:
        paper_cl, paper_tip = PAPER.get(r.Ca, (None, None))
        for name, ours, paper in (("Ca_cl", r.Ca_cl, paper_cl), ("Ca_tip", r.Ca_tip, paper_tip)):
            judged = f"ours within {WITHIN:g} % of 1"
            lines.append((f"{name} / Ca at Ca = {r.Ca:g}", f"{ours / r.Ca:.4f}",
                          f"{paper / r.Ca:.4f}; {judged}" if paper else judged,
                          abs(ours / r.Ca - 1) * 100 < WITHIN))
    R.compare("capillary_tube (Table 1)", lines, out,
              setting={"eps_um": s["numerics"]["eps"] * 1e6, "resolution": args.resolution})


if __name__ == "__main__":
    main()
