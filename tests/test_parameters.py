"""SI scenes → the paper's dimensionless numbers, against every number its captions print."""

import pytest

from fibrotaxis import scene
from fibrotaxis.blocks import BLOCKS
from fibrotaxis.parameters import dimensionless
from fibrotaxis.studies.reproduce import printed_tolerance


def test_printed_tolerance():
    assert printed_tolerance("14.67") == pytest.approx(0.01467)  # 1e-3 relative wins
    assert printed_tolerance("7.6e4") == pytest.approx(1e3)
    assert printed_tolerance("0.058") == pytest.approx(1e-3)
    assert printed_tolerance("0.0026") == pytest.approx(1e-4)
    assert printed_tolerance("1147.4") == pytest.approx(1.1474)


def _check(computed, text):
    if isinstance(text, list):
        assert len(computed) == len(text)
        for c, t in zip(computed, text):
            _check(c, t)
        return
    assert abs(computed - float(text)) <= printed_tolerance(text), (computed, text)


@pytest.mark.parametrize("name", ["fig2_3d", "fig3", "fig4_durotaxis", "fig5"])
def test_builtin_scene_reproduces_caption(name, reported):
    eight = dimensionless(scene.load(name)).eight()
    for key, text in reported[name].items():
        _check(eight[key], text)


def test_fig6c_zeta_values(reported):
    base = scene.load("fig6c")
    for point in reported["fig6c_sweep"]:
        _check(dimensionless(base.with_overrides(point["set"])).zeta, point["zeta"])
    # every quoted E is a point of the scene's own sweep
    assert {p["set"]["solid.E"] for p in reported["fig6c_sweep"]} <= set(base["sweep"]["grid"]["solid.E"])


def test_wrong_radius_is_caught(reported):
    """The comparison can fail: Fig. 3 with Fig. 4's radius misses Oh and Pe."""
    d = dimensionless(scene.load("fig3", {"droplet.R": 180e-6}))
    with pytest.raises(AssertionError):
        _check(d.Oh, reported["fig3"]["Oh"])


def test_scales_of_the_paper_notes():
    """Time unit 4.9 ms, dt* ~ 0.005, 280 um/s is v* ~ 8.6e-3 (paper-notes, Fig. 3)."""
    d = dimensionless(scene.load("fig3"))
    assert d.time == pytest.approx(4.9e-3, rel=3e-3)
    assert d.steps.dt == pytest.approx(0.005, rel=0.02)
    assert 280e-6 / d.velocity == pytest.approx(8.6e-3, rel=3e-3)


def test_scaled_moduli_identities():
    """Solid moduli in the fluid stress unit rho U^2, written with the paper's numbers."""
    s = scene.load("fig3")
    d = dimensionless(s)
    Oh, zeta, nu = d.Oh, d.zeta, d.nu
    assert d.solid.mu == pytest.approx(Oh**2 / (2 * zeta * (1 + nu)), rel=1e-14)
    assert d.solid.kappa == pytest.approx(Oh**2 / (3 * zeta * (1 - 2 * nu)), rel=1e-14)
    rho_ratio = s["solid"]["rho_s"] / s["fluid"]["rho"]
    assert d.fibers[0].k1 == pytest.approx(d.Upsilon * rho_ratio, rel=1e-14)
    assert d.phase.Oh2 == pytest.approx(Oh**2, rel=1e-14)
    assert d.phase.mobility * d.Pe == pytest.approx(1.0, rel=1e-14)
    assert d.phase.Cn == d.Cn
    # E and nu recovered from the scaled bulk and shear moduli (E = 9 kappa mu / (3 kappa + mu))
    mu, kappa = d.solid.mu, d.solid.kappa
    assert 9 * kappa * mu / (3 * kappa + mu) * d.stress == pytest.approx(s["solid"]["E"], rel=1e-13)
    assert (3 * kappa - 2 * mu) / (2 * (3 * kappa + mu)) == pytest.approx(nu, rel=1e-13)


def test_the_blocks_inputs_are_assembled_by_name():
    """Every registered block's scaled inputs by its name, in the registry's order, the absent
    value where the scene lacks the block; flat beside the geometry in the JSON description."""
    tube = dimensionless(scene.load("capillary_tube"))
    assert list(tube.inputs) == [b.scaled.name for b in BLOCKS.values() if b.scaled is not None]
    assert tube.wetting is tube.inputs["wetting"] and tube.wetting.form == "variational"
    assert tube.solid is None and tube.fibers == ()
    d = tube.as_dict()
    assert "inputs" not in d and d["wetting"]["cos_theta"] == tube.wetting.cos_theta
    assert list(d)[list(d).index("geometry") + 1:][:5] == ["fluid", "phase", "wetting", "solid",
                                                           "fibers"]
    with pytest.raises(AttributeError, match="no attribute 'gravity'"):
        tube.gravity


def test_several_fiber_families():
    s = scene.load("fig3", {"fibers.additional": [{"k1": 10e3, "k2": 2.0, "beta_deg": 120.0}]})
    fibers = dimensionless(s).fibers
    assert len(fibers) == 2
    assert fibers[1].Upsilon == pytest.approx(fibers[0].Upsilon / 5)
    assert fibers[1].direction[0] == pytest.approx(-0.5)


def test_blocks_left_out_have_no_numbers():
    tube = dimensionless(scene.load("capillary_tube"))
    assert tube.zeta is tube.Upsilon is tube.nu is tube.k2 is None
    assert tube.length == pytest.approx(375e-6)          # the tube radius is the length unit
    assert tube.inflow.mean_velocity == 6e-3   # Vbar / (gamma/eta1) = Ca
    duro = dimensionless(scene.load("fig4_durotaxis"))
    assert duro.Upsilon == 0.0 and duro.k2 is None
    assert duro.zeta[0] == pytest.approx(10 * duro.zeta[1])
