"""Dirichlet conditions, one function per geometry kind, and the loads a continuation or a
ramp scales (the channel's inflow, the solid's gravity)."""

from __future__ import annotations

import math

import numpy as np
from dolfinx import fem

from fibrotaxis import compat
from fibrotaxis.meshes import tags as T

__all__ = ["conditions", "Loads", "hold"]


class Loads:
    """The loads scaled by λ ∈ [0, 1] (a steady continuation, or the inflow ramp in time)."""

    def __init__(self, inflow=None, profile=None, gravity_scale=None, ramp: float = 0.0):
        self.inflow, self.profile, self.gravity_scale, self.ramp = inflow, profile, gravity_scale, ramp

    def set(self, load: float) -> None:
        if self.inflow is not None:
            self.inflow.x.array[:] = load * self.profile.x.array
        if self.gravity_scale is not None:
            self.gravity_scale.value = load

    def at(self, t: float) -> float:
        """The load at time t: the inflow ramp (1 − cos(π t/T))/2 for t < T, 1 after (and
        without a ramp); 1 throughout without an inflow, where gravity acts at once (CSM3)."""
        if not self.time_dependent or t >= self.ramp:
            return 1.0
        return 0.5 * (1 - math.cos(math.pi * t / self.ramp))

    @property
    def time_dependent(self) -> bool:
        return self.inflow is not None


def _facets(problem, tag):
    ft = problem.meshdata.facet_tags
    return ft.indices[ft.values == tag]


def dirichlet(problem, name, tag, value=None, component=None):
    """Field `name` (or one component) = value (callable of x, or a Function on its own space,
    `Fields.collapsed`; default 0) on the facets of `tag`."""
    fields = problem.fields
    Vs, _ = fields.collapsed(name, component)
    g = value if isinstance(value, fem.Function) else fem.Function(Vs)
    if callable(value) and not isinstance(value, fem.Function):
        g.interpolate(value)
    dofs = fields.locate(name, problem.mesh.topology.dim - 1, _facets(problem, tag), component)
    return fem.dirichletbc(g, dofs, fields.sub(name, component))


def walls(problem, name, cap, cap_all, sides, sides_all):
    """A box's horizontal face `cap` (all components, or the normal y one) and its vertical
    faces `sides` (x: left, right; z: front, back in 3D)."""
    b = [dirichlet(problem, name, cap) if cap_all else dirichlet(problem, name, cap, component=1)]
    faces = [(sides[0], 0), (sides[1], 0)]
    if problem.mesh.geometry.dim == 3:
        faces += [(sides[2], 2), (sides[3], 2)]
    return b + [dirichlet(problem, name, tag) if sides_all
                else dirichlet(problem, name, tag, component=axis) for tag, axis in faces]


def hold(problem, state, rate=None) -> None:
    """The problem's Dirichlet conditions on a state set outside Newton (an initial or a carried
    one): their values on `state`, zero on `rate` (the conditions where it is used are constant)."""
    fem.petsc.set_bc(compat.petsc_vec(state), problem.bcs)
    state.x.scatter_forward()
    if rate is not None:
        fem.petsc.set_bc(compat.petsc_vec(rate), problem.bcs, None, 0.0)  # scale 0
        rate.x.scatter_forward()


def fluid_solid_interface(problem) -> int:
    """The facet tag of the fluid–solid interface of the problem's geometry: the layer's
    surface, or the Turek–Hron flag's boundary."""
    return T.FLAG if problem.scene["geometry"]["kind"] == "turek_hron" else T.SURFACE


def inside_dofs(problem, name, cell_tag, interface_tag, fields=None):
    """The dofs of field `name` on the cells of `cell_tag` off the interface (facets of
    `interface_tag`): [in the mixed space, in the field's collapsed space], and that space;
    the space is the problem's, or `fields` (another `Fields` on the problem's mesh)."""
    mesh = problem.mesh
    tdim = mesh.topology.dim
    ct = problem.meshdata.cell_tags
    for dim in (tdim, tdim - 1):  # dolfinx 0.9 asks for entity-to-cell connectivity
        mesh.topology.create_connectivity(dim, tdim)
    fields = fields or problem.fields
    Vs, _ = fields.collapsed(name)
    inside = fields.locate(name, tdim, ct.indices[ct.values == cell_tag])
    on_surface = fields.locate(name, tdim - 1, _facets(problem, interface_tag))
    keep = ~np.isin(inside[1], on_surface[1])
    return [inside[0][keep], inside[1][keep]], Vs


def pin_inside(problem, names, cell_tag, interface_tag, fields=None):
    """The fields `names` = 0 at the dofs of the cells of `cell_tag` off the interface (facets
    of `interface_tag`): the fields do not live there. On the problem's space, or `fields`'."""
    fields = fields or problem.fields
    out = []
    for name in [n for n in names if n in fields]:
        dofs, Vs = inside_dofs(problem, name, cell_tag, interface_tag, fields)
        out.append(fem.dirichletbc(fem.Function(Vs), dofs, fields.sub(name)))
    return out


def pin_fluid_fields_in_the_solid(problem):
    """p, c, μ = 0 inside the solid: they live on the fluid and its boundary."""
    return pin_inside(problem, ("p", "c", "mu"), T.SOLID, fluid_solid_interface(problem))


def pressure_gauge(problem):
    """p = 0 at the box's top-right corner (a closed box with rigid walls leaves p free up to a
    constant; with a deformable wall the pressure level loads the solid and is determined, and a
    gauge would drop one incompressibility equation and break mirror symmetry)."""
    box = problem.meshdata.spec.box
    Q, to_mixed = problem.fields.collapsed("p")
    own = fem.locate_dofs_geometrical(
        Q, lambda x: np.isclose(x[0], box[0]) & np.isclose(x[1], box[1]))
    return fem.dirichletbc(fem.Function(Q), [to_mixed[own], own], problem.fields.sub("p"))


def layer(problem):
    """Fluid: top no slip (or slip), sides slip (the mesh slides along them). Rigid wall: no
    slip. Solid: bottom clamped (or on rollers), sides on rollers; u follows v's conditions."""
    bc, solid = problem.scene["boundary"], problem.scene.uses("solid")
    b = []
    for name in ["v", "u"] if solid else ["v"]:
        b += walls(problem, name, T.FLUID_TOP, bc["top"] == "no_slip",
                   (T.FLUID_LEFT, T.FLUID_RIGHT, T.FLUID_FRONT, T.FLUID_BACK),
                   bc["sides"] == "no_slip" and name == "v")
    if not solid:
        return b + symmetry_plane(problem) + [dirichlet(problem, "v", T.SURFACE),
                                               pressure_gauge(problem)]
    for name in ("v", "u"):
        b += walls(problem, name, T.SOLID_BOTTOM, bc["bottom"] == "clamped",
                   (T.SOLID_LEFT, T.SOLID_RIGHT, T.SOLID_FRONT, T.SOLID_BACK), False)
    return b + symmetry_plane(problem) + pin_fluid_fields_in_the_solid(problem)


def symmetry_plane(problem):
    """The half domain's mid-plane z = box[2]/2: v_z = 0 and u_z = 0 (c and μ are natural there:
    ∇c·n = 0, the interface meets the plane at 90°, as its mirror image does)."""
    if not problem.scene["geometry"]["half_domain"]:
        return []
    return [dirichlet(problem, name, T.MIDPLANE, component=2) for name in ("v", "u")
            if name in problem.fields]


def tube(problem):
    """Parabolic inflow 2 Ca (1 − r²), no slip on the wall, v_r = 0 on the axis and the
    outlet (free σ_xx)."""
    Ca = problem.dimless.inflow.mean_velocity
    return [dirichlet(problem, "v", T.INLET, lambda x: np.vstack([2 * Ca * (1 - x[1] ** 2),
                                                                  np.zeros(x.shape[1])])),
            dirichlet(problem, "v", T.SURFACE),
            dirichlet(problem, "v", T.AXIS, component=1),
            dirichlet(problem, "v", T.OUTLET, component=1)]


def channel(problem):
    """Turek–Hron: parabolic inflow U(y) = 1.5 Ū y (H − y)/(H/2)² times the load, no slip on
    the walls, the cylinder and a rigid flag; a natural outlet (σn = 0, or the gradient form's
    do-nothing with `inflow.outflow`, a term of the fluid's). With a
    solid: the flag clamped at its root, the mesh fixed on the channel's boundary and the
    cylinder. The flag without a fluid: clamped, u and v pinned to 0 in the fluid cells."""
    if not problem.scene.uses("navier_stokes"):   # the flag alone (CSM3): nothing in the fluid
        return ([dirichlet(problem, name, T.FLAG_ROOT) for name in ("v", "u")]
                + pin_inside(problem, ("v", "u"), T.FLUID, T.FLAG))
    H, U = problem.dimless.geometry.box[1], problem.dimless.inflow.mean_velocity
    V, _ = problem.fields.collapsed("v")
    profile = fem.Function(V)
    profile.interpolate(lambda x: np.vstack([1.5 * U * x[1] * (H - x[1]) / (H / 2) ** 2,
                                             np.zeros(x.shape[1])]))
    inflow = fem.Function(V)
    problem.loads.inflow, problem.loads.profile = inflow, profile
    b = [dirichlet(problem, "v", T.INLET, inflow)]
    b += [dirichlet(problem, "v", t) for t in (T.WALLS, T.CYLINDER)]
    if not problem.scene.uses("solid"):
        return b + [dirichlet(problem, "v", T.FLAG)]
    b += [dirichlet(problem, name, T.FLAG_ROOT) for name in ("v", "u")]
    b += [dirichlet(problem, "u", t) for t in (T.INLET, T.OUTLET, T.WALLS, T.CYLINDER)]
    return b + pin_fluid_fields_in_the_solid(problem)


#: the boundary conditions of each geometry kind
KINDS = {"layer": layer, "tube": tube, "turek_hron": channel}


def conditions(problem) -> list:
    return KINDS[problem.scene["geometry"]["kind"]](problem)
