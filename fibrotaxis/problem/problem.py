"""A scene's discrete problem on one mesh: the mixed space of its blocks' fields, the state and
its time integrator, the residual, the boundary conditions and the loads. It composes; the
Newton solver and the time loop drive it from outside (fibrotaxis.time.stepping, fibrotaxis.time.steady)."""

from __future__ import annotations

import dataclasses

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.problem import materials
from fibrotaxis.blocks import BLOCKS
from fibrotaxis.forms.kinematics import ALEMap
from fibrotaxis.time.genalpha import GeneralizedAlpha
from fibrotaxis.meshes import tags as T

from fibrotaxis.problem import boundary
from fibrotaxis.problem.constants import problem_constants
from fibrotaxis.problem.residual import Context, compose
from fibrotaxis.problem.spaces import Fields, Named

__all__ = ["Problem"]


class Problem:
    """The blocks a scene uses, on one mixed space over the whole mesh.

    Rigid walls: v, p [, c, μ] on the fluid. With a solid (monolithic ALE FSI) also u, the
    solid's displacement in the solid cells and its extension (the mesh displacement) in the
    fluid cells; v is one velocity over fluid and solid, tested by one momentum test function;
    p, c, μ are pinned to 0 inside the solid. A solid alone (no fluid: the channel's CSM3) has
    u and v, pinned to 0 in the fluid cells. A steady scene keeps its state in the integrator
    too (Δt unused, the rates stay zero).

    Parameters
    ----------
    scene, meshdata, dimless
        a validated scene, its mesh (lengths in the length unit), its numbers
    """

    def __init__(self, scene, meshdata, dimless):
        self.scene, self.meshdata, self.dimless = scene, meshdata, dimless
        self.mesh = mesh = meshdata.mesh
        num = scene["numerics"]
        self.steady = num["steady"]
        self.fields = Fields(mesh, _with_degrees(_union([f for name, b in BLOCKS.items()
                                                         if scene.uses(name) for f in b.fields]),
                                                 num))
        self.y = fem.Function(self.fields.W, name="state")
        self.ga = GeneralizedAlpha(self.y, dimless.steps.dt if dimless.steps else 1.0,
                                   num["rho_inf"], self.fields.algebraic)
        self.k = problem_constants(dimless, scene, mesh)
        self.form_options = {"quadrature_degree": num["quadrature_degree"]}
        meta = self.form_options
        self.dx = ufl.Measure("dx", domain=mesh, subdomain_data=meshdata.cell_tags, metadata=meta)
        self.ds = ufl.Measure("ds", domain=mesh, subdomain_data=meshdata.facet_tags, metadata=meta)
        self.dS = ufl.Measure("dS", domain=mesh, subdomain_data=meshdata.facet_tags, metadata=meta)
        self.material = materials.solid_material(dimless, mesh, scene["solid"]["material"]) \
            if scene.uses("solid") else None
        self.test = self.fields.tests()
        self.fluid_indicator = self._cell_indicator(T.FLUID) if scene.uses("solid") else None
        if self.steady:
            self.residual = compose(self.context(ufl.split(self.y), ufl.split(self.ga.ydot_n)))
        else:
            self.residual = self.ga.residual(lambda Y, Yd: compose(self.context(Y, Yd)))
        gravity = self.k.solid.load if self.k.solid is not None else None
        self.loads = boundary.Loads(gravity_scale=gravity,
                                    ramp=dimless.inflow.ramp if dimless.inflow else 0.0)
        self.bcs = boundary.conditions(self)

    # --- composition -----------------------------------------------------------------------
    def ale_map(self, Y, Yd) -> ALEMap:
        """The fluid's ALE map: moving with u when there is a solid, else the identity."""
        if not self.scene.uses("solid"):
            return ALEMap.fixed(self.mesh, self.scene["geometry"]["kind"] == "tube")
        return ALEMap.moving(Y.u, Yd.u)

    def context(self, Y, Yd) -> Context:
        """What the blocks' terms see at the values (Y, Yd) (tuples in the space's order, or
        Named)."""
        Y = Y if isinstance(Y, Named) else self.fields.named(Y)
        Yd = Yd if isinstance(Yd, Named) else self.fields.named(Yd)
        tube = self.scene["geometry"]["kind"] == "tube"
        return Context(
            scene=self.scene, dimless=self.dimless, mesh=self.mesh, Y=Y, Yd=Yd,
            end=self.fields.split(self.y), test=self.test, ale=self.ale_map(Y, Yd),
            k=self.k, dx_fluid=self.dx(T.FLUID), dx_solid=self.dx(T.SOLID),
            wall=self.dS(T.SURFACE) if self.scene.uses("solid") else self.ds(T.SURFACE),
            open_boundary=self.ds((T.INLET, T.OUTLET)) if tube else None,
            outlet=self.ds(T.OUTLET) if self.scene["geometry"]["kind"] == "turek_hron" else None,
            normal=ufl.FacetNormal(self.mesh), indicator=self.fluid_indicator,
            material=self.material, h_interface=self.dimless.geometry.h_interface,
            rate_of=None if self.steady else self._track,
            rate_factor=None if self.steady else self.ga.rate_factor,
            value_factor=None if self.steady else self.ga.alpha_f)

    def schur_approximations(self) -> dict:
        """field → the approximation of its Schur complement the blocks declare (`schur`:
        a `fibrotaxis.blocks.Complement`), at the stage values the residual is linearised at
        (a stiffness at the end values is another where a Newton iterate overshoots)."""
        ctx = self.context(self.fields.split(self.y), self.fields.split(self.ga.ydot_n)) \
            if self.steady else self.context(*self.ga.stage())
        out = {}
        for name, block in BLOCKS.items():
            if self.scene.uses(name) and block.schur is not None:
                out.update(block.schur(ctx, *self.fields.own_arguments()))
        return out

    def state_context(self) -> Context:
        """The context at the last accepted state (y_n, ẏ_n): for the observables."""
        return self.context(self.fields.split(self.ga.y_n), self.fields.split(self.ga.ydot_n))

    def _track(self, q):
        """The integrator's stage rate of q (an expression of the end values), q kept at the
        quadrature points."""
        return self.ga.track(q, compat.quadrature_space(self.mesh, self.form_options["quadrature_degree"]))

    def _cell_indicator(self, tag) -> fem.Function:
        """1 on the cells of `tag`, 0 elsewhere (DG0)."""
        V = compat.function_space(self.mesh, "DG", 0)
        chi = fem.Function(V)
        ct = self.meshdata.cell_tags
        tdim = self.mesh.topology.dim
        self.mesh.topology.create_connectivity(tdim, tdim)   # dolfinx 0.9 asks for it
        chi.x.array[fem.locate_dofs_topological(V, tdim, ct.indices[ct.values == tag])] = 1.0
        chi.x.scatter_forward()
        return chi

    # --- time-dependent data ---------------------------------------------------------------
    def set_load(self, load: float) -> None:
        """Scale the loads (inflow, gravity) by `load`: a steady continuation's parameter."""
        self.loads.set(load)

    def set_time(self, t: float) -> None:
        """Time-dependent data at t (the time loop calls it with t_{n+1}): the inflow ramp."""
        if self.loads.time_dependent:
            self.loads.set(self.loads.at(t))

    # --- the accepted state ----------------------------------------------------------------
    def field(self, name: str) -> fem.Function:
        """A copy of one field of the last accepted state, on its own (collapsed) space."""
        V, dofs = self.fields.collapsed(name)
        f = fem.Function(V, name=name)
        f.x.array[:] = self.ga.y_n.x.array[dofs]
        return f

    def boundary_dofs(self, name: str, tag: int) -> np.ndarray:
        """Dofs of a field's collapsed space on the facets of a tag."""
        V, _ = self.fields.collapsed(name)
        ft = self.meshdata.facet_tags
        return fem.locate_dofs_topological(V, self.mesh.topology.dim - 1,
                                           ft.indices[ft.values == tag])

    @property
    def dofs(self) -> int:
        """Global size of the mixed space."""
        return self.fields.W.dofmap.index_map.size_global

    def compile(self, form):
        """A form compiled with the problem's quadrature degree."""
        return fem.form(form, **compat.jit_kwargs(self.form_options))

    def assemble(self, form) -> float:
        """A scalar UFL form, summed over the ranks."""
        return self.mesh.comm.allreduce(fem.assemble_scalar(self.compile(form)), op=MPI.SUM)

    def integral(self, expr, measure=None) -> float:
        return self.assemble(expr * (measure or self.dx))


def _union(fields):
    """The blocks' fields, each name once (in the order of first declaration): blocks that
    declare the same field share it (the fluid's and the solid's velocity)."""
    out = {}
    for f in fields:
        if out.setdefault(f.name, f) != f:
            raise ValueError(f"blocks declare field {f.name!r} differently: {out[f.name]} and {f}")
    return list(out.values())


#: the fields whose degree a numerics key sets: (key, offset); Taylor-Hood: p one below v
DEGREES = {"v": ("velocity_degree", 0), "u": ("velocity_degree", 0), "p": ("velocity_degree", -1),
           "c": ("phase_degree", 0), "mu": ("phase_degree", 0)}


def _with_degrees(fields, numerics: dict):
    """The fields at the degrees `numerics` sets (the blocks declare its defaults)."""
    return [dataclasses.replace(f, degree=numerics[DEGREES[f.name][0]] + DEGREES[f.name][1])
            if f.name in DEGREES else f for f in fields]
