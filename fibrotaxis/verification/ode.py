"""Time integration on ODEs with exact answers: a damped oscillator and a stiff scalar mode,
assembled with dolfinx on a one-cell mesh (DG0 unknowns)."""

from __future__ import annotations

import math

import numpy as np
import ufl
from dolfinx import fem, mesh as dmesh
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.time.genalpha import GeneralizedAlpha
from fibrotaxis.solve import NewtonOptions, NewtonSolver
from fibrotaxis.time.stepping import step

__all__ = ["Oscillator", "oscillator_error", "observed_orders", "amplification_factor",
           "oscillator_energies", "TIGHT"]

#: Newton tolerances of the verification problems: far below the errors they measure
TIGHT = dict(rtol=1e-12, atol=1e-12, stol=0.0)


def _ode(n_fields: int, dt: float, rho_inf, algebraic=None):
    m = dmesh.create_unit_interval(MPI.COMM_SELF, 1)
    W = compat.mixed_space(m, [("DG", 0, ())] * n_fields) if n_fields > 1 \
        else compat.function_space(m, "DG", 0)
    y = fem.Function(W)
    ga = GeneralizedAlpha(y, dt, 0.0 if rho_inf is None else rho_inf, algebraic)
    if rho_inf is None:
        ga.set_backward_euler()
    return W, ga


def _component(fun, W, i: int) -> float:
    return float(fun.x.array[W.sub(i).collapse()[1]][0])


class Oscillator:
    """x' = v, v' = −ω² x − 2ζω v [, e = (v² + ω² x²)/2 as an algebraic field]; x(0) = 1, v(0) = 0.

    rho_inf=None: backward Euler."""

    def __init__(self, dt, rho_inf, omega=2.0, damping=0.1, algebraic_energy=False, max_it=5):
        n = 3 if algebraic_energy else 2
        self.omega, self.damping, self.n = omega, damping, n
        self.W, self.ga = _ode(n, dt, rho_inf, (False, False, True)[:n])
        q = ufl.TestFunctions(self.W)
        w2, c = omega**2, 2 * damping * omega

        def R(Y, Yd):
            r = (Yd[0] - Y[1]) * q[0] * ufl.dx + (Yd[1] + w2 * Y[0] + c * Y[1]) * q[1] * ufl.dx
            if algebraic_energy:
                r += (Y[2] - (Y[1] ** 2 + w2 * Y[0] ** 2) / 2) * q[2] * ufl.dx
            return r

        self.solver = NewtonSolver(self.ga.residual(R), self.ga.y,
                                   options=NewtonOptions(**TIGHT, max_it=max_it, prefix="osc_"))
        # consistent initial state and rates
        state = [1.0, 0.0, w2 / 2][:n]
        rates = [0.0, -w2, 0.0][:n]
        for i in range(n):
            dofs = self.W.sub(i).collapse()[1]
            self.ga.y_n.x.array[dofs], self.ga.ydot_n.x.array[dofs] = state[i], rates[i]
        self.ga.restore()

    def value(self, i: int) -> float:
        return _component(self.ga.y_n, self.W, i)

    def energy(self) -> float:
        x, v = self.value(0), self.value(1)
        return (v**2 + self.omega**2 * x**2) / 2

    def exact_x(self, t: float) -> float:
        w, z = self.omega, self.damping
        wd = w * math.sqrt(1 - z**2)
        return math.exp(-z * w * t) * (math.cos(wd * t) + z * w / wd * math.sin(wd * t))

    def run(self, T: float) -> "Oscillator":
        for _ in range(round(T / float(self.ga.dt.value))):
            if not step(self.ga, self.solver).converged:
                raise RuntimeError("oscillator step did not converge")
        return self


def oscillator_error(dt, rho_inf, T=2.0, **kw) -> float:
    osc = Oscillator(dt, rho_inf, **kw).run(T)
    return abs(osc.value(0) - osc.exact_x(T))


def observed_orders(errors, dts):
    return [math.log(e0 / e1) / math.log(h0 / h1)
            for e0, e1, h0, h1 in zip(errors, errors[1:], dts, dts[1:])]


def amplification_factor(rho_inf: float, lam_dt: float = -1e8) -> float:
    """Spectral radius of the one-step map (y, Δt ẏ) → (y, Δt ẏ) of y' = λ y, λΔt → −∞."""
    dt = 1.0
    W, ga = _ode(1, dt, rho_inf)
    q = ufl.TestFunction(W)
    solver = NewtonSolver(ga.residual(lambda Y, Yd: (Yd - lam_dt * Y) * q * ufl.dx), ga.y,
                          options=NewtonOptions(rtol=1e-14, atol=1e-300, stol=0.0, max_it=3,
                                                prefix="amp_"))
    columns = []
    for y0, ydot0 in ((1.0, 0.0), (0.0, 1.0 / dt)):
        ga.y_n.x.array[:], ga.ydot_n.x.array[:] = y0, ydot0
        if not step(ga, solver).converged:
            raise RuntimeError("stiff step did not converge")
        columns.append([ga.y_n.x.array[0], dt * ga.ydot_n.x.array[0]])
    return float(max(abs(np.linalg.eigvals(np.array(columns).T))))


def oscillator_energies(rho_inf, steps=200, dt=0.1) -> np.ndarray:
    """Energy / initial energy after each step, undamped oscillator."""
    osc = Oscillator(dt, rho_inf, damping=0.0)
    e0, out = osc.energy(), []
    for _ in range(steps):
        step(osc.ga, osc.solver)
        out.append(osc.energy() / e0)
    return np.array(out)
