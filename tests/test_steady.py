"""Steady states by Newton with continuation in the load (fibrotaxis.time.steady): the increment
halves after a failed solve and doubles after a converged one, on a toy solver and on a residual
whose Newton iterates and root are known in closed form.

R(u) = arctan(u − λ u*) (one DG0 value per cell, each cell its own scalar equation) has the root
u = λ u*. Newton's step on arctan is u − (1 + u²) arctan u: from a distance d to the root it
lands farther on the other side when (1 + d²) arctan d > 2d, i.e. beyond d_c = 1.3917, and the
iterates then grow without bound. From u = 0 with u* = 5 the full load (d = 5) and its half
(2.5) fail, the quarter (1.25) converges; from there every increment 0.5 (d = 2.5) fails and
0.25 converges: the loads 0.25, 0.5, 0.75, 1, four solves rejected, u = 5 at the end.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from scipy.optimize import brentq

from fibrotaxis import compat
from fibrotaxis.solve import NewtonOptions, NewtonSolver
from fibrotaxis.time.genalpha import GeneralizedAlpha
from fibrotaxis.time.steady import continuation
from fibrotaxis.time.stepping import StepFailure

ROOT = 5.0


class _Toy:
    """A solver that converges only for load increments up to `reach` from the last converged
    load, and the integrator it solves for (the state is the last converged load)."""

    def __init__(self, reach):
        self.reach, self.converged_load, self.load = reach, 0.0, 0.0
        self.y = SimpleNamespace(x=SimpleNamespace(array=np.zeros(1)))

    def set_load(self, load):
        self.load = load

    def solve(self):
        ok = self.load - self.converged_load <= self.reach + 1e-15
        return type("R", (), {"converged": ok, "iterations": 3, "reason": "toy"})()

    def restore(self):
        pass

    def commit(self):
        self.converged_load = self.load


def _continue(toy, **kwargs):
    return continuation(toy, toy, toy.set_load, **kwargs)


def test_continuation_halves_and_doubles_the_increment():
    assert _continue(_Toy(1.0)).loads == [1.0]
    report = _continue(_Toy(0.3))
    assert report.loads == [0.25, 0.5, 0.75, 1.0] and report.rejected == 4
    with pytest.raises(StepFailure, match="stopped at load 0"):
        _continue(_Toy(1e-4), max_halvings=4)


def _arctan():
    """(integrator, solver, load) of R(u) = arctan(u − λ u*) from u ≡ 0; plain Newton steps
    (no line search, no step limit), 30 iterations at most."""
    V = compat.function_space(mesh.create_unit_interval(MPI.COMM_SELF, 4), "DG", 0)
    u = fem.Function(V)
    load = fem.Constant(V.mesh, 0.0)
    F = ufl.atan(u - ROOT * load) * ufl.TestFunction(V) * ufl.dx
    options = NewtonOptions(rtol=1e-12, atol=1e-13, stol=0.0, max_it=30,
                            max_residual_growth=None, fallback_linesearch=None)
    return GeneralizedAlpha(u, 1.0), NewtonSolver(F, u, options=options), load


def test_newtons_reach_on_arctan_is_the_closed_form():
    d_c = brentq(lambda d: (1 + d * d) * math.atan(d) - 2 * d, 1.0, 2.0)
    assert d_c == pytest.approx(1.3917, abs=1e-4) and 0.25 * ROOT < d_c < 0.5 * ROOT


def test_continuation_reaches_the_closed_form_root():
    ga, solver, load = _arctan()
    accepted = []

    def on_step(result, at):
        accepted.append((at, result.iterations, ga.y.x.array.copy()))

    report = continuation(ga, solver, lambda x: setattr(load, "value", x), on_step=on_step)
    assert report.loads == [0.25, 0.5, 0.75, 1.0] and report.rejected == 4
    assert report.steps == len(accepted) == 4
    for at, _, u in accepted:                       # each accepted state is its load's root
        assert np.allclose(u, at * ROOT, rtol=0, atol=1e-12)
    assert report.newton_iterations > sum(its for _, its, _ in accepted)  # the rejected ones too
    assert np.array_equal(ga.y_n.x.array, ga.y.x.array)                  # committed


def test_a_continuation_that_runs_out_of_halvings_keeps_the_last_converged_state():
    """max_halvings = 1: the full load and its half fail, the solve stops at load 0 with the
    state and the load set back there."""
    ga, solver, load = _arctan()
    with pytest.raises(StepFailure, match="stopped at load 0: Newton failed 2 times"):
        continuation(ga, solver, lambda x: setattr(load, "value", x), max_halvings=1)
    assert float(load.value) == 0.0 and not ga.y.x.array.any() and not ga.y_n.x.array.any()
