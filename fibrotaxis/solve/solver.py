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

__all__ = ["NewtonOptions", "NewtonResult", "NewtonSolver", "solve_linear", "owned", "field_dofs",
           "split_index_sets", "split_block", "split_name", "fieldsplit_options",
           "AMG_COARSENING", "LU_OPTIONS"]

#: a direct solve by MUMPS' LU (PETSc options)
LU_OPTIONS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}


#: BoomerAMG on a field of several components: coarsened by nodes (a node's components
#: together) and interpolated as a vector (docs/results.md: on the velocity's complement
#: 17 GMRES iterations per Newton iteration against 35 with the components coarsened apart)
NODAL_AMG = {"pc_hypre_boomeramg_nodal_coarsen": 6, "pc_hypre_boomeramg_vec_interp_variant": 2}

#: BoomerAMG's coarsening, by name: hypre's default (Falgout's classical coarsening), or HMIS
#: with ext+i interpolation, at most 4 weights per row and strong threshold 0.5, hypre's advice
#: for 3D, where the classical one builds dense coarse levels (docs/results.md: Fig. 2's
#: coarsest half domain, the same GMRES iterations, the linear solves 2.0x faster, 13 % less
#: memory; in 2D no gain, so the scenes' "auto" is HMIS in 3D only)
AMG_COARSENING = {
    "falgout": {},
    "hmis": {"pc_hypre_boomeramg_coarsen_type": "HMIS", "pc_hypre_boomeramg_interp_type": "ext+i",
             "pc_hypre_boomeramg_P_max": 4, "pc_hypre_boomeramg_strong_threshold": 0.5}}


def fieldsplit_options(blocks: list[str], kind: str = "multiplicative", schur=None,
                       user=None, vectors=(), rtol: float = T.LINEAR_RTOL,
                       amg: dict | None = None) -> dict:
    """GMRES to `rtol` preconditioned by PCFIELDSPLIT over `blocks` (their names), combined
    as `kind`, each block solved by MUMPS' LU: exact block solves, so that the GMRES
    iterations measure the coupling between the blocks alone; or, for the blocks in `schur`
    (block or group name → its fields in two groups), as the Schur complement of the second
    group in the first (lower factorisation: the first group solved once per application,
    not twice as in the full one; measured, 1.5× fewer seconds for 1.5× more iterations),
    each group split again if it is in `schur`, else solved by one
    BoomerAMG V-cycle (one field) or LU (several). The complement is preconditioned by
    A₁₁ − A₁₀ diag(A₀₀)⁻¹ A₀₁, or, for the blocks in `user` (name → "inverses" or "added"),
    by the caller's approximation: `SumOfInverses`, or its matrix in place of PETSc's. The
    BoomerAMG of a field in `vectors` (several components) is nodal (`NODAL_AMG`); every
    BoomerAMG gets the options `amg` (e.g. one of `AMG_COARSENING`)."""
    options = {"ksp_type": "gmres", "ksp_gmres_restart": 200, "ksp_rtol": rtol,
               "ksp_max_it": 400, "pc_type": "fieldsplit", "pc_fieldsplit_type": kind}
    schur, user, amg = schur or {}, user or {}, amg or {}

    def solver_of(prefix, name, fields):
        if name not in schur:
            if fields == 1:
                nodal = NODAL_AMG if name in vectors else {}
                return {prefix + k: v for k, v in
                        {"ksp_type": "preonly", "pc_type": "hypre", **nodal, **amg}.items()}
            return {prefix + k: v for k, v in LU_OPTIONS.items()}
        out = {prefix + "ksp_type": "preonly", prefix + "pc_type": "fieldsplit",
               prefix + "pc_fieldsplit_type": "schur",
               prefix + "pc_fieldsplit_schur_fact_type": "lower"}
        if name not in user:
            out[prefix + "pc_fieldsplit_schur_precondition"] = "selfp"
        for i, group in enumerate(schur[name]):
            inner = f"{prefix}fieldsplit_{split_name(group)}_"
            if i == 1 and user.get(name) == "inverses":
                out.update({inner + "ksp_type": "preonly", inner + "pc_type": "python",
                            inner + "pc_python_type": f"{__name__}.SumOfInverses",
                            **{f"{inner}{SumOfInverses.SHARED}{k}": v for k, v in amg.items()}})
            else:
                out.update(solver_of(inner, split_name(group), len(group)))
        return out

    for name in blocks:
        options.update(solver_of(f"fieldsplit_{name}_", name, None))
    return options


class SumOfInverses:
    """A PETSc python preconditioner of a Schur complement S (the PC's operator),

        y = Σᵢ Aᵢ⁻¹ x + z (zᵀx)/(zᵀSz),

    the sum of the inverses of simpler operators, each Aᵢ⁻¹ by one BoomerAMG V-cycle (options
    under ``<prefix>inverse_<i>_``, or under ``<prefix>inverse_`` for all), and S inverted
    exactly on the constant mode z (zero on the rows Dirichlet conditions hold): a closed box
    leaves the pressure level to the solid's compliance alone, an eigenvalue of the
    preconditioned complement 1e-4 of the others (docs/results.md). The Aᵢ and z come with
    the preconditioning matrix (a `_Matrices` shell, re-assembled with each Jacobian: then zᵀSz
    is recomputed, one solve of S's A₀₀)."""

    SHARED = "inverse_"

    def setUp(self, pc):
        S, shell = pc.getOperators()
        context = shell.getPythonContext()
        if not hasattr(self, "ksps"):
            self.ksps = []
            shared = f"{pc.getOptionsPrefix()}{self.SHARED}"
            opts = PETSc.Options()
            common = {key[len(shared):]: value for key, value in opts.getAll().items()
                      if key.startswith(shared) and not key[len(shared):][:1].isdigit()}
            for i, A in enumerate(context.matrices):
                # the shared options as this inverse's own while it reads them (its own win)
                added = [f"{shared}{i}_{key}" for key in common
                         if not opts.hasName(f"{shared}{i}_{key}")]
                for name in added:
                    opts[name] = common[name[len(f"{shared}{i}_"):]]
                ksp = PETSc.KSP().create(A.getComm())
                ksp.setOptionsPrefix(f"{shared}{i}_")
                ksp.setOperators(A)
                ksp.setType("preonly")
                ksp.getPC().setType("hypre")
                ksp.setFromOptions()
                for name in added:
                    opts.delValue(name)
                self.ksps.append(ksp)
            self._w = context.mode.duplicate()
        self._z = context.mode
        S.mult(self._z, self._w)
        self._zSz = self._z.dot(self._w)

    def apply(self, pc, x, y):
        y.set(0.0)
        for ksp in self.ksps:
            ksp.solve(x, self._w)
            y.axpy(1.0, self._w)
        y.axpy(self._z.dot(x) / self._zSz, self._z)


class _Matrices:
    """The python context of a shell matrix that only carries a complement's approximation
    (for SumOfInverses): its `matrices` and its constant `mode`."""

    def __init__(self, mode):
        self.matrices, self.mode = [], mode


class FieldForm:
    """A bilinear form `a` on one field's own (collapsed) space, assembled there and handed
    over as the field's block of a matrix of the whole space: in the order of the field's
    index set (its dofs sorted in the whole space's numbering), the rows and columns where
    conditions hold zeroed, `diagonal` on theirs. `dofs`: the whole space's owned local dofs
    of the field in the order of its own space's; `held`: the mask of those held."""

    def __init__(self, a, dofs: np.ndarray, held: np.ndarray, comm):
        V = a.function_spaces[0]
        bs = V.dofmap.index_map_bs
        if V.dofmap.index_map.size_local * bs != len(dofs):
            raise ValueError(f"a form on a space of {V.dofmap.index_map.size_local * bs} owned "
                             f"dofs given for a field of {len(dofs)}")
        first = V.dofmap.index_map.local_range[0] * bs
        self._order = PETSc.IS().createGeneral((np.argsort(dofs) + first).astype(PETSc.IntType),
                                               comm=comm)
        self._held = (np.flatnonzero(held) + first).astype(PETSc.IntType)
        self._a, self._A = a, dolfinx.fem.petsc.create_matrix(a)

    def assemble(self, block=None, diagonal: float = 1.0):
        """The field's block, copied into `block` if given."""
        self._A.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self._A, self._a)
        self._A.assemble()
        self._A.zeroRowsColumns(self._held, diag=diagonal)   # keeps the sparsity
        # a new block each time: PETSc 3.18 refills a block of unsorted index sets (submat=)
        # wrongly in parallel (a new nonzero in a copy of its sparsity)
        new = self._A.createSubMatrix(self._order, self._order)
        if block is None:
            return new
        new.copy(block, PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        new.destroy()
        return block


def split_name(group) -> str:
    """A fieldsplit block's name: its fields' names joined by "_" (e.g. "v_p")."""
    return "_".join(group)


def split_index_sets(fields: dict[str, np.ndarray], groups, first: int, comm,
                     components=None) -> dict:
    """PCFIELDSPLIT's blocks: block name → the global indices (owned local dofs + `first`, the
    rank's first global index) of its fields' dofs; `groups` lists the fields of each block
    (None: one block per field). A block of one field of several `components` (name →
    number; its nodes' components consecutive dofs) has them as its block size, which
    BoomerAMG's nodal coarsening reads."""
    groups = [[name] for name in fields] if groups is None else groups
    out = {}
    for g in groups:
        dofs = np.sort(np.concatenate([fields[n] for n in g])).astype(PETSc.IntType)
        out[split_name(g)] = index_set = PETSc.IS().createGeneral(dofs + first, comm=comm)
        bs = (components or {}).get(g[0], 1) if len(g) == 1 else 1
        if bs > 1:
            nodes = dofs.reshape(-1, bs)
            if not (nodes == nodes[:, :1] + np.arange(bs)).all():
                raise ValueError(f"the {bs} components of field {g[0]!r} are not consecutive dofs")
            index_set.setBlockSize(bs)
    return out


def split_block(pc, sets: dict, fields: dict[str, np.ndarray], name: str, groups, first: int,
                comm, components=None):
    """Split the PCFIELDSPLIT block `name` into `groups` of its fields, one inner block each:
    their index sets in the block's own numbering (its rows on this rank follow those of the
    lower ranks, in the order of the outer index set). Returns the block's PC and the groups'
    global index sets."""
    sub = pc.getFieldSplitSubKSP()[list(sets).index(name)].getPC()
    rows = sets[name].getIndices()
    offset = comm.exscan(len(rows)) or 0
    own = split_index_sets(fields, groups, first, comm, components)
    sub.setType(PETSc.PC.Type.FIELDSPLIT)
    inner = []
    for g, s in own.items():
        index_set = PETSc.IS().createGeneral(
            (np.searchsorted(rows, s.getIndices()) + offset).astype(PETSc.IntType), comm=comm)
        index_set.setBlockSize(s.getBlockSize())
        inner.append((g, index_set))
    sub.setFieldSplitIS(*inner)
    return sub, own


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


def owned(V, dofs) -> np.ndarray:
    """The local dof indices `dofs` of space V that this rank owns (ghosts dropped)."""
    dofs = np.asarray(dofs, dtype=np.int32)
    return dofs[dofs < V.dofmap.index_map.size_local * V.dofmap.index_map_bs]


def field_dofs(V) -> dict[str, np.ndarray]:
    """Owned local dof indices of each sub-space ("0", "1", ...) of a mixed space, or of the
    whole space ("y") when it is not mixed."""
    if not is_mixed(V):
        return {"y": np.arange(V.dofmap.index_map.size_local * V.dofmap.index_map_bs,
                               dtype=np.int32)}
    return {str(i): owned(V, V.sub(i).collapse()[1]) for i in range(V.num_sub_spaces)}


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
        self._approximations = []   # (forms, shell) per "inverses" field
        self._added = []            # (index set, form, the field's matrix) per "added" field
        self._free = self._x.duplicate()    # 0 where conditions hold, else 1
        self._free.set(1.0)
        dolfinx.fem.petsc.set_bc(self._free, list(bcs), None, 0.0)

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
        self.snes = snes
        index_map = u.function_space.dofmap.index_map
        self._first = index_map.local_range[0] * u.function_space.dofmap.index_map_bs
        self._complements = {}   # fieldsplit block → the matrix preconditioning its complement
        for name, kind in self.options.fieldsplit_user.items():
            (field_name,) = self.options.fieldsplit_schur[name][1]
            dofs = self.fields[field_name]
            forms = [FieldForm(dolfinx.fem.form(a, **compat.jit_kwargs(form_compiler, jit)), dofs,
                               self._free.array_r[dofs] == 0.0, self.comm)
                     for a in schur_forms[field_name]]
            self._complements[name] = (self._inverses if kind == "inverses" else self._added_to)(
                field_name, forms)
        self._split()
        self._factorised = False
        #: LU factorisations so far (one per Newton iteration unless `reuse_lu`)
        self.factorisations = 0
        self.halvings = 0             # Newton steps halved by `_limit_growth`
        #: Krylov iterations so far, over every solve (1 per Newton iteration with LU)
        self.linear_iterations = 0
        self._r0: dict[str, float] = {}
        self._r: dict[str, float] = {}

    def _split(self):
        """PCFIELDSPLIT's blocks and their inner splits, if the PC is a fieldsplit (again after
        a reset of the PC, which drops them)."""
        pc = self.snes.getKSP().getPC()
        if pc.getType() != PETSc.PC.Type.FIELDSPLIT:
            return
        sets = split_index_sets(self.fields, self.options.fieldsplit, self._first, self.comm,
                                self.components)
        pc.setFieldSplitIS(*sets.items())
        self._nest(pc, sets)

    def _nest(self, pc, sets):
        """Split the blocks of `pc` (name → global index set) that are Schur complements,
        inner ones first: PETSc hands out a Schur split's sub-solvers only once set up."""
        for name in [n for n in sets if n in self.options.fieldsplit_schur]:
            groups = self.options.fieldsplit_schur[name]
            sub, inner = split_block(pc, sets, self.fields, name, groups, self._first,
                                     self.comm, self.components)
            self._nest(sub, inner)
            if name in self._complements:
                # (PETSc takes the complement's matrix only once the type is Schur)
                sub.setFieldSplitType(PETSc.PC.CompositeType.SCHUR)
                sub.setFieldSplitSchurPreType(PETSc.PC.SchurPreType.USER, self._complements[name])

    def _rows(self, name):
        """The global index set of the field `name`'s owned dofs."""
        return split_index_sets(self.fields, [[name]], self._first, self.comm,
                                self.components)[name]

    def _inverses(self, name, forms):
        """A shell matrix on the field `name`'s dofs carrying its Schur approximation's
        matrices (`SumOfInverses`), reassembled with every Jacobian."""
        rows = self._rows(name)
        n = len(self.fields[name])
        sub = self._free.getSubVector(rows)
        context = _Matrices(sub.copy())
        self._free.restoreSubVector(rows, sub)
        shell = PETSc.Mat().createPython(((n, PETSc.DECIDE), (n, PETSc.DECIDE)), context,
                                         comm=self.comm)
        shell.setUp()
        self._approximations.append((forms, shell))
        return shell

    def _added_to(self, name, forms):
        """The field `name`'s block of the Jacobian plus the one form's, refilled with every
        Jacobian (its sparsity within the Jacobian's)."""
        rows = self._rows(name)
        (a,) = forms
        if not self._A.assembled:   # a first Jacobian: its sparsity, for the field's block
            self.problem.J(self._x, self._A)
        matrix = self._A.createSubMatrix(rows, rows)
        matrix.setBlockSize(rows.getBlockSize())
        self._added.append((rows, a, matrix))
        return matrix

    def _assemble_approximations(self):
        for rows, a, matrix in self._added:
            self._A.createSubMatrix(rows, rows, submat=matrix)
            block = a.assemble(diagonal=0.0)    # the Jacobian's unit diagonal where held is kept
            matrix.axpy(1.0, block, PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
            block.destroy()
        for forms, shell in self._approximations:
            matrices = shell.getPythonContext().matrices
            if not matrices:
                matrices.extend(a.assemble() for a in forms)
            else:
                for a, block in zip(forms, matrices):
                    a.assemble(block)
            shell.assemble()    # a new state: the complement's preconditioner is set up again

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
        self._assemble_approximations()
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
        two ranks: 10 GB per rank by 4 s of its 6; docs/results.md, "Memory"). The solver is
        unusable afterwards."""
        for _, shell in self._approximations:
            for matrix in shell.getPythonContext().matrices:
                matrix.destroy()
            shell.destroy()
        for rows, _, matrix in self._added:
            rows.destroy()
            matrix.destroy()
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


def solve_linear(a, L, u, bcs=(), form_compiler=None) -> None:
    """u ← the solution of a(w, v) = L(v) with the Dirichlet conditions `bcs`, by MUMPS' LU.
    The solver is set on the KSP itself, not through PETSc's options database: dolfinx's
    LinearProblem leaves three options there per problem, and a run that remeshes some 170
    times (one such solve per remesh) would fill the database (512 entries) and stop."""
    kwargs = compat.jit_kwargs(form_compiler)
    a, L, bcs = dolfinx.fem.form(a, **kwargs), dolfinx.fem.form(L, **kwargs), list(bcs)
    A = dolfinx.fem.petsc.assemble_matrix(a, bcs=bcs)
    A.assemble()
    b = dolfinx.fem.petsc.assemble_vector(L)
    dolfinx.fem.petsc.apply_lifting(b, [a], bcs=[bcs])
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    dolfinx.fem.petsc.set_bc(b, bcs)
    ksp = PETSc.KSP().create(u.function_space.mesh.comm)
    ksp.setOperators(A)
    ksp.setType(LU_OPTIONS["ksp_type"])
    pc = ksp.getPC()
    pc.setType(LU_OPTIONS["pc_type"])
    pc.setFactorSolverType(LU_OPTIONS["pc_factor_mat_solver_type"])
    x = compat.petsc_vec(u)
    try:
        ksp.solve(b, x)
        if ksp.getConvergedReason() < 0:
            raise RuntimeError(f"the linear solve failed (KSP reason {ksp.getConvergedReason()})")
    finally:
        for obj in (ksp, A, b):
            obj.destroy()
    u.x.scatter_forward()


def is_mixed(V) -> bool:
    """A mixed space (sub-spaces of different kinds, block size 1), not a vector space."""
    return V.num_sub_spaces > 0 and V.dofmap.index_map_bs == 1
