"""The solver (fibrotaxis.solve), by room: Newton's step limit, per-field convergence, its
PETSc defaults, its retry and the release of its PETSc objects (`newton`); the index sets and a
field's form handed over as its block (`fieldsplit`); the sum of inverses (`schur`).

The step limit (`NewtonOptions.max_residual_growth`) on residuals whose Newton iterates are
known in closed form. For R(u) = e^u − 1 (one DG0 value per cell, each cell its own scalar
equation, root u = 0), Newton's full step from u₀ is u₁ = u₀ − 1 + e^(−u₀). From u₀ = −5 it
lands at u₁ = 142.4, where R is e^142, and every later step comes back by less than 1
(u − 1 + e^(−u)): 148 iterations. That is the fibers' exponential energy overstretched by a
first Newton step in the coupled runs (docs/numerics.md, "Newton's step limit"). From u₀ = 1
every full step lowers R, so the limit must leave the solve as it is.
"""

import gc
import math
import re

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

from fibrotaxis import compat, problem as P, scene, verification as V
from fibrotaxis.solve import (MAX_HALVINGS, NewtonOptions, NewtonSolver, SumOfInverses,
                              split_index_sets)
from fibrotaxis.solve.schur import _Matrices
from fibrotaxis.time.stepping import step
from blocktools import assert_field_forms_are_their_blocks
from meshtools import COARSE


# --- newton: the step limit ---------------------------------------------------------------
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


# --- newton: per-field convergence, PETSc defaults, the retry, the release ----------------
def test_per_field_convergence_is_reported():
    osc = V.Oscillator(0.1, 0.5)
    result = step(osc.ga, osc.solver)
    assert result.converged and set(result.residuals) == {"0", "1"}
    assert result.iterations == 1 and max(result.residuals.values()) < 1e-12


def test_paper_tolerances_per_field():
    """rtol on each field separately: a field far from converged keeps Newton going even when
    another is at round-off (a norm over all fields would stop)."""
    osc = V.Oscillator(0.1, 0.5)
    q = ufl.TestFunctions(osc.W)
    # a nonlinear second field: Newton needs several iterations for it alone
    F = (ufl.split(osc.ga.y)[0] - 1.0) * q[0] * ufl.dx \
        + (ufl.exp(ufl.split(osc.ga.y)[1]) - 50.0) * q[1] * ufl.dx
    solver = NewtonSolver(F, osc.ga.y, options=NewtonOptions(rtol=1e-8, atol=1e-300, stol=0.0,
                                                             prefix="perfield_"))
    result = solver.solve()
    assert result.converged and result.iterations > 2
    assert result.residuals["1"] < 1e-8 * result.initial_residuals["1"]


def test_solver_defaults_do_not_leak_into_the_next_solver():
    """Two solvers under one prefix with different defaults (here the Krylov method; the
    channel scenes change the line search the same way) each get their own: our defaults leave
    the PETSc options database once the SNES has read them. A user's option there still wins."""
    osc = V.Oscillator(0.1, 0.5)
    F = osc.ga.residual(lambda Y, Yd: sum(ufl.inner(y, q) for y, q in
                                          zip(Y, ufl.TestFunctions(osc.W))) * ufl.dx)

    def ksp_type(**petsc):
        options = NewtonOptions(prefix="leak_")
        options.petsc.update(petsc)
        return NewtonSolver(F, osc.ga.y, options=options).snes.getKSP().getType()

    assert ksp_type(ksp_type="gmres") == "gmres"
    assert ksp_type() == "preonly"
    assert not PETSc.Options().hasName("leak_ksp_type")
    PETSc.Options()["leak_ksp_type"] = "cg"
    try:
        assert ksp_type(ksp_type="gmres") == "cg"
    finally:
        PETSc.Options().delValue("leak_ksp_type")


@pytest.mark.parametrize("u0", [1.0, 3.0])
def test_a_failed_full_step_solve_is_redone_with_backtracking(u0):
    """atan(u) = 0: full Newton steps converge from |u0| < 1.39 and diverge beyond (the
    iterates alternate and grow until the Jacobian 1/(1 + u²) underflows and the LU fails);
    the backtracking retry then converges from the same start, on a fresh factorisation.
    Without the fallback the solve from 3 fails; from 1 no retry is needed."""
    V = compat.function_space(mesh.create_unit_interval(MPI.COMM_SELF, 2), "DG", 0)
    u = fem.Function(V)
    F = ufl.atan(u) * ufl.TestFunction(V) * ufl.dx

    def solve(**kw):
        u.x.array[:] = u0
        solver = NewtonSolver(F, u, options=NewtonOptions(rtol=1e-10, atol=1e-12, stol=0.0,
                                                          max_it=15, prefix="atan_", **kw))
        return solver.solve()
    result = solve()
    assert result.converged and np.allclose(u.x.array, 0.0, atol=1e-10)
    plain = solve(fallback_linesearch=None)
    assert plain.converged == (u0 < 1.39)
    if u0 > 1.39:
        assert result.iterations > plain.iterations   # the failed try's are counted too
    else:
        assert result.iterations == plain.iterations


def test_a_destroyed_solver_lets_go_of_its_factorisation():
    """After `destroy` (and the garbage collector) only the test's own handle holds the LU
    factorisation, and the solved field lives on. Without it PETSc keeps a second reference
    (measured): the remeshing runs grew by one factorisation per remesh, 0.75 GB per rank at
    Fig. 3's 196k dofs, until the solver replaced at a remesh was destroyed."""
    solver, u = exponential_solver(1.0, 10.0)
    assert solver.solve().converged
    factor = solver.snes.getKSP().getPC().getFactorMatrix()
    assert factor.getRefCount() > 1
    solver.destroy()
    del solver
    gc.collect()
    assert factor.getRefCount() == 1
    assert np.allclose(u.x.array, 0.0, atol=1e-10)


# --- fieldsplit: index sets and the fields' forms -----------------------------------------
@pytest.fixture(scope="module")
def fig3():
    return P.build(scene.load("fig3", {**COARSE, "numerics.eps": 40e-6}), MPI.COMM_SELF)


def test_index_sets_partition_the_owned_dofs(fig3):
    """The fieldsplit blocks, one per field or grouped, cover each owned dof once."""
    W = fig3.fields.W
    n_owned = W.dofmap.index_map.size_local
    first = W.dofmap.index_map.local_range[0]
    for groups in (None, [["v", "p"], ["c", "mu"], ["u"]]):
        sets = split_index_sets(fig3.fields.owned_dofs(), groups, first, MPI.COMM_SELF)
        indices = np.concatenate([s.getIndices() for s in sets.values()])
        assert len(indices) == n_owned and len(np.unique(indices)) == n_owned
        assert indices.min() == first and indices.max() == first + n_owned - 1
    assert list(sets) == ["v_p", "c_mu", "u"]
    sizes = {name: s.getSize() for name, s in
             split_index_sets(fig3.fields.owned_dofs(), None, first, MPI.COMM_SELF).items()}
    assert list(sizes) == list(fig3.fields.names)
    assert sizes["c"] == sizes["mu"] == sizes["p"] and sizes["v"] == sizes["u"]   # P1, P2 pairs


def test_a_vector_fields_components_are_consecutive_dofs(fig3):
    """The solver gives a vector field's blocks its components as block size (nodal AMG):
    in the mixed space the d components of each node are consecutive dofs, component 0
    first; a field whose are not is refused."""
    assert fig3.fields.components() == {"v": 2, "p": 1, "c": 1, "mu": 1, "u": 2}
    for i, name in enumerate(fig3.fields.names):
        V, dofs = fig3.fields.W.sub(i).collapse()
        bs = V.dofmap.index_map_bs
        nodes = np.asarray(dofs).reshape(-1, bs)
        assert bs == fig3.fields.components()[name]
        assert (nodes == nodes[:, :1] + np.arange(bs)).all()
    owned = fig3.fields.owned_dofs()
    sets = split_index_sets(owned, [["v"], ["u", "p"]], 0, MPI.COMM_SELF, fig3.fields.components())
    assert sets["v"].getBlockSize() == 2 and sets["u_p"].getBlockSize() == 1
    with pytest.raises(ValueError, match="components of field 'v' are not consecutive"):
        split_index_sets({"v": owned["v"][1:-1]}, [["v"]], 0, MPI.COMM_SELF, {"v": 2})


def test_a_fields_form_on_its_own_space_is_its_block_of_the_whole_space(fig3):
    """The complements' forms on their field's own space, assembled there, are their blocks
    of the mixed space (`blocktools`; on two ranks in tests/parallel)."""
    assert_field_forms_are_their_blocks(fig3)


def test_a_failed_solve_leaves_the_blocks_in_place():
    """A failed Newton solve resets the preconditioner (a failed factorisation must not be
    reused); the fieldsplit blocks are set again, so that the next solve works (PETSc's reset
    drops them: its set-up would then stop, "must have at least two fields")."""
    s = scene.load("fig3", {**COARSE, "numerics.eps": 40e-6,
                            "numerics.linear_solver": "fieldsplit"})
    p = P.build(s, MPI.COMM_SELF)
    P.set_initial_state(p)
    solver = P.newton_solver(p)
    start = p.y.x.array.copy()
    p.y.x.array[:] = np.nan
    assert not solver.solve().converged
    p.y.x.array[:] = start
    assert solver.solve().converged


# --- schur: the sum of inverses -----------------------------------------------------------
def test_the_inverses_share_the_options_under_their_common_prefix(tmp_path):
    """Options under <prefix>inverse_ reach every inverse's BoomerAMG, an inverse's own
    (<prefix>inverse_<i>_) win, and the options database is left as it was."""
    n = 4
    aij = lambda d: PETSc.Mat().createAIJ((n, n), csr=(  # noqa: E731
        np.arange(n + 1, dtype=PETSc.IntType), np.arange(n, dtype=PETSc.IntType), d),
        comm=MPI.COMM_SELF)
    context = _Matrices(PETSc.Vec().createWithArray(np.ones(n), comm=MPI.COMM_SELF))
    context.matrices = [aij(np.full(n, 2.0)), aij(np.full(n, 3.0))]
    shell = PETSc.Mat().createPython((n, n), context, comm=MPI.COMM_SELF)
    shell.setUp()
    opts = PETSc.Options()
    opts["tsi_inverse_pc_hypre_boomeramg_coarsen_type"] = "HMIS"
    opts["tsi_inverse_1_pc_hypre_boomeramg_coarsen_type"] = "PMIS"
    before = dict(opts.getAll())
    pc = PETSc.PC().createPython(SumOfInverses(), comm=MPI.COMM_SELF)
    pc.setOptionsPrefix("tsi_")
    pc.setOperators(aij(np.full(n, 5.0)), shell)
    pc.setUp()
    assert dict(opts.getAll()) == before
    y = shell.createVecLeft()
    pc.apply(context.mode, y)                        # sets the inverses' BoomerAMG up
    for i, expected in enumerate(("HMIS", "PMIS")):
        path = tmp_path / f"inverse_{i}.txt"
        viewer = PETSc.Viewer().createASCII(str(path), comm=MPI.COMM_SELF)
        pc.getPythonContext().ksps[i].getPC().view(viewer)
        viewer.destroy()
        assert re.search(rf"Coarsen type\s+{expected}\n", path.read_text())
    for name in ("tsi_inverse_pc_hypre_boomeramg_coarsen_type",
                 "tsi_inverse_1_pc_hypre_boomeramg_coarsen_type"):
        opts.delValue(name)


def test_the_sum_of_inverses_is_exact_on_the_constant_mode():
    """SumOfInverses applies sum_i A_i^-1 x + z (z.x)/(z.S z): on diagonal A_i (which one
    BoomerAMG cycle inverts exactly) the formula to round-off, so S z is mapped to z plus the
    A_i^-1 S z; z is zero on the rows a condition holds."""
    n = 6
    dense = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1) + 0.1 * np.eye(n)
    aij = lambda a: PETSc.Mat().createAIJ((n, n), csr=(  # noqa: E731
        np.arange(0, n * n + 1, n, dtype=PETSc.IntType),
        np.tile(np.arange(n, dtype=PETSc.IntType), n), a.ravel()), comm=MPI.COMM_SELF)
    S = aij(dense)
    diagonals = [np.linspace(1, 2, n), np.linspace(3, 1, n)]
    z = np.ones(n)
    z[0] = 0.0
    context = _Matrices(PETSc.Vec().createWithArray(z.copy(), comm=MPI.COMM_SELF))
    context.matrices = [aij(np.diag(d)) for d in diagonals]
    shell = PETSc.Mat().createPython((n, n), context, comm=MPI.COMM_SELF)
    shell.setUp()
    pc = PETSc.PC().createPython(SumOfInverses(), comm=MPI.COMM_SELF)
    pc.setOperators(S, shell)
    pc.setUp()
    x = np.random.default_rng(1).standard_normal(n)
    y = S.createVecLeft()
    pc.apply(PETSc.Vec().createWithArray(x, comm=MPI.COMM_SELF), y)
    expected = sum(x / d for d in diagonals) + z * (z @ x) / (z @ dense @ z)
    assert np.allclose(y.array, expected, rtol=1e-12, atol=1e-12)
