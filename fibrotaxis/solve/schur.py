"""The Schur complements a caller approximates (NewtonSolver's schur_forms): the python
preconditioner `SumOfInverses`, and `Complements`, the matrices that carry the approximations
to PCFIELDSPLIT, re-assembled with every Jacobian."""

from __future__ import annotations

from petsc4py import PETSc

__all__ = ["SumOfInverses", "Complements"]


class SumOfInverses:
    """A PETSc python preconditioner of a Schur complement S (the PC's operator),

        y = Σᵢ Aᵢ⁻¹ x + z (zᵀx)/(zᵀSz),

    the sum of the inverses of simpler operators, each Aᵢ⁻¹ by one BoomerAMG V-cycle (options
    under ``<prefix>inverse_<i>_``, or under ``<prefix>inverse_`` for all), and S inverted
    exactly on the constant mode z (zero on the rows Dirichlet conditions hold): a closed box
    leaves the pressure level to the solid's compliance alone, an eigenvalue of the
    preconditioned complement 1e-4 of the others (docs/studies/block-preconditioning.md). The Aᵢ and z come with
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


class Complements:
    """The matrices preconditioning the Schur complements the caller approximates, one per
    fieldsplit block (`by_block`), each on the dofs of its complement's field: a shell carrying
    the forms' matrices for `SumOfInverses` ("inverses"), or the Jacobian's block of the field
    plus the one form's ("added")."""

    def __init__(self):
        self.by_block = {}     # fieldsplit block → the matrix preconditioning its complement
        self._inverses = []    # (forms, shell) per "inverses" field
        self._added = []       # (index set, form, the field's matrix) per "added" field

    def inverses(self, block: str, rows, forms, free, comm):
        """A shell on the field's `rows` (global index set) carrying its forms' matrices, its
        constant mode the `free` vector's rows (0 where conditions hold, else 1)."""
        n = rows.getLocalSize()
        sub = free.getSubVector(rows)
        context = _Matrices(sub.copy())
        free.restoreSubVector(rows, sub)
        shell = PETSc.Mat().createPython(((n, PETSc.DECIDE), (n, PETSc.DECIDE)), context,
                                         comm=comm)
        shell.setUp()
        self._inverses.append((forms, shell))
        self.by_block[block] = shell

    def added(self, block: str, rows, forms, A):
        """The field's block of the assembled Jacobian `A` plus the one form's, refilled with
        every Jacobian (its sparsity within the Jacobian's)."""
        (a,) = forms
        matrix = A.createSubMatrix(rows, rows)
        matrix.setBlockSize(rows.getBlockSize())
        self._added.append((rows, a, matrix))
        self.by_block[block] = matrix

    def assemble(self, A):
        """Every approximation at the Jacobian `A` just assembled."""
        for rows, a, matrix in self._added:
            A.createSubMatrix(rows, rows, submat=matrix)
            block = a.assemble(diagonal=0.0)    # the Jacobian's unit diagonal where held is kept
            matrix.axpy(1.0, block, PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
            block.destroy()
        for forms, shell in self._inverses:
            matrices = shell.getPythonContext().matrices
            if not matrices:
                matrices.extend(a.assemble() for a in forms)
            else:
                for a, block in zip(forms, matrices):
                    a.assemble(block)
            shell.assemble()    # a new state: the complement's preconditioner is set up again

    def destroy(self):
        for _, shell in self._inverses:
            for matrix in shell.getPythonContext().matrices:
                matrix.destroy()
            shell.destroy()
        for rows, _, matrix in self._added:
            rows.destroy()
            matrix.destroy()
