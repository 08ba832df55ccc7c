"""What each script of scripts/ must have written at its tiny setting (tests/test_scripts.py):
`CHECKS[script](out, stdout)`, `out` the folder given as --out; here the tools' and the
figures' scripts and the helpers, the validations' in verificationchecks.py. Each bound says
where it comes from: the physics at that setting, a reference, or what was measured with a
margin."""

import csv
import json
import math
import struct
from pathlib import Path

import pytest

def registry(checks: dict):
    """The decorator `@check(script)` that enters a function into `checks`."""
    def check(script):
        def register(f):
            checks[script] = f
            return f
        return register
    return check


#: script name → its check (the tools' and the figures'; the validations': verificationchecks)
CHECKS = {}
check = registry(CHECKS)


def rows(path: Path) -> list[dict]:
    """A CSV's rows, numbers as floats."""
    def value(v):
        try:
            return float(v)
        except ValueError:
            return v
    with open(path) as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def columns(path: Path, names, nan_last=()) -> list[dict]:
    """The rows of a CSV whose header is exactly `names`, every number finite but in the last
    row of the columns `nan_last`."""
    table = rows(path)
    assert table and list(table[0]) == list(names), (path, list(table[0]) if table else None)
    for i, r in enumerate(table):
        for k, v in r.items():
            exempt = k in nan_last and i == len(table) - 1
            assert exempt or not isinstance(v, float) or math.isfinite(v), (path, i, k, v)
    return table


def png(path: Path, smallest=(400, 300)) -> None:
    """A PNG of at least `smallest` pixels and at most 6000 × 6000, not a blank canvas."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    width, height = struct.unpack(">II", data[16:24])
    assert smallest[0] <= width <= 6000 and smallest[1] <= height <= 6000, (path, width, height)
    assert len(data) > 10_000, (path, len(data))          # a blank figure compresses below


def claims(out: Path, title: str) -> dict:
    """claims.json: its title starts with `title`; quantity → the claim (ours, paper, agrees)."""
    data = json.loads((out / "claims.json").read_text())
    assert data["title"].startswith(title) and isinstance(data["setting"], dict), data["title"]
    for c in data["claims"]:
        assert {"quantity", "ours", "paper", "agrees"} <= set(c) and c["agrees"] in (True, False, None)
    return {c["quantity"]: c for c in data["claims"]}


def number(text: str) -> float:
    value = float(text)
    assert math.isfinite(value), text
    return value


@check("benchmark.py")
def _benchmark(out, stdout):
    (r,) = columns(out / "benchmark.csv", [
        "resolution", "dofs", "steps", "newton_per_step", "lu_per_step", "ordering",
        "krylov_per_newton", "s_per_step", "assembly_s", "linear_s", "factorisation_s",
        "other_s", "peak_rss_gib", "velocity_um_per_s", "rejected", "halvings"])
    assert r["resolution"] == "coarse" and r["dofs"] > 1000 and r["steps"] >= 2
    # LU: one factorisation and one Krylov iteration (preonly) per Newton iteration
    assert 1 <= r["newton_per_step"] <= 10 and r["lu_per_step"] == r["newton_per_step"]
    assert r["krylov_per_newton"] == 1 and r["ordering"] != "-"
    assert 0 < r["assembly_s"] < r["s_per_step"] and 0 < r["linear_s"] < r["s_per_step"]
    assert 0.05 < r["peak_rss_gib"] < 8
    # the cap is symmetric about x0: its centroid moves by the mesh's asymmetry alone, under
    # 0.1 µm in the run's 0.1 ms (measured 0.02 µm), 1000 µm/s
    assert abs(r["velocity_um_per_s"]) < 1000
    assert f"{r['dofs']:8.0f}" in stdout


@check("compare_runs.py")
def _compare_runs(out, stdout):
    report = json.loads((out / "differences.json").read_text())
    # the stored side-wall run against itself: its summary.json and timeseries.csv, all equal
    assert report["pairs"] == 2 and report["unpaired"] == [] and report["values"] > 100
    assert report["largest"] == 0.0 and report["above"] == []


@check("convergence.py")
def _convergence(out, stdout):
    base = out / "rigid_droplet" / "time"
    table = rows(base / "runs.csv")
    assert [r["label"] for r in table] == ["fixed 0.0001", "tol 0.1"]
    for r in table:
        assert r["status"] == "completed" and r["steps"] >= 2 and r["dofs"] > 1000
        # started as a 90° cap, 0.2 ms of its relaxation to 105° (~ 5 ms time unit)
        assert 90.0 <= r["alpha_L"] < 92.0, r
    # the one fixed-step run is the reference; the adaptive one's distance from it: measured
    # 0.0015°
    assert table[0]["error"] == 0.0 and table[1]["error"] < 0.05
    png(base / "work_precision.png")


@check("fig2.py")
def _fig2(out, stdout):
    got = claims(out, "fig2_3d (not run")
    for name in ("Oh", "eta_hat", "Pe", "zeta", "Upsilon"):       # the caption's numbers
        assert got[name]["agrees"] is True, got[name]
    # --quick is eps = 80 um, the caption's Cn = eps / R at eps = 20 um
    assert number(got["Cn"]["ours"]) == pytest.approx(0.125 * 80 / 20, rel=1e-4)
    for name in ("direction", "ridges", "symmetry"):
        assert got[name]["ours"] == "not run" and got[name]["agrees"] is None


def _history(out, figure):
    """The time series of Figs. 3-5 at --quick: 10 steps to 20 ms, finite (v_d, a slope fitted
    over a centred window, but at the last sample)."""
    table = columns(out / f"{figure}.csv", [
        "t_s", "x_c_um", "v_d_um_per_s", "uy_L_um", "uy_R_um", "alpha_L_avg_deg",
        "alpha_R_avg_deg", "window_s"], nan_last=("v_d_um_per_s",))
    assert len(table) == 10 and table[-1]["t_s"] == pytest.approx(0.02)
    png(out / f"{figure}.png")
    return table


def _mechanism(out, figure, x0, theta):
    """Figs. 3 and 5: the droplet barely moves in 20 ms, its angles stay near θ, no energy rise."""
    table = _history(out, figure)
    for r in table:
        assert abs(r["x_c_um"] - x0) < 5 and r["uy_L_um"] > 0 and r["uy_R_um"] > 0, r
        for side in ("alpha_L_avg_deg", "alpha_R_avg_deg"):
            assert abs(r[side] - theta) < 5, r
    got = claims(out, figure)
    v = number(got["velocity over the last half [um/s]"]["ours"])
    assert got["direction"]["ours"] == ("+x" if v > 0 else "-x")
    assert got["largest energy rise per step (relative)"]["agrees"] is True
    return table[-1], got


@check("fig3.py")
def _fig3(out, stdout):
    # θ = 105°, β = 60°: the left triple point is pulled up more (the paper's mechanism)
    last, got = _mechanism(out, "fig3", 300.0, 105.0)
    assert last["uy_L_um"] > 1.5 * last["uy_R_um"]
    assert got["u_y(L) / u_y(R) at the end"]["agrees"] is True


@check("fig5.py")
def _fig5(out, stdout):
    # θ = 75°: the right triple point is displaced more
    last, got = _mechanism(out, "fig5", 300.0, 75.0)
    assert last["uy_R_um"] > last["uy_L_um"]
    assert got["u_y(L) / u_y(R) at the end"]["agrees"] is True


@check("fig4.py")
def _fig4(out, stdout):
    last = _history(out, "fig4")[-1]
    # E rises from 5 to 50 kPa along x: the ridge, ~ 1/E, is higher on the softer left
    assert last["uy_L_um"] > last["uy_R_um"] > 0
    got = claims(out, "fig4")
    assert set(got) == {"direction", "v_d, 2nd and 3rd third of the run [um/s]",
                        "u_y(L), u_y(R) at t_end/3 and t_end [um]"}


@check("mesh_table.py")
def _mesh_table(out, stdout):
    (r,) = columns(out / "mesh_table.csv", ["scene", "resolution", "h_um", "eps_over_h", "cells",
                                            "vertices", "build_s"])
    # the coarse preset is h = eps/2 at the interface (eps = 20 um)
    assert (r["scene"], r["resolution"], r["h_um"], r["eps_over_h"]) == ("rigid_droplet", "coarse",
                                                                      10.0, 2.0)
    # Euler on a triangulated rectangle: cells = 2 V − (boundary vertices) − 2, between V and 2V
    assert r["vertices"] < r["cells"] < 2 * r["vertices"] and r["build_s"] > 0


@check("paper_claims.py")
def _paper_claims(out, stdout):
    stored = [c for f in sorted((Path(__file__).parent / "data" / "claims").rglob("claims.json"))
              for c in json.loads(f.read_text())["claims"]]
    table = [line for line in stdout.splitlines()
             if line.startswith("| fig") and not line.startswith("| figure |")]
    assert len(table) == len(stored) == 6
    assert "| fig3 | direction | +x | +x | agrees |" in table[0]
    counts = [sum(c["agrees"] is v for c in stored) for v in (True, False, None)]
    assert f"{counts[0]} agree, {counts[1]} differ, {counts[2]} not judged" in stdout


@check("scene_docs.py")
def _scene_docs(out, stdout):
    # the page it writes is the one kept in docs/
    page = Path(__file__).parents[1] / "docs" / "scenes.md"
    assert (out / "scenes.md").read_text() == page.read_text()


@check("stability.py")
def _stability(out, stdout):
    table = rows(out / "stability.csv")
    assert list(table[0]) == [
        "case", "status", "steps", "rejected", "newton_per_step", "min_det_F", "c_min", "c_max",
        "energy_rise", "mass_drift", "velocity_um_per_s", "wall_s", "completed"]
    cases = {r["case"]: r for r in table}
    assert sorted(cases) == sorted(["E = 1 kPa", "theta = 15 deg", "fixed dt = 0.01 s",
                                    "rho_inf = 0"])
    refused = cases.pop("theta = 15 deg")       # the thin cap, before any compute
    assert refused["status"].startswith("refused:") and "dissolve" in refused["status"]
    assert math.isnan(refused["steps"]) and refused["completed"] == "False"
    for case, r in cases.items():
        assert r["status"] == "completed" and r["completed"] == "True", r
        assert r["steps"] >= 10 and 1 <= r["newton_per_step"] <= 10, r
        # the layer never inverts, c stays within its bounds to a few %, the energy never
        # rises beyond the Newton tolerance and the mass is kept (measured: min det F 0.62,
        # c in -1e-4 … 1.011, no rise, drift 8e-10 at most)
        assert 0.3 < r["min_det_F"] <= 1.5 and -0.05 < r["c_min"] < r["c_max"] < 1.05, r
        assert r["energy_rise"] <= 1e-5 and r["mass_drift"] < 1e-6, r
        assert math.isfinite(r["velocity_um_per_s"]) and r["wall_s"] > 0, r
    assert cases["fixed dt = 0.01 s"]["steps"] >= 20              # 20 steps after the ramp
    page = (out / "stability.md").read_text().splitlines()
    assert len(page) == 2 + len(table) and all(f"| {c} |" in "\n".join(page) for c in cases)


@check("fig6a.py")
def _fig6a(out, stdout):
    a, b = columns(out / "fig6a.csv", ["theta_deg", "beta_deg", "v_um_per_s"])
    assert (a["theta_deg"], a["beta_deg"], b["theta_deg"], b["beta_deg"]) == (120, 60, 120, 120)
    # beta -> 180 - beta is the mirror image of the symmetric mesh: v -> -v to round-off
    assert abs(a["v_um_per_s"]) > 1 and b["v_um_per_s"] == pytest.approx(-a["v_um_per_s"], rel=1e-6)
    png(out / "fig6a.png")
    got = claims(out, "fig6a (2 of 2 runs completed)")
    assert got["max |v(t, b) + v(t, 180 - b)| / largest"]["agrees"] is True


@check("fig6b.py")
def _fig6b(out, stdout):
    low, high = columns(out / "fig6b.csv", ["k1_kPa", "v_um_per_s"])
    # theta = 120, beta = 40: +x, the faster the stiffer the fibers (the paper's rise)
    assert (low["k1_kPa"], high["k1_kPa"]) == (1, 6) and high["v_um_per_s"] > low["v_um_per_s"] > 0
    png(out / "fig6b.png")
    got = claims(out, "fig6b (2 of 2 runs completed)")
    rise = number(got["v from k1 = 1 to 6 kPa [%]"]["ours"])
    assert rise == pytest.approx(100 * (high["v_um_per_s"] / low["v_um_per_s"] - 1), abs=0.1)
    # the scene's unresolved note, beside the claims and in their setting
    assert "note: the velocity has no converged value in h at the contact lines" in stdout
    assert "no converged value" in json.loads((out / "claims.json").read_text())["setting"]["note"]


@check("fig6c.py")
def _fig6c(out, stdout):
    soft, stiff = columns(out / "fig6c.csv", ["E_Pa", "zeta", "v_um_per_s"])
    # zeta = gamma / (E R), R = 180 um: 0.068 and 0.0026; the stiffer layer slows the droplet
    assert (soft["E_Pa"], stiff["E_Pa"]) == (3760, 98000)
    assert soft["zeta"] == pytest.approx(0.046 / (3760 * 180e-6), rel=1e-6)
    assert soft["v_um_per_s"] > stiff["v_um_per_s"] > 0
    for name in ("fig6c.png", "fig6d.png"):
        png(out / name)
    got = claims(out, "fig6c (2 of 2 runs completed)")
    ratios = [number(got[f"u_y(L) over u_y(R) at zeta = {z} [%]"]["ours"]) for z in ("0.068", "0.0026")]
    assert ratios[0] > ratios[1] > 0              # the left ridge the higher, less so when stiff


@check("steady_replay.py")
def _steady_replay(out, stdout):
    import numpy as np
    # the stored side-wall run (0.1 s, the droplet slowing from 8 to 2.6 um/s): with windows of
    # 0.01 s and a 20 % tolerance it is steady after 0.05 s; its v is x_c's change over the
    # last three windows, recomputed here, and the reference its secant over 0.05-0.1 s
    row = [c.strip() for c in stdout.strip().splitlines()[-1].strip("|").split("|")]
    assert row[2] == "steady" and row[8] == "False", row
    stop, (v, bar), ref = float(row[3]), map(float, row[4].split(" ± ")), float(row[6])
    series = rows(Path(__file__).parent / "data" / "runs" / "side_wall" / "timeseries.csv")
    t, x = (np.array([r[k] for r in series]) for k in ("t_s", "x_c_um"))
    assert 0.03 <= stop < 0.1 and np.min(abs(t - stop)) < 1e-4      # a step's end
    assert v == pytest.approx((x[np.argmin(abs(t - stop))] - np.interp(stop - 0.03, t, x)) / 0.03,
                              abs=0.06)
    assert ref == pytest.approx((np.interp(0.1, t, x) - np.interp(0.05, t, x)) / 0.05, abs=0.06)
    assert 0 < bar < 0.2 * v and v > ref    # still slowing: the stop's v is above the later one


@check("contact_line_study.py")
def _contact_line_study(out, stdout):
    import sys
    import numpy as np
    # the stored side-wall run (rigid wall, medium mesh h = eps/3, 0.1 s): one row, its velocity
    # x_c's change over 0.05-0.1 s, x_c linear between the steps, recomputed here
    (row,) = rows(out / "study.csv")
    series = rows(Path(__file__).parent / "data" / "runs" / "side_wall" / "timeseries.csv")
    t, x = (np.array([r[k] for r in series]) for k in ("t_s", "x_c_um"))
    at = lambda s: np.interp(s, t, x)  # noqa: E731
    assert row["v_um_per_s"] == pytest.approx((at(0.1) - at(0.05)) / 0.05, rel=1e-9)
    assert row["v_error"] == pytest.approx(abs(at(0.1) - 2 * at(0.075) + at(0.05)) / 0.05, rel=1e-9)
    assert row["h_cl_um"] == pytest.approx(40 / 3) and row["eps_over_h"] == pytest.approx(3)
    assert 0 < row["v_error"] < abs(row["v_um_per_s"]) and row["steps"] == len(series)
    # the observed order and Richardson value of v = 100 - 50 (h/eps)^2 at eps/h = 3, 4, 16/3
    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    from contact_line_study import richardson
    sizes = [{"eps_over_h": n, "v_um_per_s": 100 - 50 / n**2} for n in (3, 4, 16 / 3)]
    assert "observed order 2.00; Richardson v = 100 um/s" in richardson(sizes)
    assert "no observed order" in richardson(sizes[:2] + [{"eps_over_h": 6, "v_um_per_s": 0.0}])
    growing = [{"eps_over_h": n, "v_um_per_s": v} for n, v in ((4.5, 270), (6, 285), (8, 359))]
    assert "no observed order: the changes grow" in richardson(growing)
    assert "the same size" in richardson([growing[0], growing[0], dict(growing[0], v_um_per_s=1)])


@check("wall_traction.py")
def _wall_traction(out, stdout):
    import re
    import numpy as np
    from fibrotaxis.analysis import observables as O
    from fibrotaxis.meshes import tags as T
    from fibrotaxis.run.driver import restored
    table = columns(out / "wall_traction.csv", ["x_m", "fx_N_per_m", "fy_N_per_m"])
    x, fx, fy = (np.array([r[k] for r in table]) for k in ("x_m", "fx_N_per_m", "fy_N_per_m"))
    # the nodes' forces add up to the run's consistent force on the surface
    problem = restored(out / "run")
    d = problem.dimless
    total = O.reaction(problem, (T.SURFACE,)) * d.stress * d.length
    assert [fx.sum(), fy.sum()] == pytest.approx(total, rel=1e-9, abs=1e-12 * np.abs(fy).sum())
    # the mirrored mesh and cap (box 1 mm wide): no net sideways force, and each node's
    # mirror image pulls alike
    assert abs(fx.sum()) < 1e-6 * np.abs(fx).sum() and np.all(np.diff(x) > 0)
    assert np.interp(1e-3 - x, x, fy) == pytest.approx(fy, abs=1e-9 * np.abs(fy).max())
    # the printed stretch is the CSV's: the window 284-322 um, half its force from the start
    total_w, length, start = (float(v) for v in re.search(
        r"x = 284.0-322.0 um: (\S+) N/m; 50% of it within (\S+) um from x = (\S+) um",
        stdout).groups())
    inside = (x >= 284e-6) & (x <= 322e-6)
    assert fy[inside].sum() == pytest.approx(total_w, rel=1e-3)
    held = (x >= start * 1e-6 - 5e-9) & (x <= (start + length) * 1e-6 + 5e-9)
    assert fy[held].sum() >= 0.5 * total_w * (1 - 1e-3) and held.sum() >= 1
    # no shorter stretch does: one node fewer at either end falls below half
    idx = np.flatnonzero(held)
    for fewer in (idx[1:], idx[:-1]):
        assert fewer.size == 0 or fy[fewer].sum() < 0.5 * total_w
