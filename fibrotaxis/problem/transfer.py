"""A problem rebuilt on another mesh of the same scene, its state carried over: for a restart
(the same mesh: the state copied exactly) and for remeshing (another mesh: every field
interpolated at the new nodes)."""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import compat

from .problem import Problem

__all__ = ["transfer", "interpolate_across"]


def interpolate_across(target: fem.Function, source: fem.Function) -> None:
    """target ← source's values at target's nodes, the two on different meshes of the same
    domain (Lagrange spaces; in parallel a node may lie in another rank's cells). A node outside
    the source mesh (by more than round-off) is an error."""
    V = target.function_space
    comm = V.mesh.comm
    bs = V.dofmap.index_map_bs
    n_owned = V.dofmap.index_map.size_local
    mine = V.tabulate_dof_coordinates()[:n_owned]
    points = np.vstack(comm.allgather(mine))           # every rank's nodes, evaluated by all
    values, found = compat.eval_at_points(source, points)
    # one rank's value per node: the lowest rank that has it in its cells
    first = np.where(found, comm.rank, comm.size)
    owner = comm.allreduce(first, op=MPI.MIN)
    if np.any(owner == comm.size):
        raise ValueError(f"{int(np.sum(owner == comm.size))} nodes lie outside the source mesh")
    values[owner != comm.rank] = 0.0
    values = comm.allreduce(values, op=MPI.SUM)
    start = sum(comm.allgather(n_owned)[:comm.rank])
    target.x.array[:n_owned * bs] = values[start:start + n_owned].ravel()
    target.x.scatter_forward()


def _carry(new: Problem, old: Problem, source: fem.Function, target: fem.Function) -> None:
    """A mixed-space function of `old` → `new`, field by field."""
    for name in old.fields.names:
        V_old, dofs_old = old.fields.collapsed(name)
        V_new, dofs_new = new.fields.collapsed(name)
        f_old, f_new = fem.Function(V_old), fem.Function(V_new)
        f_old.x.array[:] = source.x.array[dofs_old]
        interpolate_across(f_new, f_old)
        target.x.array[dofs_new] = f_new.x.array


def transfer(problem: Problem, meshdata) -> Problem:
    """The problem's scene on `meshdata`, at the problem's time and state (y_n, ẏ_n, the step
    history of the error estimate, the step size). On the same mesh everything is copied,
    the tracked quantities too, and the continuation is bitwise the same as without a transfer.
    On another mesh the fields are interpolated, and the tracked quantities (J c) are
    re-evaluated from the interpolated state, their rates by the chain rule."""
    new = Problem(problem.scene, meshdata, problem.dimless)
    ga, old = new.ga, problem.ga
    ga.t, ga.rho_inf = old.t, old.rho_inf
    for name in ("dt", "alpha_m", "alpha_f", "gamma"):
        getattr(ga, name).value = getattr(old, name).value
    if meshdata.mesh is problem.mesh:
        ga.y_n.x.array[:], ga.ydot_n.x.array[:] = old.y_n.x.array, old.ydot_n.x.array
        ga.history = [(y.copy(), h) for y, h in old.history]
        for mine, theirs in zip(ga.tracked, old.tracked):
            for a, b in zip(mine[1:], theirs[1:]):
                a.x.array[:] = b.x.array
    else:
        _carry(new, problem, old.y_n, ga.y_n)
        _carry(new, problem, old.ydot_n, ga.ydot_n)
        ga.history = [(_interpolated_state(new, problem, y), h) for y, h in old.history]
    ga.restore()
    if meshdata.mesh is not problem.mesh:
        ga.reset_tracked(rates=True)
    return new


def _interpolated_state(new: Problem, old: Problem, array) -> np.ndarray:
    source, target = fem.Function(old.fields.W), fem.Function(new.fields.W)
    source.x.array[:] = array
    _carry(new, old, source, target)
    return target.x.array.copy()
