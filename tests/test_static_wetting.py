"""The static wetting ridge against its small-strain reference (fibrotaxis.verification.ridge), with and
without the solid's surface stress: θ = 90° (γ_SL = γ_SV, so the surface tension is uniform and
the reference exact in small strain), E = 30 kPa (small strain), ε = 12 µm, coarse mesh, 0.3 ms
(scripts/static_wetting.py's setting; the ridge is at rest by then)."""

import numpy as np
import pytest

from fibrotaxis import scene
from fibrotaxis.verification import ridge
from fibrotaxis.analysis.rundata import RunData
from fibrotaxis.run.driver import run_scene

SETTING = {"numerics.eps": 12e-6, "numerics.resolution": "coarse", "solid.E": 30e3,
           "wetting.theta_deg": 90.0, "outputs.every": 100000,
           "outputs.pictures": False}


def _ridges(tmp_path, overrides):
    """(FE, reference) ridge metrics right of the centre, lengths in µm; the reference on a
    0.1 µm grid, the FE profile at its surface nodes."""
    s = scene.load("static_wetting", dict(SETTING, **overrides))
    assert run_scene(s, tmp_path, 3e-4, progress=False)["status"] == "completed"
    _, points = RunData(tmp_path).point_sets("interface")[-1]
    order = np.argsort(points[:, 1])
    x, uy = points[order, 1] - s["droplet"]["x0"] * 1e6, points[order, 3]
    fine = np.arange(0.05, 400.0, 0.1)
    reference = ridge.scene_reference(s, fine * 1e-6) * 1e6
    return ridge.ridge_metrics(x[x > 0], uy[x > 0]), ridge.ridge_metrics(fine, reference)


@pytest.mark.slow
def test_the_surface_stress_lowers_and_widens_the_ridge_as_the_reference(tmp_path):
    """γ_SV = γ lowers the model's ridge from 1.828 to 1.569 µm (−14.1 %) and widens it at half
    height from 18.5 to 21.7 µm (+17.4 %); the reference: 2.062 to 1.676 µm (−18.7 %), 16.6 to
    21.0 µm (+26.1 %) (measured 2026-12-17). The model's changes are 0.75 and 0.67 of the
    reference's: its ridge is already smoother than the reference's without the stress (11 %
    lower, 11 % wider: the diffuse load on the coarse mesh), so a surface tension, which acts on
    the short waves, changes it less. Half the surface stress would give the reference −11.1 %,
    twice −29 %. Bounds: each change 0.55…1.0 of the reference's."""
    bare, bare_ref = _ridges(tmp_path / "bare", {})
    tense, tense_ref = _ridges(tmp_path / "stress", {
        "scene.physics": ["navier_stokes", "cahn_hilliard", "wetting", "solid", "mesh_motion",
                          "surface_stress"], "surface_stress.gamma_sv": 0.046})
    for key in ("height", "fwhm"):
        change, expected = tense[key] / bare[key] - 1, tense_ref[key] / bare_ref[key] - 1
        assert 0.55 < change / expected < 1.0, (key, change, expected)
