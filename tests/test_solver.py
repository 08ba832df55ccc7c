"""The nonlinear solver's step limit (`NewtonOptions.max_residual_growth`), on residuals whose
Newton iterates are known in closed form, and the release of its PETSc objects.

For R(u) = e^u − 1 (one DG0 value per cell, each cell its own scalar equation, root u = 0),
Newton's full step from u₀ is u₁ = u₀ − 1 + e^(−u₀). From u₀ = −5 it lands at u₁ = 142.4,
where R is e^142, and every later step comes back by less than 1 (u − 1 + e^(−u)): 148
iterations. That is the fibers' exponential energy overstretched by a first Newton step in the
coupled runs (docs/numerics.md, "Newton's step limit"). From u₀ = 1 every full step lowers R,
so the limit must leave the solve as it is.
"""

import math

import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.solve.solver import MAX_HALVINGS, NewtonOptions, NewtonSolver


def exponential_solver(u0: float, growth: float | None, comm=MPI.COMM_WORLD):
    """Newton on e^u − 1 = 0 from u ≡ u0: (solver, u)."""
    V = compat.function_space(mesh.create_unit_interval(comm, 8), "DG", 0)
    u = fem.Function(V)
    u.x.array[:] = u0
    F = (ufl.exp(u) - 1.0) * ufl.TestFunction(V) * ufl.dx
    options = NewtonOptions(rtol=1e-12, atol=1e-13, stol=0.0, max_it=200,
                            max_residual_growth=growth, fallback_linesearch=None)
    return NewtonSolver(F, u, options=options), u


def exponential_solve(u0: float, growth: float | None, comm=MPI.COMM_WORLD):
    """(result, halvings, u's values) of `exponential_solver`'s solve."""
    solver, u = exponential_solver(u0, growth, comm)
    result = solver.solve()
    return result, solver.halvings, u.x.array.copy()


def test_an_overshooting_step_is_halved_and_newton_converges_at_once():
    plain, halvings, _ = exponential_solve(-5.0, None)
    assert plain.converged and halvings == 0
    # the closed-form count, with the solver's test: the residual vector holds R(u)/8 in each
    # of the 8 cells, so its norm is |R(u)|/√8, converged below atol or below rtol × the first
    norm = lambda u: abs(math.expm1(u)) / math.sqrt(8)                   # noqa: E731
    u, its = -5.0, 0
    while not (norm(u) < 1e-13 or norm(u) < 1e-12 * norm(-5.0)):
        u, its = u - 1 + math.exp(-u), its + 1
    assert plain.iterations == its > 140

    limited, halvings, values = exponential_solve(-5.0, 10.0)
    assert limited.converged
    assert np.allclose(values, 0.0, atol=1e-12)
    # the first step (147.4 long) is halved until e^u − 1 is within 10 |R(u₀)|:
    # −5 + 147.4 / 2^k ≤ ln(1 + 10 (1 − e^−5)), k = 5; after it every step lowers R
    assert halvings == 5
    assert limited.iterations <= 8


def test_steps_that_lower_the_residual_are_left_whole():
    plain, _, u_plain = exponential_solve(1.0, None)
    limited, halvings, u_limited = exponential_solve(1.0, 10.0)
    assert halvings == 0
    assert limited.iterations == plain.iterations
    assert np.array_equal(u_limited, u_plain)


def test_a_step_that_overshoots_at_its_last_halving_fails_the_solve():
    """From −30 the full step is e^30 long, and even 2^−8 of it overflows: the solver takes that
    much, the residual is not finite, and the solve fails (for the caller's retry) instead of
    halving without end."""
    result, halvings, _ = exponential_solve(-30.0, 10.0)
    assert halvings == MAX_HALVINGS
    assert not result.converged


def test_a_destroyed_solver_lets_go_of_its_factorisation():
    """After `destroy` (and the garbage collector) only the test's own handle holds the LU
    factorisation, and the solved field lives on. Without it PETSc keeps a second reference
    (measured): the remeshing runs grew by one factorisation per remesh, 0.75 GB per rank at
    Fig. 3's 196k dofs, until the solver replaced at a remesh was destroyed."""
    import gc
    solver, u = exponential_solver(1.0, 10.0)
    assert solver.solve().converged
    factor = solver.snes.getKSP().getPC().getFactorMatrix()
    assert factor.getRefCount() > 1
    solver.destroy()
    del solver
    gc.collect()
    assert factor.getRefCount() == 1
    assert np.allclose(u.x.array, 0.0, atol=1e-10)
