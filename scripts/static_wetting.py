"""Static wetting ridge (scene `static_wetting`, Style et al. 2013 as the paper sets it up)
against the small-strain reference of a layer with the scene's base (fibrotaxis.verification.ridge: the
scene's bottom is a roller, as the paper's; the bonded layer's ridge is printed beside it).

    .venv/bin/python scripts/static_wetting.py [--eps 12e-6 8e-6] [--resolution coarse]
        [--t-end 3e-4] [--stiffer 1 10] [--out results/static_wetting]

For each ε (and each stiffness factor: E × factor, to see the small-strain regime where the
reference must hold) it runs the scene to t_end, takes u_y along the surface at the end against
x − x_c, and the reference for the same layer: pulls γ sin θ at x = ±R sin θ spread like the
Korteweg stress of width ε, the Laplace pressure γ/R between them, and the plane-strain (E*, ν*)
of the model's 2D solid (κ, μ), on the scene's base. Prints ridge height and width (FWHM) of
both against ε and h, and the bonded layer's height, and plots the profiles (profiles.png,
ridges.csv). claims.json (for scripts/paper_claims.py) judges each ridge whose strain is small
(γ/E at most 5 % of the layer) against the reference: within 5 %, the largest gap measured
at ε = 24 and 16 µm, h = ε/2 and ε/3 being 4.3 % (docs/verification.md).
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
from fibrotaxis.studies import reproduce as R
from fibrotaxis import scene as sc
from fibrotaxis.verification import ridge
from fibrotaxis.run.output import say
from fibrotaxis.run.driver import run_scene

from convergence import write_csv

#: a ridge is judged against the small-strain reference where γ/E is at most this share of
#: the layer's thickness, and agrees within this relative gap
SMALL_STRAIN, WITHIN = 0.05, 0.05


def final_profile(out: Path) -> np.ndarray:
    """(x_deformed, u_y) along the surface at the last output time, lengths in m."""
    with open(out / "interface.csv") as f:
        rows = [[float(v) for v in r.values()] for r in csv.DictReader(f)]
    rows = np.array(rows)
    last = rows[rows[:, 0] == rows[-1, 0]]
    order = np.argsort(last[:, 2])
    return last[order][:, [2, 4]] * 1e-6


def measure(args, base, factor: float, eps: float) -> tuple[dict, tuple]:
    """The scene at E × factor (of `base`, the scene as shipped) and width eps run to
    --t-end (reused when its summary exists): its row of the table and its curve (label,
    x − x_c, u_y, reference) of the plot."""
    out = args.out / f"E{factor:g}-eps{eps * 1e6:g}um-{args.resolution}"
    s = sc.load("static_wetting", args.overrides + [
        f"numerics.eps={eps}", f"numerics.resolution={args.resolution}",
        f"solid.E={base['solid']['E'] * factor}", "outputs.every=100000"])
    if not (out / "summary.json").exists():
        run_scene(s, out, args.t_end, progress=False)
    summary = json.loads((out / "summary.json").read_text())
    x, uy = final_profile(out).T
    xc = s["droplet"]["x0"]
    xr = x - xc
    ref = ridge.scene_reference(s, xr)
    fe_m = ridge.ridge_metrics(xr[xr > 0], uy[xr > 0])
    ref_m = ridge.ridge_metrics(xr[xr > 0], ref[xr > 0])
    bonded_m = ridge.ridge_metrics(xr[xr > 0], ridge.scene_reference(s, xr[xr > 0], "bonded"))
    row = {"E_kPa": s["solid"]["E"] / 1e3, "eps_um": eps * 1e6,
           "h_um": s.mesh_sizes()["h_interface"] * 1e6, "dofs": summary["dofs"],
           "steps": summary["steps"], "wall_s": summary["wall_s"],
           "height_um": fe_m["height"] * 1e6, "ref_height_um": ref_m["height"] * 1e6,
           "bonded_height_um": bonded_m["height"] * 1e6, "base": ridge.scene_base(s),
           "fwhm_um": fe_m["fwhm"] * 1e6, "ref_fwhm_um": ref_m["fwhm"] * 1e6,
           "peak_um": fe_m["x_peak"] * 1e6, "ref_peak_um": ref_m["x_peak"] * 1e6,
           "status": summary["status"],
           "small_strain": s["fluid"]["gamma"] / s["solid"]["E"]
           <= SMALL_STRAIN * s["geometry"]["solid_thickness"]}
    return row, (f"E = {s['solid']['E'] / 1e3:g} kPa, eps = {eps * 1e6:g} um", xr, uy, ref)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--eps", type=float, nargs="*", default=[12e-6, 8e-6])
    parser.add_argument("--resolution", default="coarse")
    parser.add_argument("--t-end", type=float, default=3e-4)
    parser.add_argument("--stiffer", type=float, nargs="*", default=[1.0, 10.0],
                        help="factors on E (10: small strain, where the reference holds)")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--out", type=Path, default=Path("results/static_wetting"))
    args = parser.parse_args()
    base = sc.load("static_wetting")
    rows, curves = [], []
    for factor in args.stiffer:
        for eps in args.eps:
            row, curve = measure(args, base, factor, eps)
            rows.append(row)
            curves.append(curve)
    say(f"static wetting ridge, {args.resolution} mesh, t_end = {args.t_end:g} s "
        f"(FE: the coupled model; ref: small-strain layer on the scene's base, {rows[0]['base']}, "
        "same load width; bonded: the same on a bonded base)")
    say(f"{'E/kPa':>6} {'eps/um':>6} {'h/um':>5} {'dofs':>7} {'steps':>5} {'wall/s':>7} "
        f"{'height':>7} {'ref':>7} {'ratio':>6} {'bonded':>7} {'FWHM':>6} {'ref':>6} "
        f"{'peak x':>7} {'ref':>7}")
    for r in rows:
        say(f"{r['E_kPa']:6g} {r['eps_um']:6g} {r['h_um']:5.2g} {r['dofs']:7d} {r['steps']:5d} "
            f"{r['wall_s']:7.0f} {r['height_um']:7.3f} {r['ref_height_um']:7.3f} "
            f"{r['height_um'] / r['ref_height_um']:6.3f} {r['bonded_height_um']:7.3f} {r['fwhm_um']:6.2f} "
            f"{r['ref_fwhm_um']:6.2f} {r['peak_um']:7.1f} {r['ref_peak_um']:7.1f}")
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(args.out / "ridges.csv", rows)
    _plot(args.out / "profiles.png", curves)
    say(f"  {args.out / 'ridges.csv'}, {args.out / 'profiles.png'}")
    paper = R.PAPER["static_wetting"]["ridges"]
    R.compare("static_wetting (the ridge against the small-strain layer)", [
        (f"ridge height / reference, E = {r['E_kPa']:g} kPa, eps = {r['eps_um']:g} um, "
         f"h = {r['h_um']:.2g} um", f"{r['height_um'] / r['ref_height_um']:.3f}",
         f"{paper}; ours within {WITHIN:.0%} of the small-strain layer"
         + ("" if r["small_strain"] else " (not judged: strain not small)"),
         abs(r["height_um"] / r["ref_height_um"] - 1) < WITHIN if r["small_strain"] else None)
        for r in rows], args.out, setting={"resolution": args.resolution, "t_end_s": args.t_end})


def _plot(path, curves):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, (label, x, uy, ref) in enumerate(curves):
        color = f"C{i}"
        ax.plot(x * 1e6, uy * 1e6, color=color, label=f"{label} (FE)")
        ax.plot(x * 1e6, ref * 1e6, "--", color=color, label="small-strain reference, same base")
    ax.set_xlabel("x − x_c [µm]")
    ax.set_ylabel("u_y [µm]")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=150)


if __name__ == "__main__":
    main()
