"""What the validation scripts of scripts/ must have written at their tiny settings
(tests/test_scripts.py; the helpers and the other scripts' checks: scriptchecks.py)."""

import json
import math

import pytest

from scriptchecks import claims, columns, number, png, registry, rows

#: script name → its check
CHECKS = {}
check = registry(CHECKS)


@check("capillary_tube.py")
def _capillary_tube(out, stdout):
    table = columns(out / "positions.csv", ["Ca", "t", "x_contact_line", "x_tip"])
    t = [r["t"] for r in table]
    assert {r["Ca"] for r in table} == {6e-3} and t == sorted(t) and t[-1] == pytest.approx(0.03)
    # lengths in R_c, times in eta1 R_c / gamma: the meniscus starts at 1.25 R_c and moves at
    # most at the capillary speed gamma/eta1 (1 R_c per time unit)
    for r in table:
        for key in ("x_contact_line", "x_tip"):
            assert abs(r[key] - 1.25) < 0.01 + r["t"], (key, r)
    png(out / "profiles.png")
    got = claims(out, "capillary_tube")
    for name in ("Ca_cl", "Ca_tip"):
        speed = number(got[f"{name} / Ca at Ca = 0.006"]["ours"]) * 6e-3
        assert abs(speed) < 1, (name, speed)


@check("turek_hron.py")
def _turek_hron(out, stdout):
    from fibrotaxis.verification.benchmarks import TUREK_HRON
    study = json.loads((out / "study.json").read_text())
    level = study["cfd1"]["2"]
    assert set(level) == {"drag_N_per_m", "lift_N_per_m", "dofs", "wall_s"}
    # CFD1 on the coarse mesh: the test's 1.5 % (tests/test_benchmarks.py; measured −0.28 %,
    # −0.56 %)
    for key, ref in TUREK_HRON["turek_hron_cfd1"].items():
        assert level[key] == pytest.approx(ref, rel=0.015), (key, level[key])


@check("verify_fluid.py")
def _verify_fluid(out, stdout):
    tables = json.loads((out / "verify_fluid.json").read_text())
    (laplace,) = tables["laplace"]
    # Laplace's law dp R = 1, less the diffuse interface's share at Cn = 0.25 (measured 0.968);
    # the phase field conserves its mass to round-off
    assert 0.9 < laplace["dp"] * laplace["R_eq"] < 1.05 and laplace["mass_drift"] < 1e-12
    korteweg, potential = tables["parasitic"]
    assert (korteweg["form"], potential["form"]) == ("korteweg", "potential")
    # the c grad(mu) form's parasitic currents are the smaller (measured 0.0072 against 0.11)
    assert potential["max_speed"] < 0.2 * korteweg["max_speed"] < 0.1
    assert max(korteweg["energy_rise"], potential["energy_rise"]) < 1e-8
    (flat,) = tables["flat"]
    # at rest to the spurious currents: measured 1.7e-4 on dolfinx 0.5.2, 1.4e-3 on 0.9.0
    assert flat["max_speed"] < 5e-3
    for r in tables["sessile"]:
        # started at 90°, it has moved towards theta by 0.02 time units, not past it
        assert 0 < (r["angle_deg"] - 90.0) / (r["theta_deg"] - 90.0) < 0.1, r
        assert r["mass_drift"] < 1e-12, r


@check("verify_time_and_solid.py")
def _verify_time_and_solid(out, stdout):
    tables = json.loads((out / "verify_time_and_solid.json").read_text())
    orders = {label: r["order"][-1] for label, r in tables["oscillator"].items()}
    # generalized-alpha is second order at every rho_inf, backward Euler first
    for label in ("rho_inf = 0", "rho_inf = 0.5", "rho_inf = 1"):
        assert orders[label] == pytest.approx(2.0, abs=0.05), (label, orders)
    assert orders["backward Euler"] == pytest.approx(1.0, abs=0.1), orders
    for rho, radius in tables["spectral_radius"].items():       # rho_inf is what it says
        assert radius == pytest.approx(float(rho), abs=1e-4), (rho, radius)
    drift = tables["energy_drift"]["isotropic, rho_inf = 1.0"]   # no numerical damping: dt^2
    assert drift[0] / drift[1] > 3 and drift[1] / drift[2] > 3, drift
    for name, order in (("P1", 2.0), ("P2", 3.0)):               # L2 orders of P1 and P2
        assert tables["manufactured"][name]["order"][-1] == pytest.approx(order, abs=0.05)
    locking = {(r["nu"], r["degree"]): r["error"] for r in tables["locking"]}
    assert locking[0.499, 1] > 0.5 and locking[0.499, 2] < 0.05, locking   # P1 locks, P2 not
    for r in tables["stiff"]:
        assert r["status"].split(" ")[0] in ("converged", "stopped:", "failed"), r
        assert all(math.isfinite(r[k]) for k in ("exponent", "min_J")), r


@check("static_wetting.py")
def _static_wetting(out, stdout):
    (r,) = rows(out / "ridges.csv")
    assert (r["E_kPa"], r["eps_um"], r["h_um"], r["base"], r["status"], r["small_strain"]) == (
        30.0, 24.0, 12.0, "roller", "completed", "True")
    # 2 us from rest, well within the relaxation time eta/E = 47 us: the ridge has begun to
    # rise (measured 1.2 % of the reference)
    assert 0 < r["height_um"] < 0.1 * r["ref_height_um"]
    # the reference on rollers stands a quarter above the bonded layer's (1.49, 1.19 um)
    assert 1.15 < r["ref_height_um"] / r["bonded_height_um"] < 1.35
    assert abs(r["peak_um"] - r["ref_peak_um"]) < r["eps_um"] / 2 and r["fwhm_um"] > 0
    png(out / "profiles.png")
    (claim,) = claims(out, "static_wetting").values()
    assert number(claim["ours"]) == pytest.approx(r["height_um"] / r["ref_height_um"], abs=6e-4)


@check("turek_hron_periodic.py")
def _turek_hron_periodic(out, stdout):
    from fibrotaxis.verification.benchmarks import TUREK_HRON_PERIODIC
    table = json.loads((out / "periodic.json").read_text())
    csm3 = table["csm3"]
    assert csm3["status"] == "completed" and csm3["steps"] >= 100 and csm3["dofs"] > 1000
    # the flag's first swing against Turek & Hron's CSM3 at this setting (coarse, dt = 0.02 s,
    # one period): amplitudes -2.4 % (u_x) and -0.9 % (u_y), frequencies +0.3 % and -0.7 %
    # measured; bounds about twice those
    for key, (mean, amplitude, frequency) in TUREK_HRON_PERIODIC["turek_hron_csm3"].items():
        got = csm3["measured"][key]
        assert got["periods"] == 1, got
        assert got["mean"] == pytest.approx(mean, rel=0.05), (key, got)
        assert got["amplitude"] == pytest.approx(amplitude, rel=0.05), (key, got)
        assert got["frequency"] == pytest.approx(frequency, rel=0.02), (key, got)
