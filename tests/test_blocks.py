"""The physics blocks' own declarations, on scene tables alone (no mesh, no run): each block's
scaled inputs from its section and the shared scales, and each rule refusing a bad combination
with the key named (and passing the built-in scenes)."""

import math

import pytest

from fibrotaxis import scene
from fibrotaxis.blocks import BLOCKS, Block, Scaled, Scales, cahn_hilliard, fibers, navier_stokes
from fibrotaxis.blocks import register, solid, surface_stress, wetting

#: the droplet units of Fig. 3 (R = 160 um, U = gamma/eta1, stress rho U^2), rounded
DROPLET = Scales(length=160e-6, time=4.9e-3, velocity=0.0326, stress=1.34, density=1260.0,
                 Oh=14.66, eta_hat=7.63e4, Cn=0.125, Pe=906.5)
FLUID = {"gamma": 0.046, "rho": 1260.0, "eta1": 1.412, "eta2": 1.85e-5}


def _wetting(theta_deg=90.0, D_w=0.0, form="variational", **sections):
    return {"wetting": {"theta_deg": theta_deg, "form": form, "D_w": D_w}, "fluid": FLUID,
            "scene": {"physics": ["navier_stokes", "cahn_hilliard", "wetting"]}, **sections}


@pytest.mark.parametrize("theta, cos", [(60.0, 0.5), (90.0, 0.0), (120.0, -0.5)])
def test_cos_theta_of_the_contact_angle(theta, cos):
    w = wetting.scaled(_wetting(theta), DROPLET)
    assert w.cos_theta == pytest.approx(cos, abs=1e-15)
    assert w.cos_theta == math.cos(math.radians(theta))


def test_the_wall_mobility_is_scaled_by_the_liquid_viscosity():
    """D_w* = D_w/eta1, whatever the scales; 0 (and static) without D_w."""
    static = wetting.scaled(_wetting(), DROPLET)
    assert static.wall_mobility == 0.0 and not static.dynamic
    w = wetting.scaled(_wetting(D_w=3.327), DROPLET)
    assert w.wall_mobility == 3.327 / 1.412 and w.dynamic
    assert wetting.scaled(_wetting(D_w=3.327), None) == w
    thicker = wetting.scaled(dict(_wetting(D_w=3.327), fluid=dict(FLUID, eta1=2 * 1.412)), DROPLET)
    assert thicker.wall_mobility == pytest.approx(w.wall_mobility / 2, rel=1e-15)


def test_the_wetting_inputs_carry_the_form_and_the_dry_energy():
    assert wetting.scaled(_wetting(form="gradient"), DROPLET).form == "gradient"
    assert wetting.scaled(_wetting(), DROPLET).dry_energy is None
    dry = wetting.scaled(_wetting(surface_stress={"gamma_sv": 0.023}), DROPLET)
    assert dry.dry_energy == 0.023 / 0.046


def test_the_dynamic_wall_condition_is_refused_on_a_solid():
    table = _wetting(D_w=1.0)
    assert wetting.static_on_a_solid(table) is None
    table["scene"]["physics"] = table["scene"]["physics"] + ["solid"]
    assert "'wetting.D_w' = 0" in wetting.static_on_a_solid(table)
    with pytest.raises(scene.SceneError, match=r"static \('wetting.D_w' = 0\)"):
        scene.load("fig3", {"wetting.D_w": 1.0})


def _solid(**keys):
    sol = {"rho_s": 1000.0, "E": 3e3, "E_left": None, "E_right": None, "nu": 0.25,
           "material": "neo_hookean", "bulk_modulus": "3d", "gravity": None}
    return {"solid": dict(sol, **keys), "geometry": {"solid_thickness": 50e-6}}


def test_the_solid_moduli_in_the_stress_unit():
    s = solid.scaled(_solid(), DROPLET)
    assert s.mu == 3e3 / (2 * 1.25) / 1.34 and s.kappa == 3e3 / (3 * 0.5) / 1.34
    assert s.lmbda is None and s.rho_s == 1000.0 / 1260.0
    assert s.thickness == 50e-6 / 160e-6 and s.gravity is None
    svk = solid.scaled(_solid(material="saint_venant_kirchhoff"), DROPLET)
    assert svk.kappa is None and svk.lmbda == 3e3 * 0.25 / (1.25 * 0.5) / 1.34
    # E = 2 mu (1 + nu): the shear modulus recovers Young's
    assert 2 * s.mu * 1.25 * 1.34 == pytest.approx(3e3, rel=1e-15)
    printed = solid.scaled(_solid(bulk_modulus="printed_stress"), DROPLET)
    assert printed.mu == s.mu and printed.kappa == 3e3 / (3 * 1.25) / 1.34


def test_a_stiffness_gradient_gives_profiles_of_every_modulus():
    s = solid.scaled(_solid(E=None, E_left=1e3, E_right=1e4), DROPLET)
    assert isinstance(s.mu, solid.Profile) and isinstance(s.kappa, solid.Profile)
    assert s.mu.right == pytest.approx(10 * s.mu.left) and s.kappa.right == pytest.approx(10 * s.kappa.left)


def test_the_channels_gravity_in_its_units():
    """g* = g D/U^2 when the scaling has a gravity (the channel's); thickness None there."""
    channel = Scales(length=0.1, time=0.5, velocity=0.2, stress=40.0, density=1000.0,
                     gravity=(0.0, -2.0))
    table = dict(_solid(), geometry={"solid_thickness": None})
    s = solid.scaled(table, channel)
    assert s.gravity == (0.0, -2.0 * 0.1 / 0.2**2) and s.thickness is None


@pytest.mark.parametrize("keys", [{"E_left": 1e3, "E_right": 2e3}, {"E": None, "E_left": 1e3},
                                  {"E": None}])
def test_the_modulus_is_uniform_or_a_profile(keys):
    assert solid.stiffness(_solid()) is None
    assert solid.stiffness(_solid(E=None, E_left=1e3, E_right=2e3)) is None
    assert "give either E (uniform) or both E_left and E_right" in solid.stiffness(_solid(**keys))


def test_fiber_direction():
    assert fibers.fiber_direction({"beta_deg": 60.0}, 2) == pytest.approx((0.5, math.sqrt(3) / 2))
    assert fibers.fiber_direction({"beta_deg": 90.0}, 3) == pytest.approx((0.0, 1.0, 0.0), abs=1e-16)
    assert fibers.fiber_direction({"direction": [0, 0, 1]}, 3) == (0.0, 0.0, 1.0)


def test_each_fiber_family_scaled_with_its_upsilon():
    family = {"k1": 50e3, "k2": 7.0, "beta_deg": 60.0, "direction": None, "switch_delta": 0.0,
              "energy": "printed"}
    table = {"fibers": dict(family, additional=[dict(family, k1=10e3, beta_deg=120.0)]),
             "solid": {"rho_s": 1000.0}, "fluid": FLUID, "geometry": {"box": [1e-3, 5e-4]}}
    first, second = fibers.scaled(table, DROPLET)
    assert first.k1 == 50e3 / 1.34 and first.Upsilon == 50e3 * 1.412**2 / (1000.0 * 0.046**2)
    assert second.Upsilon == pytest.approx(first.Upsilon / 5) and second.direction[0] == pytest.approx(-0.5)
    alone = fibers.scaled({k: v for k, v in table.items() if k != "fluid"}, DROPLET)
    assert alone[0].Upsilon is None and alone[0].k1 == first.k1
    assert fibers.families({}) == [] and len(fibers.families(table)) == 2


def test_the_other_fiber_energies_are_the_printed_one_at_another_k1():
    """k₁/(2k₂)(exp(k₂⟨H−1⟩²) − 1) is k₁/k₂(...) with k₁ halved, k₁/k₂²(...) with k₁/k₂; Υ stays
    that of the given k₁."""
    family = {"k1": 6e3, "k2": 7.0, "beta_deg": 40.0, "direction": None, "switch_delta": 0.0}
    table = {"solid": {"rho_s": 1000.0}, "fluid": FLUID, "geometry": {"box": [1e-3, 5e-4]}}
    (printed,), (hgo,), (stress,) = (
        fibers.scaled(dict(table, fibers=dict(family, energy=e, additional=[])), DROPLET)
        for e in ("printed", "hgo", "printed_stress"))
    assert hgo.k1 == printed.k1 / 2 and hgo.Upsilon == printed.Upsilon
    assert stress.k1 == pytest.approx(printed.k1 / 7.0, rel=1e-15)
    assert stress.Upsilon == printed.Upsilon


def test_the_fluids_viscosity_in_each_scaling():
    """Oh^2 in the droplet units; nu_f/(U D) = 1/Re in the channel's, which have no Oh."""
    assert navier_stokes.scaled({"fluid": FLUID}, DROPLET).viscosity == 14.66**2
    channel = Scales(length=0.1, time=0.5, velocity=0.2, stress=40.0, density=1000.0)
    eta = navier_stokes.scaled({"fluid": {"eta1": 1.0}}, channel).viscosity
    assert eta == 1.0 / 1000.0 / (0.2 * 0.1) and 1 / eta == pytest.approx(0.2 * 0.1 / 1e-3)


def test_the_phase_fields_numbers():
    p = cahn_hilliard.scaled({}, DROPLET)
    assert (p.Oh2, p.eta_hat, p.Cn, p.Pe) == (14.66**2, 7.63e4, 0.125, 906.5)
    assert p.mobility == 1.0 / 906.5


def test_the_wetted_surface_energy_is_not_negative():
    """gamma_SV - gamma cos(theta) >= 0: at theta = 60 deg gamma_sv >= gamma/2 (0.023 N/m)."""
    def table(gamma_sv, theta, wetted=True):
        return _wetting(theta, surface_stress={"gamma_sv": gamma_sv, "wetted": wetted})
    assert surface_stress.wetted_energy(table(0.024, 60.0)) is None
    message = surface_stress.wetted_energy(table(0.01, 60.0))
    assert "'surface_stress.gamma_sv' = 0.01 N/m" in message and ">= 0.023 N/m" in message
    assert surface_stress.wetted_energy(table(0.0, 120.0)) is None
    # without the wetted part the stress is gamma_SV >= 0 everywhere, whatever theta
    assert surface_stress.wetted_energy(table(0.01, 60.0, wetted=False)) is None


def test_the_built_in_scenes_pass_every_rule_of_their_blocks():
    for name in scene.builtin_names():
        table = scene.load(name).data
        for block in (BLOCKS[b] for b in table["scene"]["physics"]):
            assert all(rule(table) is None for rule in block.rules), (name, block.name)


def test_scaled_inputs_go_by_a_name_of_their_own():
    twin = Block(name="wetting_twin", doc="", scaled=Scaled("wetting", wetting.scaled))
    with pytest.raises(ValueError, match="names its scaled inputs 'wetting'"):
        register(twin)
    assert "wetting_twin" not in BLOCKS
