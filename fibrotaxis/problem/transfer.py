"""A problem rebuilt on another mesh of the same scene, its state carried over: for a restart
(the same mesh: the state copied exactly) and for remeshing (another mesh: every field
interpolated at the new nodes, the droplet's mass restored)."""

from __future__ import annotations

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.analysis import observables as O
from fibrotaxis.forms.kinematics import ALEMap

from fibrotaxis.problem.boundary import hold
from fibrotaxis.problem.initial import relaxed_phase_field
from fibrotaxis.problem.problem import Problem

__all__ = ["transfer", "interpolate_across", "relax_carried_phase_field", "restore_mass"]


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
    first = np.where(found, comm.rank, comm.size).astype(np.int64)
    owner = np.empty_like(first)
    comm.Allreduce(first, owner, op=MPI.MIN)
    if np.any(owner == comm.size):
        raise ValueError(f"{int(np.sum(owner == comm.size))} nodes lie outside the source mesh")
    values = np.ascontiguousarray(values, dtype=np.float64)
    values[owner != comm.rank] = 0.0
    comm.Allreduce(MPI.IN_PLACE, values, op=MPI.SUM)
    start = sum(comm.allgather(n_owned)[:comm.rank])
    target.x.array[:n_owned * bs] = values[start:start + n_owned].ravel()
    target.x.scatter_forward()


#: where the phase field is interpolated through its profile (c in this range), and the clip
#: that keeps atanh finite
PROFILE_RANGE, PROFILE_CLIP = (0.05, 0.95), 1e-9


def _carry(new: Problem, old: Problem, source: fem.Function, target: fem.Function,
           state: bool = False) -> None:
    """A mixed-space function of `old` → `new`, field by field. In a state (not a rate) the
    phase field is carried through its profile inside the interface (`_profile_carry`)."""
    for name in old.fields.names:
        V_old, dofs_old = old.fields.collapsed(name)
        V_new, dofs_new = new.fields.collapsed(name)
        f_old, f_new = fem.Function(V_old), fem.Function(V_new)
        f_old.x.array[:] = source.x.array[dofs_old]
        interpolate_across(f_new, f_old)
        if state and name == "c":
            _profile_carry(f_new, f_old)
        target.x.array[dofs_new] = f_new.x.array


def _profile_carry(c_new: fem.Function, c_old: fem.Function) -> None:
    """Inside the interface, c ← (1 + tanh ψ)/2 with ψ = atanh(2c − 1) interpolated instead of
    c. Across the equilibrium profile c = (1 + tanh(2x/ε))/2, ψ is linear in the distance, so a
    linear interpolant reproduces the profile at the new nodes; interpolating c itself cuts the
    corners of the tanh: at h = ε/2 this halves the capillary energy a remesh adds."""
    psi_old, psi_new = fem.Function(c_old.function_space), fem.Function(c_new.function_space)
    psi_old.x.array[:] = np.arctanh(2 * np.clip(c_old.x.array, PROFILE_CLIP, 1 - PROFILE_CLIP) - 1)
    interpolate_across(psi_new, psi_old)
    inside = (c_new.x.array > PROFILE_RANGE[0]) & (c_new.x.array < PROFILE_RANGE[1])
    c_new.x.array[inside] = (1 + np.tanh(psi_new.x.array[inside])) / 2


def transfer(problem: Problem, meshdata, relaxation: float = 0.0) -> Problem:
    """The problem's scene on `meshdata`, at the problem's time and state (y_n, ẏ_n, the step
    history of the error estimate, the step size). On the same mesh everything is copied,
    the tracked quantities too, and the continuation is bitwise the same as without a transfer.
    On another mesh the fields are interpolated, the phase field relaxed on the new mesh for
    `relaxation` (dimensionless time; `relax_carried_phase_field`), its mass restored exactly
    (`restore_mass`), and the tracked quantities (J c) re-evaluated from the state, their rates
    by the chain rule."""
    new = Problem(problem.scene, meshdata, problem.dimless)
    ga, old = new.ga, problem.ga
    same = meshdata.mesh is problem.mesh
    ga.set_state(old.state(), fields=same)
    if not same:
        _carry(new, problem, old.y_n, ga.y_n, state=True)
        _carry(new, problem, old.ydot_n, ga.ydot_n)
        # c inside the solid next to the wetted surface, interpolated, is not the pinned 0: the
        # first step would change it by O(1) whatever Δt, and the error-controlled steps
        # collapsed to dt_min (Fig. 3 at ε = 20 µm, fine, first remesh)
        hold(new, ga.y_n, ga.ydot_n)
        ga.history = [(_interpolated_state(new, problem, y), h) for y, h in old.history]
        if "c" in new.fields:
            if relaxation > 0:
                relax_carried_phase_field(new, relaxation)
            restore_mass(new, O.mass(problem))
        ga.restore()
        ga.reset_tracked(rates=True)
    return new


def relax_carried_phase_field(problem: Problem, duration: float) -> None:
    """(c, μ) of the carried y_n ← relaxed by the phase field alone over `duration`
    (dimensionless) on the new mesh, in its deformed configuration, and the same change of c
    added to the history states.

    The carried profile is not the new mesh's discrete equilibrium, and its mesh-scale part
    relaxes within any step longer than its time scale: the first step changes c by an amount
    that does not shrink with Δt, and the error estimate (which sees it) stayed at ~1.1 tol
    from the step before the remesh down to a fiftieth of it (Fig. 3, ε = 40 µm, medium,
    follow), so that the controller shrank the step until it no longer saw it. Relaxed first, that
    part is gone from the first step; added to the history too, it is a constant to the
    estimate's extrapolation (its weights sum to one), not a jump."""
    ga, fields = problem.ga, problem.fields
    (Vc, c_dofs), (_, mu_dofs) = fields.collapsed("c"), fields.collapsed("mu")
    c0 = fem.Function(Vc)
    c0.x.array[:] = ga.y_n.x.array[c_dofs]
    ale = None
    if "u" in fields:   # the mesh where it is: its displacement, at rest
        Vu, u_dofs = fields.collapsed("u")
        u = fem.Function(Vu)
        u.x.array[:] = ga.y_n.x.array[u_dofs]
        ale = ALEMap.moving(u, fem.Function(Vu))
    c, mu = relaxed_phase_field(problem, c0, duration, ale)
    change = c.x.array - c0.x.array
    ga.y_n.x.array[c_dofs] = c.x.array
    ga.y_n.x.array[mu_dofs] = mu.x.array
    for y, _ in ga.history:
        y[c_dofs] += change
    ga.y_n.x.scatter_forward()


def restore_mass(problem: Problem, mass: float) -> None:
    """Give the phase field of the accepted state its mass ∫ J c dX from before an
    interpolation, and the mass a zero rate d/dt ∫ J c dX (the Cahn–Hilliard flux conserves it:
    the integrator's tracked rate of J c integrates to zero to the Newton tolerance, while the
    rate the chain rule gives from the interpolated ẏ does not, and the integrator would drift
    the mass by it: 4e-6 in 8 remeshes). Both by adding δ w to c and to ċ, w = 4 c (1 − c):
    the correction lives in the interface, where the interpolation error is, and leaves the
    pure phases (c = 0, 1) as they are."""
    ga = problem.ga
    _, dofs = problem.fields.collapsed("c")
    c = ga.y_n.x.array[dofs]
    w = np.clip(4 * c * (1 - c), 0.0, 1.0)
    for target, value, measure in ((ga.y_n, mass, O.mass), (ga.ydot_n, 0.0, O.mass_rate)):
        # each is linear in the c part of `target`: two evaluations give δ
        base = target.x.array[dofs].copy()
        m0 = measure(problem)
        target.x.array[dofs] = base + w
        m1 = measure(problem)
        target.x.array[dofs] = base + (value - m0) / (m1 - m0) * w
        target.x.scatter_forward()


def _interpolated_state(new: Problem, old: Problem, array) -> np.ndarray:
    """A history state carried like y_n (its profile, its conditions), for the error estimate's
    extrapolation to see the same kind of state."""
    source, target = fem.Function(old.fields.W), fem.Function(new.fields.W)
    source.x.array[:] = array
    _carry(new, old, source, target, state=True)
    hold(new, target)
    return target.x.array.copy()
