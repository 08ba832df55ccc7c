"""Guards on an attempted step: what Newton's convergence does not rule out. A state can meet
the residual tolerance and still be outside the model: a cell turned inside out (det F ≤ 0 in
the solid, or in the fluid's ALE mesh), a phase field far outside [0, 1]. `stepping.march`
treats an attempt a guard rejects like a failed solve (a smaller step is tried) and names the
guard when it stops. Non-finite states are the march's own check.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.meshes import tags as T

#: a state with det F below this is treated as collapsed: W_vol's ln J is beyond any physical
#: meaning and the next Newton step may cross J = 0
J_MIN = 1e-3

__all__ = ["StateGuard", "C_RANGE", "J_MIN"]

#: the phase field's admissible range: the Cahn–Hilliard profile overshoots [0, 1] by a few
#: per cent at most (measured: < 2 % in every coupled run of docs/studies/stability.md); beyond this the
#: discrete interface is broken (an under-resolved or exploding state)
C_RANGE = (-0.25, 1.25)


class StateGuard:
    """`guard()` → None, or why the attempted state y_{n+1} of `problem` is not admissible.
    `last`: what the last call measured (the range of c, the smallest det F)."""

    def __init__(self, problem):
        self.problem = problem
        self.last = {}
        self.comm = problem.mesh.comm
        self.c = problem.fields.owned_dofs()["c"] if "c" in problem.fields else None
        self.u = None
        if "u" in problem.fields:
            Vu, dofs = problem.fields.collapsed("u")
            self.u = fem.Function(Vu)
            self.u_dofs = dofs
            mesh = problem.mesh
            degree = mesh.topology.dim * (compat.element_degree(Vu) - 1)
            self.J = fem.Function(compat.function_space(mesh, "DG", degree))
            self.J_expr = compat.expression(ufl.det(deformation_gradient(self.u)),
                                            self.J.function_space)
            n_cells = mesh.topology.index_map(mesh.topology.dim).size_local
            # DG dofs are numbered cell by cell
            self.cell_of = np.repeat(np.arange(n_cells),
                                     self.J.function_space.dofmap.dof_layout.num_dofs)
            self.n_J = len(self.cell_of)
            ct = problem.meshdata.cell_tags
            self.tag = np.zeros(n_cells + mesh.topology.index_map(mesh.topology.dim).num_ghosts,
                                dtype=np.int32)
            self.tag[ct.indices] = ct.values
            # a solid alone (no fluid) has no mesh in the fluid cells: the solid's are checked
            alone = not problem.scene.uses("navier_stokes")
            self.checked = (self.tag[self.cell_of] != T.FLUID) | (not alone)

    def __call__(self) -> str | None:
        y = self.problem.ga.y.x.array
        if self.c is not None:
            values = y[self.c]
            lo = self.comm.allreduce(values.min(initial=np.inf), op=MPI.MIN)
            hi = self.comm.allreduce(values.max(initial=-np.inf), op=MPI.MAX)
            self.last.update(c_min=float(lo), c_max=float(hi))
            if hi < 0.5:
                return f"the droplet dissolved: c < 1/2 everywhere (at most {hi:.3g})"
            if lo < C_RANGE[0] or hi > C_RANGE[1]:
                return (f"the phase field left [{C_RANGE[0]:g}, {C_RANGE[1]:g}]: c from "
                        f"{lo:.3g} to {hi:.3g}")
        if self.u is not None:
            return self._det_F(y)
        return None

    def _det_F(self, y) -> str | None:
        self.u.x.array[:] = y[self.u_dofs]
        self.J.interpolate(self.J_expr)
        J = np.where(self.checked, self.J.x.array[: self.n_J], np.inf)
        k = int(np.argmin(J)) if len(J) else -1
        local = (J[k], self.comm.rank, k) if k >= 0 else (np.inf, self.comm.rank, -1)
        worst, rank, k = min(self.comm.allgather(local))
        self.last["min_det_F"] = float(worst)
        if worst > J_MIN:
            return None
        where = None
        if rank == self.comm.rank:
            cell = self.cell_of[k]
            x = compat.entity_coordinates(self.problem.mesh, self.problem.mesh.topology.dim,
                                          np.array([cell], dtype=np.int32))[0].mean(axis=0)
            where = (T.CELL_NAMES.get(int(self.tag[cell]), "untagged"),
                     x[:2] * self.problem.dimless.length * 1e6)
        kind, x = self.comm.bcast(where, root=rank)
        hint = ""
        if kind == "fluid" and not self.problem.scene["numerics"]["mesh_jacobian_stiffening"]:
            # measured: the isotropic layer's ridge turned a fluid cell over at 4 ms without
            # it and ran through 0.1 s with it (docs/studies/stability.md#the-isotropic-layers-stall-at-5-ms)
            hint = ("; numerics.mesh_jacobian_stiffening = 1 stiffens the compressed fluid "
                    "cells of the mesh extension")
        return (f"a {kind} cell turned over: det F = {worst:.3g} <= {J_MIN:g} at "
                f"({x[0]:.1f}, {x[1]:.1f}) um (reference position){hint}")
