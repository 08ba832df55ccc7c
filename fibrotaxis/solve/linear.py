"""One linear solve outside Newton, a(w, v) = L(v) by MUMPS' LU (e.g. the initial state's
μ consistent with its c)."""

from __future__ import annotations

from petsc4py import PETSc

import dolfinx.fem.petsc

from fibrotaxis import compat
from fibrotaxis.solve.fieldsplit import LU_OPTIONS

__all__ = ["solve_linear"]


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
