"""Generalized-α and the SNES wrapper on ODE systems with exact solutions, assembled with dolfinx
on a one-cell mesh (DG0 unknowns: each field is one number)."""

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh as dmesh
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.genalpha import GeneralizedAlpha, jwh_parameters
from fibrotaxis.solver import NewtonOptions, NewtonSolver

TIGHT = NewtonOptions(rtol=1e-13, atol=1e-13, stol=0.0, max_it=5, prefix="test_ode_")


def ode_system(n_fields, dt, rho_inf, algebraic=None):
    m = dmesh.create_unit_interval(MPI.COMM_SELF, 1)
    W = compat.mixed_space(m, [("DG", 0, ())] * n_fields) if n_fields > 1 \
        else compat.function_space(m, "DG", 0)
    y = fem.Function(W)
    return m, W, y, GeneralizedAlpha(y, dt, rho_inf, algebraic)


def oscillator(omega, damping, dt, rho_inf, be=False, algebraic_energy=False):
    """x' = v, v' = -omega^2 x - 2 damping omega v [, e = (v^2 + omega^2 x^2)/2 algebraic]."""
    n = 3 if algebraic_energy else 2
    m, W, y, ga = ode_system(n, dt, 0.0 if be else rho_inf, (False, False, True)[:n])
    if be:
        ga.set_backward_euler()
    q = ufl.TestFunctions(W)

    def R(Y, Yd):
        r = (Yd[0] - Y[1]) * q[0] * ufl.dx + (Yd[1] + omega**2 * Y[0] + 2 * damping * omega * Y[1]) * q[1] * ufl.dx
        if algebraic_energy:
            r += (Y[2] - 0.5 * (Y[1] ** 2 + omega**2 * Y[0] ** 2)) * q[2] * ufl.dx
        return r

    solver = NewtonSolver(ga.residual(R), y, options=TIGHT)
    return ga, solver, W


def set_state(ga, W, values, rates):
    for i, (v, r) in enumerate(zip(values, rates)):
        _, dofs = W.sub(i).collapse()
        ga.y_n.x.array[dofs] = v
        ga.ydot_n.x.array[dofs] = r
    ga.restore()


def component(fun, W, i):
    return float(fun.x.array[W.sub(i).collapse()[1]][0])


def run_oscillator(dt, T, rho_inf, be=False, omega=2.0, damping=0.1, algebraic_energy=False):
    ga, solver, W = oscillator(omega, damping, dt, rho_inf, be, algebraic_energy)
    x0, v0 = 1.0, 0.0
    rates = [v0, -omega**2 * x0 - 2 * damping * omega * v0]  # consistent initial rates
    set_state(ga, W, [x0, v0, 0.5 * omega**2] if algebraic_energy else [x0, v0],
              rates + [0.0] if algebraic_energy else rates)
    for _ in range(round(T / dt)):
        assert ga.step(solver).converged
    wd = omega * math.sqrt(1 - damping**2)
    exact = math.exp(-damping * omega * T) * (math.cos(wd * T) + damping * omega / wd * math.sin(wd * T))
    return component(ga.y_n, W, 0), exact, ga, W


def observed_order(errors, dts):
    return math.log(errors[-2] / errors[-1]) / math.log(dts[-2] / dts[-1])


def test_jwh_parameters():
    assert jwh_parameters(1.0) == (0.5, 0.5, 0.5)                    # midpoint rule
    am, af, g = jwh_parameters(0.0)
    assert (am, af, g) == (1.5, 1.0, 1.0)
    for rho in (0.0, 0.3, 0.5, 1.0):                                  # second-order condition
        am, af, g = jwh_parameters(rho)
        assert g == pytest.approx(0.5 + am - af)
    with pytest.raises(ValueError):
        jwh_parameters(1.5)


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_second_order_for_every_rho_inf(rho_inf):
    dts = [0.1, 0.05, 0.025]
    errors = [abs(np.subtract(*run_oscillator(dt, 2.0, rho_inf)[:2])) for dt in dts]
    assert observed_order(errors, dts) == pytest.approx(2.0, abs=0.1)


def test_algebraic_field_keeps_second_order():
    """A constraint (here e = (v^2 + omega^2 x^2)/2) with e taken at t_{n+1} does not spoil the
    order of the differential fields."""
    dts = [0.1, 0.05, 0.025]
    errors = [abs(np.subtract(*run_oscillator(dt, 2.0, 0.5, algebraic_energy=True)[:2])) for dt in dts]
    assert observed_order(errors, dts) == pytest.approx(2.0, abs=0.1)


def test_algebraic_field_is_at_the_new_time():
    """The constraint is imposed on the stage values; with alpha_f = 1 (rho_inf = 0) the stage
    is t_{n+1}, so e_{n+1} = E(x_{n+1}, v_{n+1}) exactly."""
    x, _, ga, W = run_oscillator(0.1, 1.0, 0.0, algebraic_energy=True)
    v = component(ga.y_n, W, 1)
    assert component(ga.y_n, W, 2) == pytest.approx(0.5 * (v**2 + 4.0 * x**2), rel=1e-12)


def test_backward_euler_is_first_order():
    dts = [0.02, 0.01, 0.005]
    errors = [abs(np.subtract(*run_oscillator(dt, 2.0, None, be=True)[:2])) for dt in dts]
    assert observed_order(errors, dts) == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("rho_inf", [0.0, 0.25, 0.5, 0.8, 1.0])
def test_stiff_amplification_factor_is_rho_inf(rho_inf):
    """y' = lambda y, lambda dt = -1e8: the spectral radius of the one-step map on (y, dt y')
    equals rho_inf."""
    dt, lam = 1.0, -1e8
    m, W, y, ga = ode_system(1, dt, rho_inf)
    q = ufl.TestFunction(W)
    solver = NewtonSolver(ga.residual(lambda Y, Yd: (Yd - lam * Y) * q * ufl.dx), y,
                          options=NewtonOptions(rtol=1e-14, atol=1e-300, stol=0.0, max_it=3,
                                                prefix="test_amp_"))
    columns = []
    for y0, ydot0 in ((1.0, 0.0), (0.0, 1.0 / dt)):
        ga.y_n.x.array[:], ga.ydot_n.x.array[:] = y0, ydot0
        assert ga.step(solver).converged
        columns.append([ga.y_n.x.array[0], dt * ga.ydot_n.x.array[0]])
    amplification = np.array(columns).T
    assert max(abs(np.linalg.eigvals(amplification))) == pytest.approx(rho_inf, abs=0.01)


def _energies(rho_inf, steps=200, dt=0.1, omega=2.0):
    ga, solver, W = oscillator(omega, 0.0, dt, rho_inf)
    set_state(ga, W, [1.0, 0.0], [0.0, -omega**2])
    energy = []
    for _ in range(steps):
        assert ga.step(solver).converged
        x, v = component(ga.y_n, W, 0), component(ga.y_n, W, 1)
        energy.append(0.5 * (v**2 + omega**2 * x**2))
    return np.array(energy) / (0.5 * omega**2)


def test_conservative_oscillator_keeps_its_energy_for_rho_inf_1():
    assert np.abs(_energies(1.0) - 1).max() < 1e-10        # midpoint rule: exact for quadratics


def test_oscillator_loses_energy_for_rho_inf_below_1():
    """Numerical dissipation: none at rho_inf = 1, more the smaller rho_inf (not monotone from
    step to step: generalized-alpha damps in the spectral sense)."""
    loss = {rho: 1 - _energies(rho)[-1] for rho in (0.0, 0.5, 0.9)}
    assert loss[0.0] > loss[0.5] > loss[0.9] > 1e-5  # rho_inf = 1 conserves to 1e-10


def test_changing_dt_and_rho_inf_does_not_recompile():
    ga, solver, W = oscillator(2.0, 0.1, 0.1, 0.5)
    form = solver.problem.L
    ga.set_dt(0.05)
    ga.set_rho_inf(0.0)
    assert solver.problem.L is form
    assert float(ga.dt.value) == 0.05 and float(ga.alpha_f.value) == 1.0


def test_failed_solve_restores_the_state_and_reports():
    """max_it = 0 on a problem that needs one iteration: the solve fails, y is back at y_n,
    t did not advance, and the reason is reported."""
    ga, _, W = oscillator(2.0, 0.1, 0.1, 0.5)
    set_state(ga, W, [1.0, 0.0], [0.0, -4.0])
    q = ufl.TestFunctions(W)
    failing = NewtonSolver(ga.residual(lambda Y, Yd: (Yd[0] - Y[1]) * q[0] * ufl.dx
                                       + (Yd[1] + 4 * Y[0]) * q[1] * ufl.dx),
                           ga.y, options=NewtonOptions(rtol=1e-14, atol=1e-300, stol=0.0,
                                                       max_it=0, prefix="test_fail_"))
    before = ga.y_n.x.array.copy()
    result = ga.step(failing)
    assert not result.converged and result.reason.startswith("DIVERGED")
    assert np.array_equal(ga.y.x.array, before) and np.array_equal(ga.y_n.x.array, before)
    assert ga.t == 0.0


def test_per_field_convergence_test_reports_every_field():
    ga, solver, W = oscillator(2.0, 0.1, 0.1, 0.5)
    set_state(ga, W, [1.0, 0.0], [0.0, -4.0])
    result = ga.step(solver)
    assert result.converged and set(result.residuals) == {"0", "1"}
    assert result.iterations == 1 and max(result.residuals.values()) < 1e-12
