"""Fig. 6A: the droplet velocity over the θ-β plane (77 runs, droplet started at the centre).

    python scripts/fig6a.py [--resolution fine] [--eps 25e-6] [--t-end 0.5] [--out results/fig6a]
                            [--jobs N] [--ranks K] [--quick]

Runs the fig6a scene at every point of its [sweep.grid] through Snakemake (finished runs are
reused; on a cluster run scripts/workflow/Snakefile with the SLURM profile, docs/figures.md),
draws fig6a.png (circles at the runs over the interpolated velocity, the symmetry lines),
writes fig6a.csv (one row per run) and checks the text's claims. --quick: two points, (120°,
60°) and (120°, 120°), the antisymmetry pair.
"""

import sys

import numpy as np

from fibrotaxis.analysis import figure_data as D, figures as F
from fibrotaxis.studies import reproduce as R

THETA, BETA = "wetting.theta_deg", "fibers.beta_deg"


def _order(judged, paper):
    """(ours, agrees) and the paper's value as the table's (ours, paper, agrees)."""
    return judged[0], paper, judged[1]


def main(argv=None) -> int:
    args = R.parser("fig6a", __doc__, follow=False).parse_args(argv)
    plan = R.plan(args, "fig6a", quick_grid={THETA: [120.0], BETA: [60.0, 120.0]})
    rows = R.execute(plan, args.jobs)
    done = [r for r in rows if r["status"] == "completed"]
    theta, beta = (np.array([r[k] for r in done], dtype=float) for k in (THETA, BETA))
    v = np.array([r["velocity_um_per_s"] for r in done], dtype=float)
    failed = [(r[THETA], r[BETA]) for r in rows if r["status"] != "completed"]
    F.velocity_diagram(theta, beta, v, args.out / "fig6a.png", failed)
    D.write_csv(args.out / "fig6a.csv", {"theta_deg": theta, "beta_deg": beta, "v_um_per_s": v})
    if not done:
        sys.exit("no run completed")
    vmax = np.abs(v).max()
    i = int(np.argmax(np.abs(v)))
    off_line = min(abs(theta[i] - beta[i]), abs(theta[i] - beta[i] - 90))
    def rel(sel):
        """|v| where `sel` against the largest, and whether it is ~0 (below 10 %)."""
        if not sel.any():
            return "not run", None
        share = np.abs(v[sel]).max() / vmax
        return f"{share * 100:.2g} %", share < 0.1
    pairs = [abs(v[j] + v[k]) for j in range(len(v)) for k in range(len(v))
             if theta[j] == theta[k] and abs(beta[j] + beta[k] - 180) < 1e-9 and beta[j] < 90]
    moving = np.abs(v) > 0.05 * vmax
    mixed = [b for b in np.unique(beta) if len(set(np.sign(v[(beta == b) & moving]))) > 1]
    paper = R.PAPER["fig6a"]
    # judged: "near" the lines as within one grid spacing (18 deg), "~0" as below 10 % of the
    # largest |v|, the antisymmetry to 5 % of it
    R.compare(f"fig6a ({len(done)} of {len(rows)} runs completed)", [
        ("largest |v| [um/s] at (theta, beta)", f"{v[i]:.3g} at ({theta[i]:g}, {beta[i]:g})",
         f"near {paper['max_near']}"),
        ("  its distance to those lines [deg]", f"{off_line:g}", "small (18)", off_line <= 18),
        ("|v| at beta in {0, 90, 180} / largest", *_order(rel(np.isin(beta, paper["zero_at_beta"])), "~0 (10 %)")),
        ("|v| at theta = 90 / largest", *_order(rel(theta == paper["zero_at_theta"]), "~0 (10 %)")),
        ("max |v(t, b) + v(t, 180 - b)| / largest",
         f"{max(pairs) / vmax * 100:.2g} %" if pairs else "no pair", paper["antisymmetry"],
         max(pairs) / vmax < 0.05 if pairs else None),
        ("beta where theta alone reverses the motion", ", ".join(f"{b:g}" for b in mixed) or "none",
         "none", not mixed)],
              args.out, plan.runs()[done[0]["point"]] if done else None)
    R.say(f"\n{args.out / 'fig6a.png'}, {args.out / 'fig6a.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
