"""The fiber-reinforced hyperelastic solid against exact and semi-analytical answers."""

import math

import numpy as np
import pytest

from fibrotaxis import scene, verification as V
from fibrotaxis.parameters import dimensionless

RNG = np.random.default_rng(2026)


def random_F(d, scale=0.3):
    while True:
        F = np.eye(d) + scale * RNG.standard_normal((d, d))
        if np.linalg.det(F) > 0.2:
            return F


def fiber(d, beta, k1=2.0, k2=3.0):
    a = np.zeros(d)
    a[0], a[1] = math.cos(beta), math.sin(beta)
    return (k1, k2, a)


@pytest.mark.parametrize("d", [2, 3])
def test_ufl_stress_equals_closed_form(d):
    """P = ∂W/∂F by UFL equals the hand-written closed form at random F, fibers in tension and
    in compression, one and two families (to round-off)."""
    seen = set()
    for _ in range(8):
        F = random_F(d)
        fibers = [fiber(d, 0.4), fiber(d, 2.0, k1=1.0, k2=0.5)]
        C = F.T @ F
        seen |= {bool(f[2] @ C @ f[2] > 1) for f in fibers}
        P_ufl = V.ufl_P_at(F, lambda m: V._material(5 / 3, 1.0, fibers))
        P = V.closed_form_P(F, 5 / 3, 1.0, fibers)
        assert np.abs(P_ufl - P).max() < 1e-12 * np.abs(P).max()
    assert seen == {True, False}  # both branches of the tension switch were exercised


@pytest.mark.parametrize("d", [2, 3])
def test_stress_tangent_is_the_derivative_of_the_stress(d):
    """(∂P/∂F) : dF (forms.solid.stress_tangent, the velocity complement's stiffness) equals
    the central difference of P along dF, fibers in tension and compression. The difference's
    error is O(h²): 1e-8 relative at h = 1e-5 measured (the fibers' exponential has large third
    derivatives); a tangent off by one term (the fibers', the volumetric part's) is off by
    O(1)."""
    material = lambda m: V._material(5 / 3, 1.0, [fiber(d, 0.4), fiber(d, 2.0, k1=1.0, k2=0.5)])
    h = 1e-5
    for _ in range(4):
        F, dF = random_F(d), RNG.standard_normal((d, d))
        difference = (V.ufl_P_at(F + h * dF, material) - V.ufl_P_at(F - h * dF, material)) / (2 * h)
        tangent = V.ufl_P_at(F, material, dF)
        assert np.abs(tangent - difference).max() < 1e-6 * np.abs(tangent).max()


def test_paper_dimensionless_stress_and_its_two_typos():
    """With the Fig. 3 numbers: our scaled moduli give the paper's P* once its two typos are
    corrected — (1 − 2ν), not (1 + ν), in the volumetric term, and 4Υ, not 4Υ/k₂."""
    d = dimensionless(scene.load("fig3"))
    s, fam = d.solid, d.fibers[0]
    rho_s = s.rho_s  # P* is in ρ₀ˢU², our moduli in ρU²
    a = np.array(fam.direction)
    for _ in range(5):
        F = random_F(2, 0.15)
        ours = V.closed_form_P(F, s.kappa / rho_s, s.mu / rho_s,
                               [(fam.k1 / rho_s, fam.k2, a)])
        args = (F, d.Oh, d.zeta, d.nu, 1 / rho_s, d.Upsilon, d.k2, a)
        corrected, printed = V.paper_P_star(*args), V.paper_P_star(*args, printed=True)
        assert np.abs(ours - corrected).max() < 1e-11 * np.abs(ours).max()
        assert np.abs(ours - printed).max() > 1e-3 * np.abs(ours).max()


def test_the_printed_stress_keys_give_the_printed_p_star():
    """fibers.energy = solid.bulk_modulus = "printed_stress" make the scene's stress the paper's
    P* as printed, both typos included (the choice its code may have made)."""
    keys = {"fibers.energy": "printed_stress", "solid.bulk_modulus": "printed_stress"}
    d = dimensionless(scene.load("fig3", keys))
    s, fam = d.solid, d.fibers[0]
    a = np.array(fam.direction)
    for _ in range(5):
        F = random_F(2, 0.15)
        ours = V.closed_form_P(F, s.kappa / s.rho_s, s.mu / s.rho_s,
                               [(fam.k1 / s.rho_s, fam.k2, a)])
        printed = V.paper_P_star(F, d.Oh, d.zeta, d.nu, 1 / s.rho_s, d.Upsilon, d.k2, a,
                                 printed=True)
        assert np.abs(ours - printed).max() < 1e-11 * np.abs(ours).max()


@pytest.mark.parametrize("beta_deg", [0.0, 45.0, 90.0])
def test_homogeneous_stretch_matches_semi_analytical(beta_deg):
    """Uniaxial stress at λ = 1.2 along, at 45° and across the fibers: FE traction on the
    stretched edge = semi-analytical P11, traction-free sides (1e-8), exact displacement."""
    b = math.radians(beta_deg)
    right, top, P11, du = V.uniaxial_fe(1.2, 5 / 3, 1.0, [(10.0, 7.0, (math.cos(b), math.sin(b)))])
    assert right == pytest.approx(P11, rel=1e-8)
    assert top < 1e-8 * abs(P11) and du < 1e-12


@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0)])
def test_stretch_with_free_sides(direction):
    """Rollers and a free top: the FE finds the lateral contraction and the reaction itself."""
    reaction, F22, P11, F22_exact = V.uniaxial_fe_lateral_free(1.2, 5 / 3, 1.0, [(10.0, 7.0, direction)])
    assert reaction == pytest.approx(P11, rel=1e-8) and F22 == pytest.approx(F22_exact, rel=1e-8)


def test_fibers_along_x_stiffen_only_in_tension():
    fibers = [(10.0, 7.0, (1.0, 0.0))]
    tension = V.uniaxial_fe_lateral_free(1.2, 5 / 3, 1.0, fibers)[0]
    assert tension > 2 * V.uniaxial_fe_lateral_free(1.2, 5 / 3, 1.0, [])[0]
    compression = V.uniaxial_fe_lateral_free(0.8, 5 / 3, 1.0, fibers)[0]
    assert compression == pytest.approx(V.uniaxial_fe_lateral_free(0.8, 5 / 3, 1.0, [])[0], rel=1e-12)


def test_small_strain_limit_3d_is_linear_elasticity_with_E_nu():
    for nu in (0.25, 0.4, 0.49):
        kappa, mu = 2 * (1 + nu) / (3 * (1 - 2 * nu)), 1.0   # E = 2 (1 + nu) mu
        E, nu_h = V.linearised_moduli(kappa, mu, d=3)
        assert E == pytest.approx(2 * (1 + nu), rel=1e-5) and nu_h == pytest.approx(nu, abs=1e-5)


def test_plane_strain_law_is_3d_linear_elasticity_in_plane_strain_at_small_strain():
    """solid.material = neo_hookean_plane_strain: P = λ tr ε I + 2μ ε with the 3D λ = κ − 2μ/3
    at a small random strain (to the strain's square), unlike the d = 2 split (λ₂ = κ − μ)."""
    from fibrotaxis.forms.solid import FiberReinforced, NeoHookean, PlaneStrainNeoHookean
    kappa, mu, s = 2 * 1.25 / (3 * 0.5), 1.0, 1e-6           # nu = 1/4
    grad = RNG.standard_normal((2, 2))
    eps = s * (grad + grad.T) / 2
    for law, lmbda in ((PlaneStrainNeoHookean, kappa - 2 * mu / 3), (NeoHookean, kappa - mu)):
        P = V.ufl_P_at(np.eye(2) + s * grad, lambda m: FiberReinforced(law(kappa, mu)))
        linear = lmbda * np.trace(eps) * np.eye(2) + 2 * mu * eps
        assert np.abs(P - linear).max() < 1e-4 * np.abs(linear).max()


def test_small_strain_limit_2d_is_the_2d_continuum_of_kappa_mu():
    """d = 2 in J^(−2/d): a 2D solid with bulk κ and shear μ, so E₂ = 4κμ/(κ + μ),
    ν₂ = (κ − μ)/(κ + μ) (equal to E, ν only at ν = 1/4)."""
    for nu in (0.25, 0.4):
        kappa, mu = 2 * (1 + nu) / (3 * (1 - 2 * nu)), 1.0
        E2, nu2 = V.linearised_moduli(kappa, mu, d=2)
        assert E2 == pytest.approx(4 * kappa * mu / (kappa + mu), rel=1e-5)
        assert nu2 == pytest.approx((kappa - mu) / (kappa + mu), abs=1e-5)
    assert V.linearised_moduli(2 * 1.4 / 0.6, 1.0, d=2)[1] > 0.6  # nu = 0.4 reads as 0.65 in 2D


@pytest.mark.parametrize("degree,ns,order", [(1, [8, 16, 32], 2.0), (2, [4, 8, 16], 3.0)])
def test_manufactured_solution_order(degree, ns, order):
    errors = [V.manufactured_error(n, degree) for n in ns]
    assert V.observed_orders(errors, [1 / n for n in ns])[-1] == pytest.approx(order, abs=0.1)


def test_oscillating_layer_conserves_energy_for_rho_inf_1():
    """Isotropic layer, ρ∞ = 1: energy kept to the integrator's second order (drift ÷ ≥ 3 per
    halving of Δt), and to 5e-5 at Δt = 0.1 (a quarter period is ~1)."""
    drift = [np.abs(V.oscillating_layer_energy(1.0, dt, round(2 / dt), fibers=False) - 1).max()
             for dt in (0.1, 0.05)]
    assert drift[0] < 5e-5 and drift[0] / drift[1] > 3


def test_oscillating_layer_dissipates_for_rho_inf_below_1():
    e1 = V.oscillating_layer_energy(1.0, 0.1, 20)
    e05 = V.oscillating_layer_energy(0.5, 0.1, 20)
    assert e05[-1] < 0.95 and e05[-1] < e1[-1] - 0.05


def test_stiff_and_extreme_cases_end_cleanly():
    """k1 = 500 μ, k2 = 50; exp overflow; collapse; inversion; sharp/smoothed switch: each case
    converges with finite values or stops with a reason, never a NaN result."""
    rows = {r["case"]: r for r in V.stiff_cases()}
    for r in rows.values():
        assert r["status"] == "converged" or r["status"].startswith(("failed cleanly", "stopped"))
        assert np.isfinite(r["min_J"]) and np.isfinite(r["exponent"])
    assert rows["k1 = 500 mu, k2 = 50, stretch 1.3 along fibers"]["status"] == "converged"
    assert rows["k1 = 500 mu, k2 = 50, stretch 1.3 along fibers"]["exponent"] == pytest.approx(50 * 0.69**2)
    assert rows["k1 = 500 mu, k2 = 50, stretch 2.2 along fibers"]["status"].startswith(
        "stopped: fiber law overflow")                      # exp(737) would be inf
    assert rows["k1 = 500 mu, k2 = 50, stretch 3.2 along fibers"]["status"] != "converged"
    assert "collapsed" in rows["compression to det F = 9e-4"]["status"]
    assert "collapsed" in rows["inverted (det F < 0) imposed"]["status"]
    # smoothing the switch lets the stiffest inhomogeneous case converge
    assert rows["ridge load, k1 = 500 mu, k2 = 50, 30 deg, switch delta = 0.05"]["status"] == "converged"
    sharp = rows["ridge load, k1 = 44 mu, k2 = 10, 30 deg, switch delta = 0"]
    smooth = rows["ridge load, k1 = 44 mu, k2 = 10, 30 deg, switch delta = 0.01"]
    assert sharp["status"] == smooth["status"] == "converged"
    assert smooth["newton"] <= sharp["newton"] and smooth["uy"] == pytest.approx(sharp["uy"], rel=0.01)


def test_p1_locks_near_incompressibility_p2_does_not():
    rows = {(r["nu"], r["degree"]): r["error"] for r in V.locking_table(n=8, reference_n=32)}
    assert rows[(0.499, 1)] > 2.5 * rows[(0.25, 1)]      # P1: locking
    assert rows[(0.499, 2)] < 0.05                       # P2 on the same mesh: fine


def test_scene_material_durotaxis_gradient_and_fibers():
    """The scene's material: E linear 5 → 50 kPa in x (Fig. 4), fibers as Constants (Fig. 3)."""
    from dolfinx import fem, mesh as dmesh
    from mpi4py import MPI
    import ufl
    from fibrotaxis.problem.materials import solid_material
    duro = dimensionless(scene.load("fig4_durotaxis"))
    box = duro.geometry.box
    m = dmesh.create_rectangle(MPI.COMM_SELF, [[0, 0], [box[0], 0.3]], [20, 2])
    mat = solid_material(duro, m)
    assert mat.fibers == ()
    mean_mu = fem.assemble_scalar(fem.form(mat.matrix.mu * ufl.dx)) / (box[0] * 0.3)
    assert mean_mu == pytest.approx(sum(duro.solid.mu) / 2, rel=1e-12)
    x_mu = fem.assemble_scalar(fem.form(ufl.SpatialCoordinate(m)[0] * mat.matrix.mu * ufl.dx))
    lo, hi = duro.solid.mu  # first moment of a linear profile
    assert x_mu / (0.3 * box[0] ** 2) == pytest.approx(lo / 2 + (hi - lo) / 3, rel=1e-12)
    fig3 = dimensionless(scene.load("fig3", {"fibers.switch_delta": 0.01}))
    mat = solid_material(fig3, m)
    (fam,) = mat.fibers
    assert float(fam.k1.value) == pytest.approx(fig3.fibers[0].k1) and fam.delta == 0.01
    sharp = dimensionless(scene.load("fig3"))
    s = sharp.solid
    fam = sharp.fibers[0]
    for F in (np.array([[1.1, 0.05], [0.0, 0.95]]), np.array([[0.9, 0.0], [0.1, 0.9]])):
        P_scene = V.ufl_P_at(F, lambda mm: solid_material(sharp, mm))
        P = V.closed_form_P(F, s.kappa, s.mu, [(fam.k1, fam.k2, fam.direction)])
        assert np.abs(P_scene - P).max() < 1e-12 * np.abs(P).max()
