"""What a problem's last accepted state measures: mass, the droplet's centroid, energies and
the rates of the energy law, the fluid's force on a body, point values, speeds. Read only."""

from __future__ import annotations

import weakref

import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from fibrotaxis import compat
from fibrotaxis.blocks import navier_stokes, surface_stress, wetting as wetting_block
from fibrotaxis.forms import phasefield, wetting
from fibrotaxis.forms.kinematics import deformation_gradient

__all__ = ["mass", "liquid_volume", "centroid", "energy", "energy_rates", "reaction", "point_value",
           "max_speed"]


def mass(problem) -> float:
    """∫ c dx over the deformed fluid (J c dX; weighted by r when axisymmetric)."""
    ctx = problem.state_context()
    return problem.integral(ctx.Y.c * ctx.ale.weight, ctx.dx_fluid)


def mass_rate(problem) -> float:
    """d/dt ∫ c dx of the accepted state: the mass integrand's derivative along ẏ_n."""
    ctx, ga = problem.state_context(), problem.ga
    return problem.integral(ufl.derivative(ctx.Y.c * ctx.ale.weight, ga.y_n, ga.ydot_n),
                            ctx.dx_fluid)


def liquid_volume(problem) -> float:
    """The droplet's volume ∫ χ(c) dx, χ the liquid indicator (forms.phasefield.liquid_indicator:
    the region c > 1/2). Unlike the mass it is not conserved: a Cahn–Hilliard droplet gives up
    liquid to the gas until its Gibbs–Thomson shift is balanced (fibrotaxis.parameters.dissolution)."""
    ctx = problem.state_context()
    return problem.integral(phasefield.liquid_indicator(ctx.Y.c) * ctx.ale.weight, ctx.dx_fluid)


def centroid(problem) -> np.ndarray:
    """Centroid of the liquid, ∫ x χ(c) dx / ∫ χ(c) dx with χ the liquid indicator (not c
    itself, whose part dissolved in the gas would drag the centroid toward the box centre),
    x = X + u the deformed position."""
    ctx = problem.state_context()
    chi = phasefield.liquid_indicator(ctx.Y.c) * ctx.ale.weight
    x = ufl.SpatialCoordinate(problem.mesh)
    if ctx.deformable:
        x = x + ctx.Y.u
    volume = liquid_volume(problem)
    return np.array([problem.integral(x[i] * chi, ctx.dx_fluid) / volume
                     for i in range(problem.mesh.geometry.dim)])


def energy(problem) -> dict:
    """Kinetic, capillary, wall and elastic energies (units ρU²R² in 2D, i.e. Oh² γR) and
    their total."""
    ctx = problem.state_context()
    Y, ale, k = ctx.Y, ctx.ale, problem.k
    out = {"kinetic": problem.integral(0.5 * ufl.inner(Y.v, Y.v) * ale.weight, ctx.dx_fluid)}
    if ctx.uses("cahn_hilliard"):
        Oh2, Cn = k.phase.Oh2, k.phase.Cn
        out["capillary"] = problem.integral(Oh2 * phasefield.free_energy_density(Y.c, Cn, ale)
                                            * ale.weight, ctx.dx_fluid)
        if ctx.uses("wetting"):
            # with the surface stress, the dry surface's energy γ_SV as well
            gamma_w = Oh2 * (surface_stress.surface_energy(ctx, Y.c) if ctx.uses("surface_stress")
                             else wetting.wall_energy(Y.c, k.wetting.cos_theta))
            if ctx.deformable:
                stretch = wetting_block.surface_stretch(ctx, Y)
                out["wall"] = problem.integral((gamma_w * stretch)("+"), ctx.wall)
            else:
                out["wall"] = problem.integral(gamma_w, ctx.wall)
    if ctx.deformable:
        out["kinetic"] += problem.integral(0.5 * k.solid.rho_s * ufl.inner(Y.v, Y.v),
                                           ctx.dx_solid)
        out["elastic"] = problem.integral(
            problem.material.strain_energy(deformation_gradient(Y.u)), ctx.dx_solid)
    out["total"] = sum(out.values())
    return out


def energy_rates(problem) -> dict:
    """The terms of the energy law dE/dt = −dissipation + wall_source at the last accepted
    state (units of `energy` per unit time):

      dissipation  ∫ 2η* |∇ₓˢv|² dx + (Oh²/Pe) ∫ |∇ₓμ|² dx      (viscous + diffusive)
      wall_source  Oh² ∫_Γ γ_w(c) ∂t(da)                          (the wall energy's change by
                   the stretching of the solid surface, which no force of the paper's model
                   balances; 0 on a rigid wall and with the surface_stress block)
                   + Oh² ∫_Γ (3/2) Cn (q − q_w) ∂t c da               (the wall condition's work
                   beyond the wall energy's, q the scene's ∇c·n, q_w = 4/ε c(1−c) cos θ)

    The integrator's numerical damping is not in them: the budget's residual measures it."""
    ctx = problem.state_context()
    Y, Yd, ale, k = ctx.Y, ctx.Yd, ctx.ale, problem.k
    strain_rate = ufl.sym(ale.grad(Y.v))
    eta = navier_stokes.viscosity(ctx, Y)
    out = {"wall_source": 0.0}
    diffusive = 0.0
    if ctx.uses("cahn_hilliard"):
        diffusive = k.phase.Oh2 / k.phase.Pe * ufl.inner(ale.grad(Y.mu), ale.grad(Y.mu))
    viscous = 2 * eta * ufl.inner(strain_rate, strain_rate)
    if ale.radius is not None:
        viscous += 2 * eta * (Y.v[1] / ale.radius) ** 2         # the hoop strain rate
    out["dissipation"] = problem.integral((viscous + diffusive) * ale.weight, ctx.dx_fluid)
    if not ctx.uses("wetting"):
        return out
    w = problem.scene["wetting"]
    if w["form"] != "variational" or w["D_w"] > 0:
        out["wall_source"] += float(k.phase.Oh2.value) * problem.assemble(
            _wall_term(ctx, Yd.c, w["form"], dynamic=w["D_w"] > 0)
            - _wall_term(ctx, Yd.c, "variational", dynamic=False))
    if ctx.deformable and not ctx.uses("surface_stress"):
        out["wall_source"] += problem.assemble(wetting.surface_stress_work(
            wetting.wall_energy(Y.c, k.wetting.cos_theta), Y.v, deformation_gradient(Y.u),
            ctx.normal, k.phase.Oh2, ctx.wall))
    return out


def _wall_term(ctx, s, form, dynamic):
    """The wall term at the state, tested with s."""
    Y = ctx.Y
    if ctx.deformable:
        return wetting_block.wall_term(ctx, Y.c, s, ctx.ale, form,
                                       wetting_block.surface_stretch(ctx, Y))
    return wetting_block.wall_term(ctx, Y.c, s, ctx.ale, form,
                                   c_dot=ctx.Yd.c if dynamic else None, v=Y.v if dynamic else None)


def reaction(problem, tags) -> np.ndarray:
    """The force the fluid exerts on the boundaries `tags` (per unit depth in 2D, units ρU²L):
    F·eᵢ = −R_f(φᵢ), the fluid's momentum residual at the last accepted state tested with
    φᵢ = eᵢ at the velocity nodes on those facets and 0 at all others: the traction consistent
    with the discrete weak form (on a moving mesh written on the reference configuration like
    the residual itself)."""
    phi, form, on_body = _reaction_form(problem, tuple(tags))
    d = problem.mesh.geometry.dim
    force = np.zeros(d)
    for i in range(d):
        phi.x.array[:] = 0.0
        phi.x.array.reshape(-1, d)[on_body, i] = 1.0
        force[i] = -problem.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)
    return force


def nodal_wall_forces(problem, tag) -> tuple[np.ndarray, np.ndarray]:
    """The force the fluid exerts on each velocity node of the facets `tag` (units ρU²L per
    unit depth in 2D): −R_f(φᵢ) for each node's own shape function, so that their sum over the
    nodes is `reaction`. Returns (reference coordinates, forces), the owned nodes of this rank."""
    V, _ = problem.fields.collapsed("v")
    form = problem.compile(navier_stokes.momentum(problem.state_context(), ufl.TestFunction(V)))
    vec = dolfinx.fem.petsc.assemble_vector(form)
    vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    d, n = problem.mesh.geometry.dim, V.dofmap.index_map.size_local
    nodes = problem.boundary_dofs("v", tag)
    nodes = nodes[nodes < n]
    return V.tabulate_dof_coordinates()[nodes, :d], -vec.array_r.reshape(-1, d)[nodes]


#: per problem: tags → (φ, compiled form, nodes); compiled once, then assembled at every step
_REACTIONS = weakref.WeakKeyDictionary()


def _reaction_form(problem, tags):
    """(φ, the compiled momentum residual tested with φ, the velocity nodes on `tags`)."""
    cache = _REACTIONS.setdefault(problem, {})
    if tags not in cache:
        V, _ = problem.fields.collapsed("v")
        phi = fem.Function(V)
        form = problem.compile(navier_stokes.momentum(problem.state_context(), phi))
        # a node on those facets may be another rank's ghost without the facet: mark on every
        # rank that has the facet, add up into the owners, copy back to the ghosts
        marked = fem.Function(V)
        bs = V.dofmap.index_map_bs
        for tag in tags:
            marked.x.array.reshape(-1, bs)[problem.boundary_dofs("v", tag)] = 1.0
        vec = compat.petsc_vec(marked)
        vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        vec.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        cache[tags] = (phi, form, marked.x.array.reshape(-1, bs)[:, 0] > 0)
    return cache[tags]


def point_value(problem, name: str, point) -> np.ndarray:
    """A field's value at the node of its (collapsed) space at `point` (e.g. the flag's tip, a
    mesh vertex); the same on every rank."""
    f = problem.field(name)
    V = f.function_space
    dofs = fem.locate_dofs_geometrical(
        V, lambda x: np.all([np.isclose(x[i], c) for i, c in enumerate(point)], axis=0))
    values = f.x.array.reshape(-1, V.dofmap.index_map_bs)
    found = [row for part in problem.mesh.comm.allgather([values[j] for j in dofs]) for row in part]
    if not found:
        raise ValueError(f"no node of {name!r} at {tuple(point)}")
    return np.array(found[0])


def max_speed(problem, where: str = "all") -> float:
    """max |v| at the velocity nodes: everywhere, or where c > 1/2 ("liquid") or c < 1/2
    ("air")."""
    v = problem.field("v")
    d = problem.mesh.geometry.dim
    n = v.function_space.dofmap.index_map.size_local
    speed = np.linalg.norm(v.x.array.reshape(-1, d)[:n], axis=1)
    if where != "all":
        degree = compat.element_degree(v.function_space)
        c2 = fem.Function(compat.function_space(problem.mesh, "Lagrange", degree))
        c2.interpolate(problem.field("c"))  # P1 ⊂ P2, P3: exact at the velocity nodes
        liquid = c2.x.array[:n] > 0.5
        speed = speed[liquid if where == "liquid" else ~liquid]
    local = speed.max() if speed.size else 0.0
    return problem.mesh.comm.allreduce(local, op=MPI.MAX)
