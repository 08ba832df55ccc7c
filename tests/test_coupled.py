"""The monolithic FSI on coarse 2D meshes (eps = 40 µm, Δt = 5 ms, 50 ms of motion): outputs,
the ridge asymmetry that drives fibrotaxis, conservation, mesh validity. The velocity checks
need the medium mesh (test_moves_to_plus_x_on_the_medium_mesh)."""

import csv
import json

import numpy as np
import pytest

from fibrotaxis import scene
from fibrotaxis.analysis.diagnostics import energy_budget
from fibrotaxis.run.record import DROPLET_COLUMNS as COLUMNS
from fibrotaxis.run.driver import run_scene
from meshtools import COARSE

CHEAP = {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3, "outputs.every": 5,
         "numerics.time_stepping": "fixed"}


def _run(tmp_path_factory, name, overrides, t_end=0.05):
    out = tmp_path_factory.mktemp(name)
    s = scene.load("fig3", dict(CHEAP, **overrides))
    summary = run_scene(s, out, t_end, progress=False)
    with open(out / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    return out, summary, rows


@pytest.fixture(scope="module")
def fig3(tmp_path_factory):
    return _run(tmp_path_factory, "fig3", {})


@pytest.fixture(scope="module")
def fig5(tmp_path_factory):
    return _run(tmp_path_factory, "fig5", {"wetting.theta_deg": 75.0})


def test_outputs_follow_the_contract(fig3):
    out, summary, rows = fig3
    for name in ("summary.json", "timeseries.csv", "fields.xdmf", "fields.h5", "interface.csv",
                 "final.png", "history.png", "droplet.png", "droplet.csv", "scene.toml", "run.json"):
        assert (out / name).stat().st_size > 0, name
    on_disk = json.loads((out / "summary.json").read_text())
    for key in ("velocity_um_per_s", "travel_um", "steps", "newton_iterations",
                "newton_iterations_rejected", "wall_s",
                "t_end_s", "mass_drift_rel", "energy_increase_max", "dimensionless",
                "parameters", "versions", "status"):
        assert key in on_disk, key
    assert on_disk["status"] == "completed" and on_disk["t_end_s"] == pytest.approx(0.05)
    assert list(rows[0]) == COLUMNS and len(rows) == summary["steps"]
    assert np.isfinite(summary["velocity_um_per_s"])


def test_fig3_left_ridge_is_higher(fig3):
    """θ = 105°, β = 60°: the left triple point is displaced more (2.80 µm against 1.51 µm at
    50 ms on this mesh, 3.01 against 1.36 on the medium one; paper Fig. 3C)."""
    last = fig3[2][-1]
    assert float(last["uy_L_um"]) > 1.5 * float(last["uy_R_um"]) > 0


def test_fig5_right_ridge_is_higher(fig5):
    """θ = 75°: now the right triple point is displaced more (paper Fig. 5C)."""
    last = fig5[2][-1]
    assert float(last["uy_R_um"]) > float(last["uy_L_um"]) > 0


@pytest.mark.parametrize("run", ["fig3", "fig5"])
def test_conservation_and_energy(run, request):
    """Mass ∫ J c dX: the integrator advances J c itself (GeneralizedAlpha.track), so the drift
    is the Newton tolerance's: 4.8e-10 over 16 steps at the paper's tolerances (3e-6 with the
    chain rule J ċ + J̇ c), 1.4e-14 with tight ones (test_no_drift...); the total free energy
    (kinetic, capillary, wall, elastic) never rises from step to step."""
    _, summary, rows = request.getfixturevalue(run)
    assert summary["mass_drift_rel"] < 2e-9
    energy = [float(r["energy"]) for r in rows]
    assert energy[-1] < energy[0] and summary["energy_increase_max"] < 1e-9


@pytest.mark.parametrize("run", ["fig3", "fig5"])
def test_the_energy_law_is_closed(run, request):
    """dE/dt = −D + S (viscous and diffusive dissipation D, the wall energy's stretch source S):
    after the start-up (20 ms) the free energy falls by what D takes, less S, to 7 % (Fig. 3)
    and 1.1 % (Fig. 5) of ∫D dt on this mesh (medium: 4.7 %, 1.3 %). With the paper's Korteweg
    stress 99.8 % of ∫D dt is not paid by the energy: its parasitic currents are fed by the
    discretisation (README, "Capillary force")."""
    _, _, rows = request.getfixturevalue(run)
    late = [r for r in rows if float(r["t_s"]) >= 0.02]
    budget = energy_budget(*([float(r[k]) for r in late] for k in
                             ("t_s", "energy", "dissipation_per_s", "wall_source_per_s")))
    assert budget["dissipated"] > 0
    assert abs(budget["residual"]) < 0.15 * budget["dissipated"]


WITH_SURFACE_STRESS = {"scene.physics": ["navier_stokes", "cahn_hilliard", "wetting", "solid",
                                         "fibers", "mesh_motion", "surface_stress"],
                       "wetting.form": "variational", "surface_stress.gamma_sv": 0.023}


@pytest.fixture(scope="module")
def fig3_surface_stress(tmp_path_factory):
    return _run(tmp_path_factory, "fig3ss", WITH_SURFACE_STRESS)


def test_the_surface_stress_closes_the_energy_law(fig3_surface_stress):
    """With the solid's surface stress γ_SV + γ_w(c) (γ_SV = γ/2) and the variational wall
    condition, nothing does work on the system: S = 0 and the energy, which now counts the dry
    surface's γ_SV da, falls by ∫D dt, to the time error's 4.4 % after the start-up (7.0 % for
    the paper's model with its source S). With the wrong sign (a compressed surface) the run
    stops at 0.23 ms, its steps collapsing in Newton."""
    _, summary, rows = fig3_surface_stress
    assert summary["status"] == "completed" and summary["energy_increase_max"] < 1e-9
    assert all(float(r["wall_source_per_s"]) == 0.0 for r in rows)
    late = [r for r in rows if float(r["t_s"]) >= 0.02]
    budget = energy_budget(*([float(r[k]) for r in late] for k in
                             ("t_s", "energy", "dissipation_per_s", "wall_source_per_s")))
    assert budget["dissipated"] > 0 and abs(budget["residual"]) < 0.08 * budget["dissipated"]


@pytest.mark.slow
def test_the_surface_stress_holds_the_isotropic_ridge(tmp_path_factory):
    """The catalogue's isotropic layer (k₁ = 0, E = 5 kPa; medium mesh, tol 3e-2): without a
    surface stress its ridges grow past 12 µm and a fluid cell turns over at 8.5 ms; with the
    surface stress γ_w(c) (γ_SV = 0) they settle at 8.6 and 8.8 µm by 6 ms and stay there
    (8.60, 8.79 at 30 ms). Bounds: completes, below 10 µm, within 2 % from 10 to 30 ms."""
    _, summary, rows = _run(tmp_path_factory, "isotropic", dict(
        WITH_SURFACE_STRESS, **{"fibers.k1": 0.0, "wetting.form": "gradient",
                                "surface_stress.gamma_sv": 0.0, "numerics.resolution": "medium",
                                "numerics.time_stepping": "adaptive",
                                "numerics.time_tolerance": 3e-2}), t_end=0.03)
    assert summary["status"] == "completed"
    late = [r for r in rows if float(r["t_s"]) >= 0.01]
    for side in ("uy_L_um", "uy_R_um"):
        heights = [float(r[side]) for r in late]
        assert max(heights) < 10.0 and max(heights) < 1.02 * min(heights), (side, heights)


def _symmetric_run(tmp_path_factory, beta):
    out = tmp_path_factory.mktemp(f"mirror{int(beta)}")
    s = scene.load("fig6a", {**COARSE, "numerics.eps": 50e-6, "numerics.dt": 5e-3,
                             "fibers.beta_deg": beta, "numerics.time_stepping": "fixed",
                             "outputs.fields": False, "outputs.pictures": False,
                             "numerics.newton_rtol": 1e-10, "numerics.newton_atol": 1e-11,
                             "numerics.newton_stol": 0.0})
    run_scene(s, out, 3.5e-4, progress=False)   # the three first (ramp) steps: 0.01, 0.02, 0.04 dt
    with open(out / "timeseries.csv") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def test_mirror_symmetry_of_the_fiber_angle(tmp_path_factory):
    """Droplet at the centre of a mirror-symmetric mesh (the Fig. 6A set-up): β and 180° − β
    are mirror images, so x_c − L/2 changes sign and the left and right triple points swap
    (to round-off with tight Newton tolerances; this test found the pressure gauge that broke it;
    the paper's text writes 180 − 2β, a typo)."""
    a, b = (_symmetric_run(tmp_path_factory, beta) for beta in (60.0, 120.0))
    assert len(a) == len(b) == 3
    for ra, rb in zip(a, b):
        assert ra["t_s"] == rb["t_s"]
        shift = ra["x_c_um"] - 500.0
        assert abs(shift) > 1e-3 and (rb["x_c_um"] - 500.0) == pytest.approx(-shift, rel=1e-7)
        assert rb["uy_R_um"] == pytest.approx(ra["uy_L_um"], rel=1e-8)
        assert rb["uy_L_um"] == pytest.approx(ra["uy_R_um"], rel=1e-8, abs=1e-10)
        assert rb["alpha_R_deg"] == pytest.approx(ra["alpha_L_deg"], rel=1e-8)


@pytest.mark.parametrize("overrides", [{"fibers.k1": 0.0}, {"fibers.beta_deg": 90.0},
                                       {"fibers.beta_deg": 0.0}, {"wetting.theta_deg": 90.0,
                                                                  "fibers.k1": 0.0}])
def test_no_drift_when_the_set_up_is_mirror_symmetric(tmp_path_factory, overrides):
    """Isotropic, or fibers at 0° or 90°, droplet at the centre of a mirror-symmetric mesh: the
    centroid stays at L/2 to round-off and the ridges are equal."""
    out = tmp_path_factory.mktemp("nodrift")
    s = scene.load("fig6a", dict({**COARSE, "numerics.eps": 50e-6, "numerics.dt": 5e-3,
                                  "numerics.time_stepping": "fixed", "outputs.fields": False,
                                  "outputs.pictures": False,
                                  "numerics.newton_rtol": 1e-10, "numerics.newton_atol": 1e-11,
                                  "numerics.newton_stol": 0.0}, **overrides))
    summary = run_scene(s, out, 3.5e-4, progress=False)
    with open(out / "timeseries.csv") as f:
        last = {k: float(v) for k, v in list(csv.DictReader(f))[-1].items()}
    assert summary["mass_drift_rel"] < 1e-12       # tight Newton: the mass to round-off
    assert abs(last["x_c_um"] - 500.0) < 1e-8
    assert last["uy_L_um"] == pytest.approx(last["uy_R_um"], rel=1e-8)


def test_regression_of_the_coarse_fig3_run(fig3):
    """Ridge heights, angles, centroid and velocity against stored values (tests/data)."""
    import tomllib
    from pathlib import Path
    stored = tomllib.loads((Path(__file__).parent / "data" / "regression.toml").read_text())
    _, summary, rows = fig3
    got = {k: float(v) for k, v in rows[-1].items()}
    got["velocity_um_per_s"] = summary["velocity_um_per_s"]
    for key, ref in stored["fig3_coarse_50ms"].items():
        assert got[key] == pytest.approx(ref["value"], rel=ref.get("rel"), abs=ref.get("abs")), key


def _durotaxis(tmp_path_factory, label, overrides):
    out = tmp_path_factory.mktemp(label)
    s = scene.load("fig4_durotaxis", dict({
        **COARSE, "numerics.eps": 50e-6, "numerics.dt": 5e-3, "numerics.time_stepping": "fixed",
        "numerics.resolution": "medium", "outputs.fields": False, "outputs.pictures": False},
        **overrides))
    summary = run_scene(s, out, 0.2, progress=False)
    with open(out / "timeseries.csv") as f:
        return summary, [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def _mean_velocity(rows, t0, t1):
    """(x_c(t1) − x_c(t0)) / (t1 − t0) at the first rows at or after t0 and t1 [µm/s]."""
    a, b = (next(r for r in rows if r["t_s"] >= t - 1e-12) for t in (t0, t1))
    return (b["x_c_um"] - a["x_c_um"]) / (b["t_s"] - a["t_s"])


def test_durotaxis_moves_toward_the_stiffer_side(tmp_path_factory):
    """Fig. 4: isotropic, E linear 5 → 50 kPa, θ = 120° (ε = 50 µm, medium mesh, Δt = 5 ms),
    against the same droplet on a uniform 5 kPa layer. Started 144 µm from the left wall, the
    droplet is drawn toward the wall (its mirror image under the slip/roller wall) on a soft
    layer: −15.8 µm/s on the uniform one over 0.1–0.2 s. The gradient pushes it toward the
    stiffer side: +6.5 µm/s, i.e. +22 µm/s relative to the uniform layer; the soft-side ridge
    is the higher (2.73 against 1.22 µm). Bound: +10 µm/s. It slows down (paper): 8.1 µm/s over
    0.055–0.095 s, 6.25 over 0.155–0.195 s; bound: 10 % slower. (On the coarse mesh, h = ε/2,
    the contact lines pin.)"""
    graded, rows = _durotaxis(tmp_path_factory, "durotaxis", {})
    uniform, _ = _durotaxis(tmp_path_factory, "uniform", {"solid.E_right": 5e3})
    assert graded["velocity_um_per_s"] - uniform["velocity_um_per_s"] > 10.0
    assert _mean_velocity(rows, 0.055, 0.095) > 1.1 * _mean_velocity(rows, 0.155, 0.195) > 0
    last = rows[-1]
    assert last["uy_L_um"] > 1.5 * last["uy_R_um"] > 0


def test_adaptive_steps_grow_through_the_start_and_agree_with_fixed_steps(fig3, tmp_path_factory):
    """Error-controlled steps (tol 1e-2, first step the paper's 25 µs): ~100× growth by 50 ms,
    every step's estimate within the tolerance, and the same ridges and centroid as the fixed
    5 ms run (whose own time error is ~0.1 µm in x_c here, scripts/convergence.py time)."""
    _, summary, rows = _run(tmp_path_factory, "adaptive", {
        "numerics.time_stepping": "adaptive", "numerics.dt": 25e-6,
        "numerics.time_tolerance": 1e-2})
    dts = [float(r["dt_s"]) for r in rows]
    assert dts[0] == pytest.approx(25e-6) and max(dts) > 100 * dts[0]
    assert all(float(r["err_est"]) <= 1.0 for r in rows)
    assert summary["error"]["time_error_estimate"] > 0 and summary["status"] == "completed"
    fixed, adaptive = fig3[2][-1], rows[-1]
    for key, tol in (("uy_L_um", 0.01), ("uy_R_um", 0.05)):
        assert float(adaptive[key]) == pytest.approx(float(fixed[key]), rel=tol), key
    assert float(adaptive["x_c_um"]) == pytest.approx(float(fixed["x_c_um"]), abs=0.3)


@pytest.mark.parametrize("name, t_end, v_min", [
    ("fig3", 0.1, 8.0), ("fig5", 0.1, 3.0),
    pytest.param("fig3", 0.4, 10.0, marks=pytest.mark.slow)])
def test_moves_to_plus_x_on_the_medium_mesh(tmp_path, name, t_end, v_min):
    """Medium mesh (h = ε/3), ε = 40 µm, fixed 5 ms: the left ridge is higher for θ = 105°
    (Fig. 3) and the right one for θ = 75° (Fig. 5), and the droplet moves to +x (paper, both).
    Measured over the last half (centroid of the liquid indicator): Fig. 3 +27 µm/s, Fig. 5
    +10 µm/s at 0.1 s (with the variational wall condition Fig. 5 moves −x, README). The bounds
    are about a third: the sign and the magnitude, not the digits. On the coarse mesh (ε/2)
    Fig. 5's contact lines pin (−39 µm/s at 50 ms, the start)."""
    s = scene.load(name, dict(CHEAP, **{"numerics.resolution": "medium", "outputs.fields": False,
                                        "outputs.pictures": False}))
    summary = run_scene(s, tmp_path, t_end, progress=False)
    with open(tmp_path / "timeseries.csv") as f:
        last = {k: float(v) for k, v in list(csv.DictReader(f))[-1].items()}
    high, low = ("uy_L_um", "uy_R_um") if name == "fig3" else ("uy_R_um", "uy_L_um")
    assert last[high] > 1.5 * last[low] > 0
    assert summary["velocity_um_per_s"] > v_min
