"""The static wetting ridge against its small-strain reference (fibrotaxis.verification.ridge): a
fast check of the ridge itself on the scene's roller base, and (slow) with and without the
solid's surface stress. E = 30 kPa throughout (small strain: γ/E = 1.5 µm on a 50 µm layer)."""

import numpy as np
import pytest

from fibrotaxis import scene
from fibrotaxis.verification import ridge
from fibrotaxis.analysis.rundata import RunData
from fibrotaxis.run.driver import run_scene

#: θ = 90° (γ_SL = γ_SV, so the surface tension is uniform and the reference exact in small
#: strain), ε = 12 µm, coarse mesh, 0.3 ms (scripts/static_wetting.py's setting; the ridge is
#: at rest by then)
SETTING = {"numerics.eps": 12e-6, "numerics.resolution": "coarse", "solid.E": 30e3,
           "wetting.theta_deg": 90.0, "outputs.every": 100000,
           "outputs.pictures": False}
#: the scene's θ = 96.24°, ε = 24 µm on the coarse mesh (h = ε/2, 29k dofs), error-controlled
#: steps to 1 ms (35 steps): the ridge rises with the relaxation time η/E = 0.05 ms and is at
#: rest by then (the triple point's u_y within 0.03 % of its value at 1.5 ms)
FAST = {"numerics.eps": 24e-6, "numerics.resolution": "coarse", "solid.E": 30e3,
        "numerics.time_tolerance": 1e-2, "numerics.dt_max": 2e-4, "outputs.every": 100000,
        "outputs.pictures": False}


def _surface(tmp_path, overrides, setting=SETTING, t_end=3e-4):
    """The scene and its surface right of the centre at the end: x − x_c and u_y [µm] at the
    surface nodes."""
    s = scene.load("static_wetting", dict(setting, **overrides))
    assert run_scene(s, tmp_path, t_end, progress=False)["status"] == "completed"
    _, points = RunData(tmp_path).point_sets("interface")[-1]
    order = np.argsort(points[:, 1])
    x, uy = points[order, 1] - s["droplet"]["x0"] * 1e6, points[order, 3]
    return s, x[x > 0], uy[x > 0]


def _ridges(tmp_path, overrides):
    """(FE, reference) ridge metrics right of the centre, lengths in µm; the reference on a
    0.1 µm grid, the FE profile at its surface nodes."""
    s, x, uy = _surface(tmp_path, overrides)
    fine = np.arange(0.05, 400.0, 0.1)
    reference = ridge.scene_reference(s, fine * 1e-6) * 1e6
    return ridge.ridge_metrics(x, uy), ridge.ridge_metrics(fine, reference)


@pytest.mark.parametrize("degree", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_the_ridge_is_the_roller_layers_small_strain_ridge(tmp_path, degree):
    """The ridge against the reference on the scene's (roller) base, both sampled at the FE's
    surface nodes (as scripts/static_wetting.py): its height, its width at half height and
    where it peaks; the bonded base's reference is far off. The same with v and u in P3
    (numerics.velocity_degree = 3)."""
    # Measured 2026-12-24 at FAST and on the medium mesh (h = ε/3, 60k dofs, 30 steps, 88 s on
    # one core): height 1.519 against 1.495 µm (+1.6 %) and 1.555 against 1.546 µm (+0.6 %);
    # FWHM +2.7 % and +0.7 %; the peak on the reference's node and 3.9 µm inside it. Bounds:
    # about twice the coarse mesh's errors, 3 % on the height and 5 % on the width, and ε/4 on
    # the peak's place (the diffuse contact line's); the bonded reference (1.207 µm) is 20 %
    # below the model's ridge. P3 at FAST (64.6k dofs, 2026-12-25): +1.3 % and +2.8 %, the peak
    # on the reference's node.
    degrees = {"numerics.velocity_degree": degree, "numerics.quadrature_degree": 2 * degree}
    s, x, uy = _surface(tmp_path, degrees, FAST, 1e-3)
    fe = ridge.ridge_metrics(x, uy)
    roller, bonded = (ridge.ridge_metrics(x, ridge.scene_reference(s, x * 1e-6, base) * 1e6)
                      for base in ("roller", "bonded"))
    assert ridge.scene_base(s) == "roller"
    assert fe["height"] == pytest.approx(roller["height"], rel=0.03), (fe, roller)
    assert fe["fwhm"] == pytest.approx(roller["fwhm"], rel=0.05), (fe, roller)
    assert abs(fe["x_peak"] - roller["x_peak"]) < 24.0 / 4, (fe, roller)
    assert fe["height"] / bonded["height"] > 1.15, (fe, bonded)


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
