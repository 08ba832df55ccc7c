"""Fig. 6's velocities and ridges against the mesh size at the contact lines and ridge tips.

    python scripts/fig6b.py --t-end 0.1 --jobs 2 --grid fibers.k1=1e3,50e3 \
        --grid numerics.h_contact_line=5.5555e-6,4.1667e-6,3.125e-6 --out results/study/fig6b
    python scripts/contact_line_study.py results/study/fig6b [more sweep folders] \
        [--window 0.05 0.1] [--out results/study/contact_lines.csv]

Reads every run under the folders (a sweep's runs/*/, or run folders themselves), groups them by
scene and by every override but numerics.h_contact_line (the size in the strip along the
surface; h_interface where not set), and prints one Markdown table per group, finest last:
the velocity over the window (x_c's change over it, x_c interpolated linearly between the steps;
± half the difference of the window's two halves' velocities), u_y(L), u_y(R), the ridge
tips' largest fiber strain H − 1 and
|∇u| (means over the window), v / (u_y(L) − u_y(R)), dofs, steps, Newton iterations and wall.
With three sizes in a constant ratio, the observed order of v and its Richardson value.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from fibrotaxis.analysis.rundata import RunData
from fibrotaxis.geometry import RESOLUTIONS
from fibrotaxis.scene import SceneError, load

QUANTITIES = ("uy_L_um", "uy_R_um", "fiber_strain_L", "fiber_strain_R", "grad_u_L", "grad_u_R")


def run_folders(paths: list[Path]) -> list[RunData]:
    """The run folders given, or those in them or in their runs/ (a sweep's)."""
    found = []
    for p in paths:
        found += [p] if (p / "scene.toml").is_file() else \
            [f.parent for f in sorted(p.glob("*/scene.toml")) + sorted(p.glob("runs/*/scene.toml"))]
    return [RunData(f) for f in found]


def secant(t, x, lo, hi) -> float:
    """(x(hi) − x(lo)) / (hi − lo), x interpolated linearly between the steps."""
    return float((np.interp(hi, t, x) - np.interp(lo, t, x)) / (hi - lo))


def measure(run: RunData, window: tuple[float, float]) -> dict:
    """One run's numbers over the window (NaN where it does not reach the window's end)."""
    s, (lo, hi) = run.series(), window
    num = run.scene["numerics"]
    h = num.get("h_contact_line") or num.get("h_interface") \
        or num["eps"] / RESOLUTIONS[num["resolution"]]
    row = {"h_cl_um": h * 1e6, "eps_over_h": num["eps"] / h, "status": run.status,
           "t_reached_s": float(s["t_s"][-1]) if len(s.get("t_s", ())) else 0.0}
    if row["t_reached_s"] < hi * (1 - 1e-9):
        return row
    t, x, mid = s["t_s"], s["x_c_um"], (lo + hi) / 2
    halves = secant(t, x, lo, mid), secant(t, x, mid, hi)
    row.update(v_um_per_s=secant(t, x, lo, hi), v_error=abs(halves[1] - halves[0]) / 2)
    sel = (t >= lo) & (t <= hi)
    row.update({q: float(np.nanmean(s[q][sel])) if q in s else math.nan for q in QUANTITIES})
    difference = row["uy_L_um"] - row["uy_R_um"]
    row["v_per_ridge_difference_per_s"] = row["v_um_per_s"] / difference if difference else math.nan
    redone = s.get("newton_its_rejected", np.zeros(1))
    row.update(steps=len(t), newton=int(s["newton_its"].sum() + redone.sum()),
               wall_s=float(s["wall_s"][-1]),
               dofs=(run.summary or {}).get("dofs", math.nan))
    return row


#: what a group's rows share, by name: the scene's name, then (section, key, default)
GROUP = (("fibers", "k1", None), ("fibers", "energy", "printed"), ("solid", "E", None),
         ("solid", "material", "neo_hookean"), ("wetting", "theta_deg", None),
         ("fibers", "beta_deg", None), ("numerics", "eps", None),
         ("surface_stress", "gamma_sv", None), ("numerics", "velocity_degree", 2))


#: keys that are no setting of the model or its discretisation, or are the study's own size
NOT_SETTINGS = ("numerics.h_contact_line", "outputs.", "scene.description", "scene.unresolved")


def _flat(table: dict) -> dict:
    return {f"{section}.{key}": value for section, keys in table.items() if isinstance(keys, dict)
            for key, value in keys.items()}


def other_settings(scene: dict) -> str:
    """The run's settings that differ from its built-in scene's, but those of GROUP and the
    contact lines' size, as "key=value; ..." (empty for the built-in scene)."""
    try:
        base = _flat(load(scene["scene"]["name"]).as_toml_dict())
    except SceneError:
        base = {}
    named = {f"{section}.{key}" for section, key, _ in GROUP}
    return "; ".join(f"{k}={v}" for k, v in sorted(_flat(scene).items())
                     if k not in named and not k.startswith(NOT_SETTINGS) and base.get(k) != v)


def group_key(run: RunData) -> tuple:
    """The scene and all its settings but the contact lines' size."""
    sc = run.scene
    return (sc["scene"]["name"],
            *(sc.get(section, {}).get(key, default) for section, key, default in GROUP),
            other_settings(sc))


def header(key: tuple, window) -> str:
    name, k1, energy, E, material, theta, beta, eps, gamma_sv, degree, other = key
    extra = (f", gamma_SV = {gamma_sv} N/m" if gamma_sv is not None else "") + \
        (f", P{degree} velocity and displacement" if degree != 2 else "") + \
        (f"; {other}" if other else "")
    return (f"{name}: k1 = {k1} Pa ({energy}), E = {E} Pa ({material}), theta = {theta}, "
            f"beta = {beta}, eps = {eps * 1e6:g} um{extra}; window {window[0]:g}-{window[1]:g} s")


def richardson(rows: list[dict]) -> str:
    """Observed order and extrapolated v from the three finest sizes, if in a constant ratio."""
    done = [r for r in rows if "v_um_per_s" in r]
    if len(done) < 3:
        return "fewer than three sizes reached the window's end: no observed order"
    a, b, c = done[-3:]
    r1, r2 = b["eps_over_h"] / a["eps_over_h"], c["eps_over_h"] / b["eps_over_h"]
    d1, d2 = b["v_um_per_s"] - a["v_um_per_s"], c["v_um_per_s"] - b["v_um_per_s"]
    if min(r1, r2) < 1.02:
        return "two of the three finest runs have the same size: no observed order"
    if abs(r1 / r2 - 1) > 0.02 or d1 * d2 <= 0:
        return (f"no observed order (size ratios {r1:.3g}, {r2:.3g}; changes {d1:+.3g}, "
                f"{d2:+.3g} um/s)")
    p = math.log(d1 / d2) / math.log(r2)
    if p <= 0:
        return f"no observed order: the changes grow as h falls ({d1:+.3g}, then {d2:+.3g} um/s)"
    return (f"observed order {p:.2f}; Richardson v = {c['v_um_per_s'] + d2 / (r2**p - 1):.4g} um/s "
            f"(finest {c['v_um_per_s']:.4g})")


COLUMNS = ("h_cl_um", "eps_over_h", "v_um_per_s", "v_error", *QUANTITIES,
           "v_per_ridge_difference_per_s", "dofs", "steps", "newton", "wall_s", "status")


def table(rows: list[dict]) -> str:
    fmt = lambda v: f"{v:.4g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(fmt(r.get(c, "")) for c in COLUMNS) + " |" for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--window", nargs=2, type=float, default=(0.05, 0.1), metavar=("FROM", "TO"))
    ap.add_argument("--out", type=Path, help="write every run's row to this CSV")
    args = ap.parse_args(argv)
    groups: dict[tuple, list[dict]] = {}
    for run in run_folders(args.folders):
        groups.setdefault(group_key(run), []).append(measure(run, tuple(args.window)))
    every = []
    for key, rows in sorted(groups.items(), key=lambda kv: str(kv[0])):
        rows.sort(key=lambda r: r["eps_over_h"])
        print(f"\n{header(key, args.window)}\n")
        print(table(rows))
        print(f"\n{richardson(rows)}")
        every += [dict(zip(("scene", *(name for _, name, _ in GROUP), "other"), key), **r)
                  for r in rows]
    if args.out and every:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with open(args.out, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=sorted({k for r in every for k in r}))
            w.writeheader()
            w.writerows(every)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
