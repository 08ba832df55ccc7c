"""Nonlinear solver: PETSc SNES driven by a dolfinx ``NonlinearProblem``. Knows nothing of physics.

Newton with full steps (``newtonls`` + ``basic``), and when that fails the same solve again from
the same start with the backtracking line search (``bt``: a full step from a non-equilibrium
start can invert cells; ``bt`` also backs off from NaN/Inf); MUMPS LU by default, or GMRES with
PETSc's block preconditioner ``fieldsplit`` over named groups of fields
(`NewtonOptions.fieldsplit`, `fieldsplit_options`; each block's solver set by
``-<prefix>fieldsplit_<block>_*`` options). Backtracking throughout costs more where it is not
needed: near a kink of the residual (the fibers' tension switch) the full step raises ‖F‖ at
first and still converges, while ``bt`` cuts it to a tenth at every iteration, creeping for
10–20 iterations where full steps take 3. A full step that would raise ‖F‖ more than
`NewtonOptions.max_residual_growth` times is halved first (`NewtonSolver._limit_growth`).
Every PETSc option can be changed by prefix, e.g. ``-fibrotaxis_ksp_type gmres``, from the
command line or ``PETSc.Options()``; options already set there take precedence over ours. Our
defaults (`NewtonOptions.petsc`) enter the options database only while this solver reads it
(set-up and solves: the LU factor reads its options, e.g. MUMPS' ordering, at its first
factorisation), so two solvers in one process may differ (e.g. in the line search).

Convergence, per field as in the paper's Appendix: converged when, for every field, the residual
norm is below ``rtol`` times its value at the first iterate or below ``atol``, or when the norm of
the Newton step is below ``stol``.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx.fem.petsc

from fibrotaxis import compat
from fibrotaxis.solve import tolerances as T
from fibrotaxis.solve.fieldsplit import LU_OPTIONS, FieldForm, Splits, field_dofs
from fibrotaxis.solve.schur import Complements

__all__ = ["NewtonOptions", "NewtonResult", "NewtonSolver", "MAX_HALVINGS"]

#: at most 2^-MAX_HALVINGS of a Newton step is taken by `NewtonSolver._limit_growth`
MAX_HALVINGS = 8

_REASONS = {v: k for k, v in vars(PETSc.SNES.ConvergedReason).items() if isinstance(v, int)}


@dataclass
class NewtonOptions:
    rtol: float = T.NEWTON_RTOL     # per-field residual, relative to the first iterate's
    atol: float = T.NEWTON_ATOL     # per-field residual, absolute
    stol: float = T.NEWTON_STOL     # Newton step norm
    max_it: int = T.NEWTON_MAX_IT
    #: 0: an LU factorisation at every Newton iteration. N > 0: GMRES on the current Jacobian,
    #: preconditioned by the last factorisation, which is rebuilt when the last linear solve
    #: took more than N GMRES iterations or failed (and at a solver's first iteration)
    reuse_lu: int = 0
    #: the line search of a second try from the same start when a solve fails (None: none)
    fallback_linesearch: str | None = "bt"
    #: a full Newton step that would raise ‖F‖ more than this many times is halved until it
    #: does not (at most `MAX_HALVINGS` times; None: full steps always)
    max_residual_growth: float | None = None
    #: the blocks of PCFIELDSPLIT, where the PETSc options ask for it: lists of field names
    #: (None: one block per field)
    fieldsplit: list | None = None
    #: blocks split further as a Schur complement: block (or a split block's group) name →
    #: its fields in two groups (`fieldsplit_options`' schur)
    fieldsplit_schur: dict = field(default_factory=dict)
    #: the blocks of `fieldsplit_schur` whose complement (one field) the caller's forms
    #: precondition, and how: "inverses" or "added" (`fieldsplit_options`' user;
    #: NewtonSolver's schur_forms)
    fieldsplit_user: dict = field(default_factory=dict)
    prefix: str = "fibrotaxis_"
    #: defaults for the PETSc options database (under `prefix`); user settings win
    petsc: dict = field(default_factory=lambda: {
        "snes_type": "newtonls", "snes_linesearch_type": "basic", **LU_OPTIONS})

    def __post_init__(self):
        if self.reuse_lu:
            # a linear solve that stops at ksp_max_it is not a Newton failure: the step it gave
            # is used and the next iteration refactorises
            self.petsc.update(ksp_type="gmres", ksp_rtol=1e-8, ksp_max_it=4 * self.reuse_lu,
                              snes_max_linear_solve_fail=10**6)


@dataclass
class NewtonResult:
    converged: bool
    iterations: int
    reason: str
    residuals: dict[str, float]        # final per-field residual norms
    initial_residuals: dict[str, float]


class NewtonSolver:
    """Solve F(u; v) = 0 for the dolfinx Function u.

    Parameters
    ----------
    F, u, bcs, J
        residual form, unknown, Dirichlet conditions, Jacobian (default: Gateaux derivative)
    fields
        name -> owned local dofs for the per-field convergence test (default: :func:`field_dofs`;
        names may be replaced, e.g. {"v": ..., "p": ...})
    form_compiler, jit
        FFCx and JIT options (e.g. {"quadrature_degree": 4})
    schur_forms
        field name → bilinear forms on the field's own (collapsed) space, its `fields` dofs
        in that space's order, approximating the field's Schur complement S: the
        preconditioner of a `NewtonOptions.fieldsplit_user` block whose second group is that
        field alone, as its kind says: "inverses", S⁻¹ ≈ the sum of the forms' inverses
        (`SumOfInverses`); "added", S ≈ the Jacobian's block of the field plus the one form's,
        a matrix the complement's own solver (BoomerAMG) takes in place of PETSc's
        A₁₁ − A₁₀ diag(A₀₀)⁻¹ A₀₁
    components
        field name → its number of components, consecutive dofs of each node (a block of one
        field has them as its block size: BoomerAMG's nodal coarsening)
    """

    def __init__(self, F, u, bcs=(), J=None, fields=None, options: NewtonOptions | None = None,
                 form_compiler=None, jit=None, schur_forms=None, components=None):
        self.u = u
        self.options = options or NewtonOptions()
        self.problem = dolfinx.fem.petsc.NonlinearProblem(
            F, u, list(bcs), J, **compat.jit_kwargs(form_compiler, jit))
        self.fields = fields if fields is not None else field_dofs(u.function_space)
        self.components = components or {}
        self.comm = u.function_space.mesh.comm
        self._x = compat.petsc_vec(u)
        self._solution = self._x.copy()  # SNES's iterate, distinct from u's own vector
        self._b = dolfinx.fem.petsc.create_vector(self.problem.L)
        self._A = dolfinx.fem.petsc.create_matrix(self.problem.a)
        self._free = self._x.duplicate()    # 0 where conditions hold, else 1
        self._free.set(1.0)
        dolfinx.fem.petsc.set_bc(self._free, list(bcs), None, 0.0)
        self.snes = self._create_snes()
        index_map = u.function_space.dofmap.index_map
        first = index_map.local_range[0] * u.function_space.dofmap.index_map_bs
        self._splits = Splits(self.fields, self.options.fieldsplit, self.options.fieldsplit_schur,
                              first, self.comm, self.components)
        #: the matrices preconditioning the complements of `NewtonOptions.fieldsplit_user`
        self.complements = Complements()
        for name, kind in self.options.fieldsplit_user.items():
            self._approximate(name, kind, schur_forms, form_compiler, jit)
        self._split()
        self._factorised = False
        #: LU factorisations so far (one per Newton iteration unless `reuse_lu`)
        self.factorisations = 0
        self.halvings = 0             # Newton steps halved by `_limit_growth`
        #: Krylov iterations so far, over every solve (1 per Newton iteration with LU)
        self.linear_iterations = 0
        self._r0: dict[str, float] = {}
        self._r: dict[str, float] = {}

    def _create_snes(self):
        """The SNES on our callbacks, set from the options database with our defaults
        (`_ours`: those the user has not set)."""
        opts = PETSc.Options()
        self._ours = {self.options.prefix + key: value for key, value in self.options.petsc.items()
                      if not opts.hasName(self.options.prefix + key)}
        snes = PETSc.SNES().create(self.comm)
        snes.setOptionsPrefix(self.options.prefix)
        snes.setFunction(self._residual, self._b)
        # with reuse_lu a second matrix holds the one last factorised
        snes.setJacobian(self._jacobian, self._A,
                         dolfinx.fem.petsc.create_matrix(self.problem.a) if self.options.reuse_lu
                         else self._A)
        snes.setConvergenceTest(self._converged)
        snes.setTolerances(max_it=self.options.max_it)
        with self._our_options():
            snes.setFromOptions()
        if self.options.max_residual_growth:
            self._trial, self._trial_F = self._x.duplicate(), self._b.duplicate()
            snes.setLineSearchPreCheck(self._limit_growth)
        return snes

    def _approximate(self, name, kind, schur_forms, form_compiler, jit):
        """The matrix preconditioning the complement of the fieldsplit block `name` (one
        field) from the caller's forms on the field's own space, as `kind` says: a shell
        carrying their matrices (`SumOfInverses`), or the field's block of the Jacobian plus
        the one form's."""
        (field_name,) = self.options.fieldsplit_schur[name][1]
        dofs = self.fields[field_name]
        forms = [FieldForm(dolfinx.fem.form(a, **compat.jit_kwargs(form_compiler, jit)), dofs,
                           self._free.array_r[dofs] == 0.0, self.comm)
                 for a in schur_forms[field_name]]
        rows = self._splits.rows(field_name)
        if kind == "inverses":
            self.complements.inverses(name, rows, forms, self._free, self.comm)
            return
        if not self._A.assembled:   # a first Jacobian: its sparsity, for the field's block
            self.problem.J(self._x, self._A)
        self.complements.added(name, rows, forms, self._A)

    def _split(self):
        self._splits.set(self.snes.getKSP().getPC(), self.complements.by_block)

    @contextmanager
    def _our_options(self):
        """Our default PETSc options in the database for the duration of the block."""
        opts = PETSc.Options()
        for name, value in self._ours.items():
            opts[name] = value
        try:
            yield
        finally:
            for name in self._ours:
                opts.delValue(name)

    # --- SNES callbacks ----------------------------------------------------------------------
    def _sync(self, x):
        """u ← x (SNES evaluates trial points of the line search in its own vectors); x's ghosts
        are refreshed too, as the Dirichlet lifting reads them."""
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        x.copy(self._x)
        self._x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)

    def _residual(self, snes, x, b):
        self._sync(x)
        self.problem.F(x, b)

    def _jacobian(self, snes, x, A, P):
        self._sync(x)
        self.problem.J(x, A)
        self.complements.assemble(self._A)
        if P is A:
            self.factorisations += 1
            return
        # the preconditioner's matrix is reassembled, hence refactorised, only when the last
        # factorisation no longer serves (PETSc keeps a factorisation of an unchanged matrix)
        ksp = snes.getKSP()
        if (not self._factorised or ksp.getConvergedReason() < 0
                or ksp.getIterationNumber() > self.options.reuse_lu):
            self.problem.J(x, P)
            self._factorised = True
            self.factorisations += 1

    def _limit_growth(self, x, y) -> bool:
        """The line search's pre-check: halve the Newton step y (x → x − y) while the residual
        at its end is not finite or exceeds `max_residual_growth` times ‖F(x)‖. A full step
        that overshoots into a stiff region (an exponential fiber energy stretched far past
        the solution) is otherwise walked back at a constant rate of ‖F‖ per iteration,
        ~e for an exponential (docs/numerics.md); ordinary steps, which may raise ‖F‖ a
        few times on their way, are left alone. Costs one residual per iteration."""
        f0 = self.snes.getFunction()[0].norm()
        for halving in range(MAX_HALVINGS + 1):
            x.copy(self._trial)
            self._trial.axpy(-1.0, y)
            self._residual(self.snes, self._trial, self._trial_F)
            f = self._trial_F.norm()
            if (np.isfinite(f) and f <= self.options.max_residual_growth * f0) \
                    or halving == MAX_HALVINGS:
                break
            y.scale(0.5)
        self.halvings += halving
        return halving > 0

    def field_norms(self, vec) -> dict[str, float]:
        local = vec.array_r
        sq = {name: float(np.dot(local[d], local[d])) for name, d in self.fields.items()}
        return {name: float(np.sqrt(self.comm.allreduce(s, op=MPI.SUM))) for name, s in sq.items()}

    def _converged(self, snes, it, norms):
        _, step_norm, fnorm = norms
        R = PETSc.SNES.ConvergedReason
        if not np.isfinite(fnorm):
            return R.DIVERGED_FNORM_NAN
        self._r = self.field_norms(snes.getFunction()[0])
        if it == 0:
            self._r0 = dict(self._r)
        o = self.options
        if all(r < o.atol or r < o.rtol * self._r0[k] for k, r in self._r.items()):
            return R.CONVERGED_FNORM_ABS if it == 0 else R.CONVERGED_FNORM_RELATIVE
        if it > 0 and step_norm < o.stol:
            return R.CONVERGED_SNORM_RELATIVE
        if it >= o.max_it:
            return R.DIVERGED_MAX_IT
        return R.ITERATING

    # --- solve ---------------------------------------------------------------------------------
    def solve(self) -> NewtonResult:
        """Newton from the current value of u; u holds the result (also when not converged).
        A failed solve is redone from the same start with `fallback_linesearch` (its
        iterations are counted with the first try's)."""
        start = self._x.copy()
        result = self._solve(start)
        fallback = self.options.fallback_linesearch
        if not result.converged and fallback and self._set_linesearch(fallback):
            try:
                retry = self._solve(start)
            finally:
                self._set_linesearch(self.options.petsc["snes_linesearch_type"])
            retry.iterations += result.iterations
            result = retry
        return result

    def _solve(self, start) -> NewtonResult:
        self._r0, self._r = {}, {}
        start.copy(self._solution)
        error = None
        with self._our_options():
            try:
                self.snes.solve(None, self._solution)
            except PETSc.Error as err:    # e.g. the LU of a singular Jacobian: a failed solve
                error = f"PETSc error {err.ierr} in the linear solve"
        self._sync(self._solution)
        self.linear_iterations += self.snes.getLinearSolveIterations()
        reason = self.snes.getConvergedReason()
        converged = error is None and reason > 0 and all(np.isfinite(list(self._r.values())))
        if not converged:   # a failed factorisation must not be the next solve's
            self.snes.getKSP().getPC().reset()
            self._split()
            self._factorised = False
        return NewtonResult(converged=converged, iterations=self.snes.getIterationNumber(),
                            reason=error or _REASONS.get(reason, str(reason)),
                            residuals=dict(self._r), initial_residuals=dict(self._r0))

    def destroy(self) -> None:
        """Free the PETSc objects now: the factorisation above all. A solver dropped without
        this keeps them (measured: 0.75 GB per rank at every remesh of Fig. 3 at 196k dofs, on
        two ranks: 10 GB per rank by 4 s of its 6; docs/studies/cost.md). The solver is
        unusable afterwards."""
        self.complements.destroy()
        P = self.snes.getJacobian()[1]
        # (not self._x: it is u's own vector, which lives on with u)
        objects = [self.snes, self._A, P, self._b, self._solution, self._free,
                   *(getattr(self, name) for name in ("_trial", "_trial_F") if hasattr(self, name))]
        for obj in {id(o): o for o in objects}.values():    # P is A without reuse_lu
            obj.destroy()

    def _set_linesearch(self, kind: str) -> bool:
        """Our line search becomes `kind` (False, nothing done: it is the user's, or already
        `kind`)."""
        name = "snes_linesearch_type"
        if self.options.prefix + name not in self._ours or self._ours[self.options.prefix + name] == kind:
            return False
        self._ours[self.options.prefix + name] = kind
        with self._our_options():
            self.snes.setFromOptions()
        return True
