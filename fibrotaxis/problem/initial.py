"""The initial state: at rest (v = 0, u = 0, zero rates); c the equilibrium profile around the
droplet (a cap on the undeformed surface, or a free circle) or the tube's flat interface; μ
consistent with c; p found by the first solve."""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem

from fibrotaxis.blocks import wetting
from fibrotaxis.forms import phasefield
from fibrotaxis.forms.kinematics import ALEMap
from fibrotaxis.meshes import tags as T
from fibrotaxis.solve import NewtonOptions, NewtonSolver, owned, solve_linear

from fibrotaxis.problem import boundary
from fibrotaxis.problem.spaces import Fields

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
    interface (or of the signed `distance`, a function of x, when given), relaxed by the phase
    field alone when `numerics.initial_relaxation` asks for it. Its Dirichlet conditions hold
    from the start (c = 0 in the solid, not the interpolated profile), so the first step's
    change is O(Δt) everywhere."""
    ga, fields = problem.ga, problem.fields
    ga.y_n.x.array[:] = 0.0
    ga.ydot_n.x.array[:] = 0.0
    if "c" in fields:
        Vc, dofs = fields.collapsed("c")
        c0 = fem.Function(Vc)
        distance = distance or (lambda x: signed_distance(problem, x))
        c0.interpolate(lambda x: interface_profile(distance(x), problem.dimless.Cn))
        relaxation = problem.scene["numerics"]["initial_relaxation"] / problem.dimless.time
        c, mu = (relaxed_phase_field(problem, c0, relaxation) if relaxation > 0
                 else (c0, chemical_potential_of(problem, c0)))
        ga.y_n.x.array[dofs] = c.x.array
        ga.y_n.x.array[fields.collapsed("mu")[1]] = mu.x.array
    boundary.hold(problem, ga.y_n)
    ga.restore()
    ga.reset_tracked()


def _mu_equation(problem, c, mu, s, ale=None):
    """The residual's μ equation in the configuration `ale` (default: the mesh at rest):
    ∫ μ s − (3/2) Cn ∇c·∇s − (24/Cn) c(1 − c)(1 − 2c) s dx on the fluid, with the scene's
    wall term."""
    scene = problem.scene
    ctx = problem.state_context()
    ale = ale or _at_rest(problem)
    F = phasefield.chemical_potential(c, mu, s, ale, problem.k.phase.Cn, ctx.dx_fluid)
    if scene.uses("wetting"):
        F += wetting.wall_term(ctx, c, s, ale, scene["wetting"]["form"])
    return F


def _at_rest(problem) -> ALEMap:
    return ALEMap.fixed(problem.mesh, problem.scene["geometry"]["kind"] == "tube")


def _solid_rows(problem, products):
    """Σ 0·(trial × test) over the solid: zero, but it puts the solid's rows of the fields
    held there in the matrix, where their Dirichlet conditions set the diagonal."""
    return fem.Constant(problem.mesh, 0.0) * sum(products) * problem.dx(T.SOLID)


def chemical_potential_of(problem, c0, ale=None) -> fem.Function:
    """μ consistent with c0 on the fluid: the L2 solution of the μ equation, static wall term
    included, in the configuration `ale` (default: the mesh at rest). The first Newton solve
    then starts from a balanced state instead of μ = 0, and takes a few iterations, not tens."""
    Vm, _ = problem.fields.collapsed("mu")
    mu, s = ufl.TrialFunction(Vm), ufl.TestFunction(Vm)
    F = _mu_equation(problem, c0, mu, s, ale)
    bcs = []
    if problem.scene.uses("solid"):
        # μ = 0 inside the solid, off its surface, as the residual holds it (boundary.py): the
        # surface's μ then solves the residual's own equation there (a term ∫_solid μ s
        # instead pulled it towards 0, leaving 1e-2 in the residual's μ rows)
        dofs, _ = boundary.inside_dofs(problem, "mu", T.SOLID,
                                       boundary.fluid_solid_interface(problem))
        bcs.append(fem.dirichletbc(fem.Function(Vm), dofs[1]))
        F += _solid_rows(problem, [mu * s])
    solution = fem.Function(Vm)
    solve_linear(ufl.lhs(F), ufl.rhs(F), solution, bcs, problem.form_options)
    return solution


#: the backward Euler steps of the initial relaxation, as fractions of its duration: each
#: damps a mode of rate λ by 1/(1 + λ Δτ), so the modes faster than 1/duration die out
#: whatever their rate, and the interface's own (slow) evolution hardly starts
RELAXATION_STEPS = (0.01, 0.09, 0.9)


def relaxed_phase_field(problem, c0, duration, ale=None):
    """(c, μ) after the Cahn–Hilliard equation alone over `duration` (dimensionless), from c0,
    the fluid at rest and the mesh held in the configuration `ale` (default: the reference
    one; after a remesh the deformed one), by the backward Euler steps `RELAXATION_STEPS`:

        ∫ (c − c_old)/Δτ r + (1/Pe) ∇μ·∇r dx = 0,   the μ equation (`_mu_equation`)

    The interpolated profile is not the discrete equilibrium: its mesh-scale part relaxes at
    rates up to (3/2) Cn k⁴/Pe, k ~ π/h, which on a 3D tetrahedral mesh are far faster than the
    flow, and the error-controlled first steps would have to resolve it. The mass ∫ c on the
    fluid is kept (the equation is conservative; c and μ stay 0 inside a solid)."""
    fields = Fields(problem.mesh, [f for f in problem.fields.fields if f.name in ("c", "mu")])
    y = fem.Function(fields.W)
    Y, (r, s) = fields.split(y), ufl.TestFunctions(fields.W)
    (Vc, c_dofs), (_, mu_dofs) = fields.collapsed("c"), fields.collapsed("mu")
    c_old = fem.Function(Vc)
    c_old.interpolate(c0)
    y.x.array[c_dofs] = c_old.x.array
    y.x.array[mu_dofs] = chemical_potential_of(problem, c0, ale).x.array
    dtau = fem.Constant(problem.mesh, 1.0)
    ale = ale or _at_rest(problem)
    rest = ufl.as_vector([0.0] * problem.mesh.geometry.dim)
    F = phasefield.phase_transport(Y.c, (Y.c - c_old) / dtau, Y.mu, rest, r, ale,
                                   problem.k.phase.Pe, problem.dx(T.FLUID))
    F += _mu_equation(problem, Y.c, Y.mu, s, ale)
    bcs = []
    if problem.scene.uses("solid"):
        bcs = boundary.pin_inside(problem, ("c", "mu"), T.SOLID,
                                  boundary.fluid_solid_interface(problem), fields)
        F += _solid_rows(problem, [Y.c * r, Y.mu * s])
    # its own PETSc prefix: a user's -fibrotaxis_* options are for the coupled problem's solver
    solver = NewtonSolver(F, y, bcs, fields={"c": owned(fields.W, c_dofs),
                                             "mu": owned(fields.W, mu_dofs)},
                          options=NewtonOptions(prefix="fibrotaxis_relaxation_"),
                          form_compiler=problem.form_options)
    try:
        for fraction in RELAXATION_STEPS:
            dtau.value = fraction * duration
            result = solver.solve()
            if not result.converged:
                raise RuntimeError(f"the relaxation of the phase field failed at Δτ = "
                                   f"{fraction * duration:.3g} ({result.reason})")
            c_old.x.array[:] = y.x.array[c_dofs]
    finally:
        solver.destroy()
    c, mu = fem.Function(c0.function_space), fem.Function(problem.fields.collapsed("mu")[0])
    c.interpolate(c_old)
    mu_now = fem.Function(fields.collapsed("mu")[0])
    mu_now.x.array[:] = y.x.array[mu_dofs]
    mu.interpolate(mu_now)
    return c, mu
