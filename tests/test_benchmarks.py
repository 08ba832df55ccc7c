"""The Turek–Hron cases against the published references (fibrotaxis.verification.benchmarks):
the steady ones (CSM1, FSI1 on the coarse mesh; CFD1, CSM1, FSI1 on the medium one), and the
periodic states (mean ± amplitude [frequency], fibrotaxis.analysis.diagnostics.oscillation) of
the flag alone under gravity (CSM3) and the self-excited flag (FSI2).

Tolerances come from the mesh study of scripts/turek_hron.py (README, "Turek–Hron"): h = t/n
at the cylinder and flag (t the flag thickness), n = 2, 3, 4.5, 6.75, 10.125."""

import csv
import json

import numpy as np
import pytest

from fibrotaxis import scene
from fibrotaxis.analysis.diagnostics import oscillation
from fibrotaxis.run.driver import run_scene
from fibrotaxis.run.record import CHANNEL_COLUMNS
from fibrotaxis.verification.benchmarks import TUREK_HRON, TUREK_HRON_PERIODIC

CASES = ["turek_hron_cfd1", "turek_hron_csm1", "turek_hron_fsi1"]
QUIET = {"outputs.fields": False, "outputs.pictures": False}


def _run(tmp_path, name, resolution="coarse"):
    s = scene.load(name, dict(QUIET, **{"numerics.resolution": resolution}))
    summary = run_scene(s, tmp_path, progress=False)
    assert summary["status"] == "completed"
    return summary


def _errors(summary, name):
    return {k: (summary[k] - ref) / abs(ref) for k, ref in TUREK_HRON[name].items()}


@pytest.mark.parametrize("name", ["turek_hron_csm1", "turek_hron_fsi1"])
def test_coarse_mesh_within_one_and_a_half_percent(name, tmp_path):
    """CI: the coarse mesh (h = t/2, 15k dofs, one steady solve of 5-6 Newton iterations).
    Measured errors there: CSM1 u_x −0.72 %, u_y −0.42 %; FSI1 u_x −0.47 %, u_y −0.82 %,
    drag −0.31 %, lift −0.22 %; the coarse-to-finest change is at most 1.1 % (FSI1 u_y), so
    1.5 % bounds the coarse mesh's error with a margin while a wrong modulus (plane stress
    instead of plane strain: λ 30 % lower) or load fails it."""
    summary = _run(tmp_path, name)
    for key, err in _errors(summary, name).items():
        assert abs(err) < 0.015, (key, err)
    with open(tmp_path / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == CHANNEL_COLUMNS and len(rows) == summary["steps"]
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    for key in ("ux_A_m", "uy_A_m", "drag_N_per_m", "lift_N_per_m", "force_method", "steps",
                "newton_iterations", "wall_s", "dofs", "numbers", "status"):
        assert key in on_disk, key
    assert float(rows[-1]["uy_A_m"]) == on_disk["uy_A_m"] or \
        float(rows[-1]["uy_A_m"]) == pytest.approx(on_disk["uy_A_m"], rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_medium_mesh_within_one_percent(name, tmp_path):
    """The medium mesh (h = t/3) against Turek & Hron within 1 %, the issue's aim. Measured
    there: CFD1 drag −0.16 %, lift +0.00 %; CSM1 u_x −0.34 %, u_y −0.20 %; FSI1 u_x −0.29 %,
    u_y −0.23 %, drag −0.19 %, lift +0.35 %; the finer levels of the study stay within 0.35 %
    of the references, so the 1 % bound is about three times the medium mesh's error."""
    summary = _run(tmp_path, name, "medium")
    for key, err in _errors(summary, name).items():
        assert abs(err) < 0.01, (key, err)


def test_oscillation_of_a_sampled_sine():
    """mean ± amplitude [frequency] of m + a sin(2π f t) sampled at f Δt = 1/200: exact to the
    sampling of the peaks, (π f Δt)²/2 = 1.2e-4 relative, and the crossings' linear
    interpolation."""
    t = np.arange(0.0, 10.0, 0.005)
    got = oscillation(t, 0.3 + 2.0 * np.sin(2 * np.pi * 1.0 * t), periods=3)
    assert got["mean"] == pytest.approx(0.3, abs=3e-4)
    assert got["amplitude"] == pytest.approx(2.0, rel=2e-4)
    assert got["frequency"] == pytest.approx(1.0, rel=1e-6)
    with pytest.raises(ValueError, match="periods"):
        oscillation(t[:300], np.sin(2 * np.pi * t[:300]), periods=3)


def test_csm3_swings_at_the_benchmark_frequency(tmp_path):
    """CSM3, the flag alone released under gravity, coarse mesh, Δt = 0.01 s, ρ∞ = 1 (no
    numerical damping), its first period. Measured on this mesh with Δt = 0.005 over 2 periods:
    u_y(A) = −64.58 ± 64.63 mm [1.096 Hz] against −63.61 ± 65.16 mm [1.0995 Hz] (amplitude
    −0.8 %, frequency −0.3 %), u_x(A) amplitude +1.7 %. Bounds: 3 % on the amplitudes, 1 % on
    the frequency; a wrong density (ρₛ of the fluid's scale) or modulus moves the frequency by
    its square root."""
    s = scene.load("turek_hron_csm3", dict(QUIET, **{"numerics.resolution": "coarse",
                                                     "numerics.dt": 0.01}))
    summary = run_scene(s, tmp_path, 1.75, progress=False)
    assert summary["status"] == "completed" and summary["lift_N_per_m"] is None
    with open(tmp_path / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t_s"]) for r in rows]
    # released at once: the inflow's ramp is not gravity's, and the record says so
    assert {float(r["load"]) for r in rows} == {1.0}
    for key, (mean, amplitude, frequency) in TUREK_HRON_PERIODIC["turek_hron_csm3"].items():
        got = oscillation(t, [float(r[key]) for r in rows], periods=1)
        assert got["amplitude"] == pytest.approx(amplitude, rel=0.03), (key, got)
        assert got["frequency"] == pytest.approx(frequency, rel=0.01), (key, got)


@pytest.mark.slow
def test_fsi2_swings_through_its_first_periods(tmp_path):
    """FSI2, coarse mesh, Δt = 4 ms, 10 s (~15 min): the flag starts to swing by itself and
    reaches the benchmark's amplitude. Before the Jacobian-stiffened mesh extension (ξ = 2, the
    scene's) its steps collapsed at 8.52 s (fluid cells at the tip). Measured: u_y(A) over the
    last two periods 0.86 ± 83.7 mm [1.937 Hz] against 1.23 ± 80.6 mm [2.0] (12 s: 84.4 mm,
    1.931 Hz; the medium mesh the same to 1.4 %). The far field at 8 h, not the scene's 2 h,
    keeps it at 15k dofs. Bounds: amplitude within 6 %, frequency within 5 %."""
    s = scene.load("turek_hron_fsi2", dict(QUIET, **{"numerics.resolution": "coarse",
                                                     "numerics.far_size_ratio": 8.0,
                                                     "numerics.time_stepping": "fixed",
                                                     "numerics.dt": 4e-3}))
    assert run_scene(s, tmp_path, 10.0, progress=False)["status"] == "completed"
    with open(tmp_path / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    got = oscillation([float(r["t_s"]) for r in rows], [float(r["uy_A_m"]) for r in rows])
    _, amplitude, frequency = TUREK_HRON_PERIODIC["turek_hron_fsi2"]["uy_A_m"]
    assert got["amplitude"] == pytest.approx(amplitude, rel=0.06), got
    assert got["frequency"] == pytest.approx(frequency, rel=0.05), got
