"""PCFIELDSPLIT's side of the solver: the fields' owned dofs (`field_dofs`), the index sets of
the blocks (`split_index_sets`, `split_block`; set on a PC by `Splits`), the PETSc options of
each block's solver (`fieldsplit_options`; MUMPS' LU alone: `LU_OPTIONS`) and a field's form
handed over as its block (`FieldForm`)."""

from __future__ import annotations

import numpy as np
from petsc4py import PETSc

import dolfinx.fem.petsc

from fibrotaxis.solve import tolerances as T
from fibrotaxis.solve.schur import SumOfInverses

__all__ = ["LU_OPTIONS", "NODAL_AMG", "AMG_COARSENING", "fieldsplit_options", "FieldForm",
           "split_name", "split_index_sets", "split_block", "Splits", "owned", "field_dofs",
           "is_mixed"]

#: a direct solve by MUMPS' LU (PETSc options)
LU_OPTIONS = {"ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"}


#: BoomerAMG on a field of several components: coarsened by nodes (a node's components
#: together) and interpolated as a vector (docs/studies/block-preconditioning.md: on the velocity's complement
#: 17 GMRES iterations per Newton iteration against 35 with the components coarsened apart)
NODAL_AMG = {"pc_hypre_boomeramg_nodal_coarsen": 6, "pc_hypre_boomeramg_vec_interp_variant": 2}

#: BoomerAMG's coarsening, by name: hypre's default (Falgout's classical coarsening), or HMIS
#: with ext+i interpolation, at most 4 weights per row and strong threshold 0.5, hypre's advice
#: for 3D, where the classical one builds dense coarse levels (docs/studies/3d.md: Fig. 2's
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
                            inner + "pc_python_type": f"{SumOfInverses.__module__}.SumOfInverses",
                            **{f"{inner}{SumOfInverses.SHARED}{k}": v for k, v in amg.items()}})
            else:
                out.update(solver_of(inner, split_name(group), len(group)))
        return out

    for name in blocks:
        options.update(solver_of(f"fieldsplit_{name}_", name, None))
    return options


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


class Splits:
    """PCFIELDSPLIT's blocks over `fields` (name → owned local dofs; global indices from
    `first`, the rank's first): `groups` of fields (None: one block per field), a block or
    group in `schur` (name → its fields in two groups) split again as a Schur complement."""

    def __init__(self, fields: dict[str, np.ndarray], groups, schur: dict, first: int, comm,
                 components=None):
        self.fields, self.groups, self.schur = fields, groups, schur
        self.first, self.comm, self.components = first, comm, components

    def rows(self, name: str):
        """The global index set of the field `name`'s owned dofs."""
        return split_index_sets(self.fields, [[name]], self.first, self.comm,
                                self.components)[name]

    def set(self, pc, complements: dict):
        """The blocks and their inner splits on `pc`, if it is a fieldsplit (again after a
        reset of the PC, which drops them); the complement of a block in `complements`
        (name → matrix) preconditioned by its matrix."""
        if pc.getType() != PETSc.PC.Type.FIELDSPLIT:
            return
        sets = split_index_sets(self.fields, self.groups, self.first, self.comm, self.components)
        pc.setFieldSplitIS(*sets.items())
        self._nest(pc, sets, complements)

    def _nest(self, pc, sets, complements):
        """Split the blocks of `pc` (name → global index set) that are Schur complements,
        inner ones first: PETSc hands out a Schur split's sub-solvers only once set up."""
        for name in [n for n in sets if n in self.schur]:
            sub, inner = split_block(pc, sets, self.fields, name, self.schur[name], self.first,
                                     self.comm, self.components)
            self._nest(sub, inner, complements)
            if name in complements:
                # (PETSc takes the complement's matrix only once the type is Schur)
                sub.setFieldSplitType(PETSc.PC.CompositeType.SCHUR)
                sub.setFieldSplitSchurPreType(PETSc.PC.SchurPreType.USER, complements[name])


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


def is_mixed(V) -> bool:
    """A mixed space (sub-spaces of different kinds, block size 1), not a vector space."""
    return V.num_sub_spaces > 0 and V.dofmap.index_map_bs == 1
