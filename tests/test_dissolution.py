"""The Cahn–Hilliard droplet's shrinkage (fibrotaxis.parameters.dissolution) against runs, and the warning a
scene gets before any compute when its droplet would dissolve."""

import math

import pytest

from fibrotaxis import scene
from fibrotaxis.parameters import dissolution
from fibrotaxis.run.driver import run_scene


def test_the_cap_volumes_and_the_fold():
    assert dissolution.cap_area(math.pi / 2, 2) == pytest.approx(math.pi / 2)
    assert dissolution.cap_area(math.pi / 2, 3) == pytest.approx(2 * math.pi / 3)
    # the critical Cn is the fold of the balance: a rest state just below it, none just above
    s = scene.load("fig2_3d")
    Cn_c = dissolution.shrinkage(s).critical_Cn
    R = s["droplet"]["R"]
    below = dissolution.shrinkage(s.with_overrides({"numerics.eps": 0.999 * Cn_c * R}))
    above = dissolution.shrinkage(s.with_overrides({"numerics.eps": 1.001 * Cn_c * R}))
    assert not below.dissolves and above.dissolves
    # the loss grows with Cn from 0
    losses = [dissolution.shrinkage(s.with_overrides({"numerics.eps": f * Cn_c * R})).loss
              for f in (1e-4, 0.25, 0.5, 0.999)]
    assert losses[0] < 1e-3 and losses == sorted(losses)


#: a glycerol cap at θ = 120° on a rigid wall in a box 3.75 R × 2.5 R, coarse mesh: at rest by
#: 0.4 s (the volume then changes by < 1e-4), the same loss on the medium mesh to 2e-3 of it
BOX = {"wetting.theta_deg": 120.0, "geometry.box": [600e-6, 400e-6], "droplet.x0": 300e-6,
       "numerics.resolution": "coarse", "numerics.time_tolerance": 1e-2}


@pytest.mark.parametrize("eps", [80e-6, 40e-6])
def test_the_predicted_loss_holds_to_first_order_in_Cn(tmp_path, eps):
    """Measured (2026-12-21): the loss is 0.82 of the leading-order prediction at Cn = 0.5 and
    0.90 at Cn = 0.25 (6.60 % against 8.06 %, 3.54 % against 3.94 %): the O(Cn) correction
    the sharp-interface balance leaves out, about 0.4 Cn; asserted within 0.5 Cn."""
    s = scene.load("rigid_droplet", dict(BOX, **{"numerics.eps": eps}))
    predicted = dissolution.shrinkage(s).loss
    summary = run_scene(s, tmp_path, 0.5, progress=False)
    measured = -summary["liquid_volume_change_rel"]
    Cn = eps / s["droplet"]["R"]
    assert measured / predicted == pytest.approx(1.0, abs=0.5 * Cn)
    assert summary["mass_drift_rel"] < 1e-10       # ∫ c is conserved: the liquid went to the gas
    assert (tmp_path / "droplet.png").is_file()     # a rigid wall's run draws its pictures too


def test_a_droplet_that_dissolves_is_warned_before_any_compute():
    at = lambda **k: dissolution.warning(scene.load("fig2_3d", k))              # noqa: E731
    assert "dissolves entirely" in at(**{"numerics.eps": 80e-6})
    assert "loses 28 % of its liquid volume" in at(**{"numerics.eps": 40e-6})
    assert dissolution.warning(scene.load("fig3")) is None                     # 4.5 %
    assert dissolution.warning(scene.load("turek_hron_fsi2")) is None          # no droplet


@pytest.mark.slow
def test_the_predicted_loss_holds_in_3d(tmp_path):
    """A 3D cap (R = 60 µm, θ = 120°, ε = 20 µm: Cn = 1/3) on a rigid wall in a box 4 R × 2.67 R
    × 4 R, half domain, coarse (116,568 dofs): measured (2026-12-21, 2 ranks, 19 min) a loss of
    40.5 % at rest from 0.1 s against the 39.7 % predicted; asserted within 0.5 Cn as in 2D."""
    s = scene.load("fig2_3d", {
        "geometry.box": [240e-6, 160e-6, 240e-6], "geometry.half_domain": True,
        "droplet.R": 60e-6, "droplet.x0": 120e-6, "droplet.path": [], "numerics.eps": 20e-6,
        "numerics.resolution": "coarse", "numerics.time_tolerance": 1e-2,
        "numerics.fieldsplit_schur": [["v", "p"], ["c", "mu"]]},
        remove=["fibers", "solid", "mesh_motion"])
    predicted = dissolution.shrinkage(s).loss
    summary = run_scene(s, tmp_path, 0.12, progress=False)
    measured = -summary["liquid_volume_change_rel"]
    assert measured / predicted == pytest.approx(1.0, abs=0.5 / 3)
