"""Fluid blocks on rigid walls (fixed mesh): Laplace pressure, contact angles, mass, energy,
rest states, extreme parameters. Coarse meshes here; the refinement studies are slow tests."""


import numpy as np
import pytest

from fibrotaxis.verification import fluid as FV
from fibrotaxis import scene
from fibrotaxis.scene import SceneError
from fibrotaxis.run.driver import run_scene
from fibrotaxis import problem as P
from fibrotaxis.analysis import observables as O
from fibrotaxis.time.stepping import StepFailure, step


@pytest.fixture(scope="module")
def free_korteweg():
    return FV.free_droplet(capillary_force="korteweg")


def test_laplace_pressure_of_a_free_droplet(free_korteweg):
    """Δp → γ/R: 0.983 at Cn = 0.25, h = eps/2 (the refinement study is slow); mass conserved
    to round-off; the energy never rises."""
    assert FV.laplace_pressure(free_korteweg) == pytest.approx(1.0, abs=0.04)
    assert free_korteweg.mass_drift < 1e-10
    assert free_korteweg.energy_increase < 1e-8


def test_potential_force_has_small_parasitic_currents(free_korteweg):
    """max |v| η₁/γ at rest: the Korteweg form keeps ~0.15 at the interface on P1 phase fields
    (second order in h at fixed eps); c∇μ brings it down 60×, and it keeps decaying."""
    potential = FV.free_droplet(capillary_force="potential")
    korteweg = O.max_speed(free_korteweg.problem)
    assert O.max_speed(potential.problem) < 5e-3 < korteweg < 0.3
    assert potential.mass_drift < 1e-10 and potential.energy_increase == 0.0


def test_flat_interface_stays_at_rest():
    """c∇μ form: the transient of the discrete profile's relaxation (1.5e-5 at t = 5 on gmsh
    4.8's mesh, 8e-5 on 4.13's) decays; the Korteweg form keeps 0.13 here."""
    r5 = FV.flat_interface(t_end=5.0)
    r20 = FV.flat_interface(t_end=20.0)
    assert O.max_speed(r5.problem) < 2e-4 and O.max_speed(r20.problem) < 0.6 * O.max_speed(r5.problem)
    assert r20.energy_increase == 0.0 and r20.mass_drift < 1e-10


def test_contact_angle_of_an_exact_cap():
    """The measurement alone: the equilibrium profile of a cap at θ interpolated on the coarse
    mesh (no solve) gives θ back to 0.1° (measured ≤ 0.03°; 0.01° at h ≤ ε/3)."""
    for theta in (45.0, 90.0, 135.0):
        problem = FV.build("rigid_droplet", {"wetting.theta_deg": theta, "numerics.eps": 20e-6})
        P.set_initial_state(problem)
        assert FV.contact_angle(problem) == pytest.approx(theta, abs=0.1)


@pytest.mark.parametrize("theta", [60.0, 120.0])
def test_sessile_droplet_relaxes_to_its_contact_angle(theta):
    """Started at 90°, coarse mesh (h = ε/2, Cn = 0.125), t = 6: within 2.5° (measured +1.9°
    and −0.2°; the five angles are within 2.3° at coarse, 0.7° at medium, see the slow study;
    on a mesh not refined along the way it was 64.6° and 117.3°), no longer moving; mass to
    round-off; energy non-increasing."""
    angle, r = FV.sessile_angle(theta, t_end=6.0)
    assert angle == pytest.approx(theta, abs=2.5)
    assert r.change_over(2.0) < 0.1
    assert r.mass_drift < 1e-10 and r.energy_increase < 1e-8


@pytest.mark.parametrize("theta", [45.0, 165.0])
def test_extreme_angles_and_a_huge_time_step_end_cleanly(theta):
    """θ = 45°, 165°, η̂ = 7.6e4, Δt 100× the paper's, ε = 40 µm: the run completes or stops
    with a StepFailure naming the time, and the state it keeps is finite. Flatter caps are
    refused before any compute: at 30° a cap of R = 160 µm is 21 µm high, below ε (the phase
    field would dissolve it; at 15° a coupled run did, scripts/stability.py)."""
    overrides = {"numerics.dt": 2.5e-3, "numerics.eps": 40e-6}
    with pytest.raises(SceneError, match="theta0_deg.*dissolve"):
        scene.load("rigid_droplet", dict(overrides, **{"wetting.theta_deg": 30.0}))
    problem = FV.build("rigid_droplet", dict(overrides, **{"wetting.theta_deg": theta}))
    try:
        FV.run(problem, 20 * problem.dimless.steps.dt)
    except StepFailure as err:
        assert "stopped at t =" in str(err) and "last good state kept" in str(err)
    assert np.all(np.isfinite(problem.ga.y_n.x.array))
    assert problem.dimless.eta_hat > 7e4


def test_a_droplet_near_a_side_wall_stays_put(tmp_path):
    """A relaxed cap (θ0 = θ = 105°) on a homogeneous rigid wall, its contact line 3.6 ε from
    the left wall of the Fig. 3 box (Cn = 0.25, medium mesh, 0.1 s): nothing drives it, and
    its centroid (of the liquid indicator) moves at 2.6 µm/s over the last half, decaying. The
    centroid of c itself moved at +40 µm/s here: the droplet's dissolved phase spreads over the
    gas and drags it toward the box centre (10× less mobility: 7.5 µm/s). Bound: a fifth of
    Fig. 3's fibrotaxis velocity on this mesh (25 µm/s)."""
    s = scene.load("rigid_droplet", {
        "numerics.eps": 40e-6, "numerics.resolution": "medium", "geometry.box": [1e-3, 5e-4],
        "droplet.x0": 300e-6, "numerics.time_stepping": "fixed", "numerics.dt": 5e-3,
        "outputs.fields": False, "outputs.pictures": False})
    summary = run_scene(s, tmp_path, 0.1, progress=False)
    assert abs(summary["velocity_um_per_s"]) < 5.0 and abs(summary["travel_um"]) < 1.0


@pytest.mark.slow
def test_laplace_pressure_converges_in_h_over_eps():
    """Δp R_eq/γ, R_eq the relaxed c = 1/2 radius (0.068 Cn below R: the droplet dissolves a
    little into the air), t = 8, measured for h = ε/2, ε/3, ε/4.5: 0.9660, 0.9831, 0.9934 at
    Cn = 0.25; 0.9657, 0.9823, 0.9921 at Cn = 0.125; 0.9643, 0.9830, 0.9921 at Cn = 0.0625. Second
    order in h/ε (rates 1.6–2.3), independent of Cn to 0.2 %: Δp → γ/R needs h/ε → 0 besides
    ε → 0. Δp/(γ/R) itself is 1.0008 at Cn = 0.125, h = ε/4.5 (the two errors have opposite
    signs, which made it look non-monotone in Cn)."""
    medium = {eps: FV.free_droplet("medium", eps) for eps in (40e-6, 20e-6)}
    fine = FV.free_droplet("fine", 20e-6)
    product = lambda r: FV.laplace_pressure(r) * FV.droplet_radius(r)  # noqa: E731
    assert product(medium[40e-6]) == pytest.approx(product(medium[20e-6]), abs=0.003)
    assert 1 - product(fine) < (1 - product(medium[20e-6])) / 1.8        # rate > 1.45
    assert FV.laplace_pressure(fine) == pytest.approx(1.0, abs=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("theta", [45.0, 60.0, 90.0, 120.0, 135.0])
def test_sessile_angles_at_the_reference_resolution(theta):
    """Started at 90°, Cn = 0.125 (the paper's), t = 8: at the reference resolution h = ε/4.5
    within 0.6° of θ (the issue asks 2°; measured +0.31, +0.10, +0.01, −0.19, −0.19° for
    45…135°), closer than at h = ε/3 (+0.56, +0.36, −0.06, −0.27, −0.62°) up to the 0.1° by
    which the relaxed angle depends on the path (mesh pinning: 60.17° from 60°, 60.35° from
    90° at h = ε/3), and relaxed (it moved < 0.05° over the last 2 time units)."""
    medium, _ = FV.sessile_angle(theta, "medium")
    fine, r = FV.sessile_angle(theta, "fine")
    assert fine == pytest.approx(theta, abs=0.6)
    assert abs(fine - theta) <= abs(medium - theta) + 0.1
    assert r.change_over(2.0) < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("Ca", [3e-3, 6e-3, 1.2e-2])
def test_capillary_tube_table1(Ca, reported):
    """Ca_cl and Ca_tip within 2 % of Ca (the paper's Table 1)."""
    table = reported["capillary_tube_table1"]
    r = FV.capillary_tube(Ca)
    assert r.Ca_cl == pytest.approx(Ca, rel=table["tolerance_rel"])
    assert r.Ca_tip == pytest.approx(Ca, rel=table["tolerance_rel"])


def test_scenes_leave_out_the_fields_they_do_not_need():
    droplet = FV.build("rigid_droplet", {"numerics.eps": 40e-6})
    assert list(droplet.fields.names) == ["v", "p", "c", "mu"]          # no u, no solid velocity
    data = FV.sc.read_raw("rigid_droplet")[0]
    data["scene"]["physics"] = ["navier_stokes"]
    for section in ("wetting", "droplet"):
        data.pop(section)
    single = FV.sc.Scene(FV.sc.validate(data), "single_phase")
    from fibrotaxis.parameters import dimensionless
    d = dimensionless(single)
    assert d.Cn is None
    problem = P.build(single, dimless=d)
    assert list(problem.fields.names) == ["v", "p"]                      # no phase field at all
    P.set_initial_state(problem)
    assert step(problem.ga, P.newton_solver(problem)).converged           # at rest, stays at rest
    assert O.max_speed(problem) < 1e-12
