"""The initial state: at rest (v = 0, u = 0, zero rates); c the equilibrium profile around the
droplet (a cap on the undeformed surface, or a free circle) or the tube's flat interface; μ
consistent with c; p found by the first solve."""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from fibrotaxis import compat
from fibrotaxis.blocks import wetting
from fibrotaxis.forms import phasefield
from fibrotaxis.forms.kinematics import ALEMap
from fibrotaxis.meshes import tags as T
from fibrotaxis.solver import LU_OPTIONS

from . import boundary

__all__ = ["interface_profile", "set_initial_state"]


def interface_profile(signed_distance, Cn):
    """The equilibrium profile c = (1 + tanh(2 ξ / Cn)) / 2, ξ the signed distance (liquid > 0)."""
    return 0.5 * (1.0 + np.tanh(2.0 * signed_distance / Cn))


def signed_distance(problem, x):
    """Signed distance to the initial liquid region (positive in the liquid), lengths in R."""
    if problem.scene["geometry"]["kind"] == "tube":
        return x[0] - problem.dimless.geometry.interface_x0
    (cap,) = problem.meshdata.spec.caps
    r = np.sqrt(sum((x[i] - cap.centre[i]) ** 2 for i in range(len(cap.centre))))
    return cap.radius - r


def set_initial_state(problem, distance=None) -> None:
    """y_n, ẏ_n of the integrator ← the initial state, c the profile of the scene's droplet or
    interface (or of the signed `distance`, a function of x, when given). Its Dirichlet
    conditions hold from the start (c = 0 in the solid, not the interpolated profile), so the
    first step's change is O(Δt) everywhere."""
    ga, fields = problem.ga, problem.fields
    ga.y_n.x.array[:] = 0.0
    ga.ydot_n.x.array[:] = 0.0
    if "c" in fields:
        Vc, dofs = fields.collapsed("c")
        c0 = fem.Function(Vc)
        distance = distance or (lambda x: signed_distance(problem, x))
        c0.interpolate(lambda x: interface_profile(distance(x), problem.dimless.Cn))
        ga.y_n.x.array[dofs] = c0.x.array
        ga.y_n.x.array[fields.collapsed("mu")[1]] = chemical_potential_of(problem, c0).x.array
    boundary.hold(problem, ga.y_n)
    ga.restore()
    ga.reset_tracked()


def chemical_potential_of(problem, c0) -> fem.Function:
    """μ consistent with c0 on the fluid: the L2 solution of the μ equation, static wall term
    included, mesh at rest. The first Newton solve then starts from a balanced state instead of
    μ = 0, and takes a few iterations, not tens."""
    Vm, _ = problem.fields.collapsed("mu")
    mu, s = ufl.TrialFunction(Vm), ufl.TestFunction(Vm)
    scene = problem.scene
    ale = ALEMap.fixed(problem.mesh, scene["geometry"]["kind"] == "tube")
    ctx = problem.state_context()
    F = phasefield.chemical_potential(c0, mu, s, ale, problem.k.phase.Cn, ctx.dx_fluid)
    if scene.uses("wetting"):
        F += wetting.wall_term(ctx, c0, s, ale, scene["wetting"]["form"])
    bcs = []
    if scene.uses("solid"):
        # μ = 0 inside the solid, off its surface, as the residual holds it (boundary.py): the
        # surface's μ then solves the residual's own equation there (a term ∫_solid μ s
        # instead pulled it towards 0, leaving 1e-2 in the residual's μ rows)
        interface = T.FLAG if scene["geometry"]["kind"] == "turek_hron" else T.SURFACE
        dofs, _ = boundary.inside_dofs(problem, "mu", T.SOLID, interface)
        bcs.append(fem.dirichletbc(fem.Function(Vm), dofs[1]))
        # zero, but it puts the solid's rows in the matrix, where the condition sets its 1
        F += fem.Constant(problem.mesh, 0.0) * mu * s * problem.dx(T.SOLID)
    solve = fem.petsc.LinearProblem(ufl.lhs(F), ufl.rhs(F), bcs=bcs,
                                    petsc_options=dict(LU_OPTIONS),
                                    **compat.jit_kwargs(problem.form_options))
    return solve.solve()
