"""A check the serial and the parallel tests share: the blocks' Schur approximations written
on their field's own space are their blocks of the mixed space."""

import ufl
import dolfinx.fem.petsc
from petsc4py import PETSc

from fibrotaxis import blocks, compat, problem as P
from fibrotaxis.problem.spaces import Named
from fibrotaxis.solve import FieldForm, split_index_sets


def assert_field_forms_are_their_blocks(problem):
    """The blocks write their complements' forms on their field's own (collapsed) space, and
    FieldForm hands the matrix over in the order of the field's block of the mixed space,
    zero on the rows and columns of the conditions but `diagonal` on theirs: the same matrix
    (to round-off) as the form written on the mixed space, assembled there with the
    conditions, its block taken (the velocity's stiffness, the pressure's two forms; Fig. 3
    initial state, on the problem's ranks)."""
    P.set_initial_state(problem)
    ctx = problem.context(*problem.ga.stage())
    fields, comm = problem.fields, problem.mesh.comm
    mixed = fields.tests(), Named(fields.names, ufl.TrialFunctions(fields.W))
    owned = fields.owned_dofs()
    first = fields.W.dofmap.index_map.local_range[0] * fields.W.dofmap.index_map_bs
    free = compat.petsc_vec(problem.y).duplicate()
    free.set(1.0)
    dolfinx.fem.petsc.set_bc(free, problem.bcs, None, 0.0)
    for block, name, diagonal in (("solid", "v", 0.0), ("navier_stokes", "p", 1.0)):
        held = free.array_r[owned[name]] == 0.0
        assert comm.allreduce(int(held.sum())) > 0 and comm.allreduce(int((~held).sum())) > 0
        rows = split_index_sets(owned, [[name]], first, comm)[name]
        own = blocks.BLOCKS[block].schur(ctx, *fields.own_arguments())[name].forms
        whole = blocks.BLOCKS[block].schur(ctx, *mixed)[name].forms
        for a, b in zip(own, whole, strict=True):
            mine = FieldForm(dolfinx.fem.form(a), owned[name], held, comm).assemble(
                diagonal=diagonal)
            b = dolfinx.fem.form(b)
            B = dolfinx.fem.petsc.create_matrix(b)
            dolfinx.fem.petsc.assemble_matrix(B, b, bcs=problem.bcs, diagonal=diagonal)
            B.assemble()
            theirs = B.createSubMatrix(rows, rows)
            theirs.axpy(-1.0, mine, PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
            assert theirs.norm() <= 1e-12 * mine.norm()
