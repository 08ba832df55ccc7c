"""Generalized-α and the SNES wrapper on ODEs with exact solutions (fibrotaxis.verification)."""

import numpy as np
import pytest
import ufl

from fibrotaxis import verification as V
from fibrotaxis.time.genalpha import jwh_parameters
from fibrotaxis.solve import NewtonOptions, NewtonSolver
from fibrotaxis.time.stepping import step

DTS = [0.1, 0.05, 0.025]


def test_jwh_parameters():
    assert jwh_parameters(1.0) == (0.5, 0.5, 0.5)                     # the midpoint rule
    assert jwh_parameters(0.0) == (1.5, 1.0, 1.0)
    for rho in (0.0, 0.3, 0.5, 1.0):                                   # second-order condition
        am, af, g = jwh_parameters(rho)
        assert g == pytest.approx(0.5 + am - af)
    with pytest.raises(ValueError):
        jwh_parameters(1.5)


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_second_order_for_every_rho_inf(rho_inf):
    errors = [V.oscillator_error(dt, rho_inf) for dt in DTS]
    assert V.observed_orders(errors, DTS)[-1] == pytest.approx(2.0, abs=0.1)


def test_backward_euler_is_first_order():
    dts = [0.02, 0.01, 0.005]
    errors = [V.oscillator_error(dt, None) for dt in dts]
    assert V.observed_orders(errors, dts)[-1] == pytest.approx(1.0, abs=0.1)


def test_algebraic_field_keeps_second_order():
    """A constraint e = (v² + ω² x²)/2 with e taken at t_{n+1} does not spoil the order."""
    errors = [V.oscillator_error(dt, 0.5, algebraic_energy=True) for dt in DTS]
    assert V.observed_orders(errors, DTS)[-1] == pytest.approx(2.0, abs=0.1)


def test_algebraic_field_is_at_the_new_time():
    """The constraint holds on the stage; with α_f = 1 (ρ∞ = 0) the stage is t_{n+1}."""
    osc = V.Oscillator(0.1, 0.0, algebraic_energy=True).run(1.0)
    assert osc.value(2) == pytest.approx(osc.energy(), rel=1e-12)


@pytest.mark.parametrize("rho_inf", [0.0, 0.25, 0.5, 0.8, 1.0])
def test_stiff_amplification_factor_is_rho_inf(rho_inf):
    assert V.amplification_factor(rho_inf) == pytest.approx(rho_inf, abs=0.01)


def test_conservative_oscillator_keeps_its_energy_for_rho_inf_1():
    assert np.abs(V.oscillator_energies(1.0) - 1).max() < 1e-10  # midpoint: exact for quadratics


def test_oscillator_loses_energy_for_rho_inf_below_1():
    """Numerical dissipation grows as ρ∞ falls (not monotone step to step: generalized-α damps
    in the spectral sense)."""
    loss = {rho: 1 - V.oscillator_energies(rho)[-1] for rho in (0.0, 0.5, 0.9)}
    assert loss[0.0] > loss[0.5] > loss[0.9] > 1e-5


def test_changing_dt_and_rho_inf_does_not_recompile():
    osc = V.Oscillator(0.1, 0.5)
    form = osc.solver.problem.L
    osc.ga.set_dt(0.05)
    osc.ga.set_rho_inf(0.0)
    assert osc.solver.problem.L is form
    assert float(osc.ga.dt.value) == 0.05 and float(osc.ga.alpha_f.value) == 1.0
    osc.run(0.5)  # and the new values are used: the same answer as a fresh rho_inf = 0 run
    fresh = V.Oscillator(0.05, 0.0).run(0.5)
    assert osc.value(0) == pytest.approx(fresh.value(0), rel=1e-12)


def test_failed_solve_restores_the_state_and_reports():
    osc = V.Oscillator(0.1, 0.5, max_it=0)   # no iteration allowed: the step must fail
    before = osc.ga.y_n.x.array.copy()
    result = step(osc.ga, osc.solver)
    assert not result.converged and result.reason == "DIVERGED_MAX_IT"
    assert np.array_equal(osc.ga.y.x.array, before) and np.array_equal(osc.ga.y_n.x.array, before)
    assert osc.ga.t == 0.0


@pytest.mark.parametrize("tracked", [True, False])
def test_a_tracked_product_is_conserved_exactly(tracked):
    """ȧ = −a and ∂t(a b) = 0 (the shape of the ALE mass law ∂t(J c) = 0): with the product
    advanced by the integrator (GeneralizedAlpha.track) a b stays at its initial value to
    round-off; with the chain rule a ḃ + ȧ b at the stage it drifts (at O(Δt²))."""
    from fibrotaxis import compat
    W, ga = V._ode(2, 0.1, 0.5)
    q = ufl.TestFunctions(W)
    dx = ufl.Measure("dx", metadata={"quadrature_degree": 2})
    a_end, b_end = ga.end_values()
    rate = ga.track(a_end * b_end, compat.quadrature_space(W.mesh, 2)) if tracked else None

    def R(Y, Yd):
        product_rate = rate if tracked else Y[0] * Yd[1] + Yd[0] * Y[1]
        return (Yd[0] + Y[0]) * q[0] * dx + product_rate * q[1] * dx

    solver = NewtonSolver(ga.residual(R), ga.y, options=NewtonOptions(
        rtol=1e-13, atol=1e-14, stol=0.0, max_it=10, prefix=f"track{int(tracked)}_"))
    ga.y_n.x.array[:] = 1.0
    a_dofs, b_dofs = (W.sub(i).collapse()[1] for i in (0, 1))
    ga.ydot_n.x.array[a_dofs], ga.ydot_n.x.array[b_dofs] = -1.0, 1.0   # consistent: b = 1/a
    ga.restore()
    ga.reset_tracked()
    for _ in range(20):
        assert step(ga, solver).converged
    product = float(np.prod(ga.y_n.x.array))
    assert ga.y_n.x.array[a_dofs][0] == pytest.approx(np.exp(-2.0), rel=5e-3)   # O(Δt²)
    if tracked:
        assert product == pytest.approx(1.0, abs=1e-12)
    else:
        assert abs(product - 1.0) > 1e-4
