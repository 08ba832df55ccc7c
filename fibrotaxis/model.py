"""A scene's discrete problem: the mixed space of the blocks it uses, their residual, boundary
conditions, initial state, and the time stepper. Composes forms/; knows no solver internals.

Rigid walls (this module's scope so far): fields v (P2), p (P1) and, with the phase field,
c (P1) and μ (P1). Time: generalized-α with v, c differential and p, μ algebraic (at t_{n+1}).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ufl
import dolfinx.fem.petsc  # noqa: F401
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from . import compat
from .genalpha import GeneralizedAlpha
from .solver import NewtonOptions, NewtonSolver, field_dofs
from fibrotaxis.forms import fluid, phasefield, wetting
from fibrotaxis.forms.kinematics import ALEMap
from fibrotaxis.meshes import tags as T

__all__ = ["FluidModel", "interface_profile"]


def interface_profile(signed_distance, Cn):
    """The equilibrium profile c = (1 + tanh(2 ξ / Cn)) / 2, ξ the signed distance (liquid > 0)."""
    return 0.5 * (1.0 + np.tanh(2.0 * signed_distance / Cn))


@dataclass
class Field:
    name: str
    element: tuple
    algebraic: bool


class FluidModel:
    """Navier–Stokes (+ Cahn–Hilliard + wetting) on a fixed mesh with rigid walls.

    Parameters
    ----------
    scene, meshdata, dimless
        a validated scene without the solid block, its mesh (lengths in R), its numbers
    options
        Newton options (default: the paper's tolerances)
    """

    def __init__(self, scene, meshdata, dimless, options: NewtonOptions | None = None):
        if scene.uses("solid"):
            raise ValueError("FluidModel is for rigid walls; the scene has a solid block")
        self.scene, self.md, self.dimless = scene, meshdata, dimless
        mesh = meshdata.mesh
        self.mesh = mesh
        d = mesh.geometry.dim
        self.axisymmetric = scene["geometry"]["kind"] == "tube"
        self.phase_field = scene.uses("cahn_hilliard")
        self.fields = [Field("v", ("Lagrange", 2, (d,)), False), Field("p", ("Lagrange", 1, ()), True)]
        if self.phase_field:
            self.fields += [Field("c", ("Lagrange", 1, ()), False), Field("mu", ("Lagrange", 1, ()), True)]
        self.W = compat.mixed_space(mesh, [f.element for f in self.fields])
        self.y = fem.Function(self.W, name="state")
        num = scene["numerics"]
        self.ga = GeneralizedAlpha(self.y, dimless.scaled["dt"], num["rho_inf"],
                                   [f.algebraic for f in self.fields])
        self.constants = self._constants()
        q = num["quadrature_degree"]
        self.dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": q})
        self.ds = ufl.Measure("ds", domain=mesh, subdomain_data=meshdata.facet_tags,
                              metadata={"quadrature_degree": q})
        self.ale = ALEMap.fixed(mesh, self.axisymmetric)
        self.tests = ufl.TestFunctions(self.W)
        self.residual = self.ga.residual(self._residual)
        self.bcs = self._boundary_conditions()
        names = {str(i): f.name for i, f in enumerate(self.fields)}
        dofs = {names[k]: v for k, v in field_dofs(self.W).items()}
        self.solver = NewtonSolver(self.residual, self.y, self.bcs, fields=dofs,
                                   options=options or NewtonOptions(),
                                   form_compiler={"quadrature_degree": q}, jit={"timeout": 120})
        self._index = {f.name: i for i, f in enumerate(self.fields)}
        self._collapsed = {}

    # --- parameters ------------------------------------------------------------------------------
    def _constants(self) -> dict:
        d, s = self.dimless, self.dimless.scaled
        c = lambda v: fem.Constant(self.mesh, PETSc.ScalarType(v))  # noqa: E731
        out = {"Oh2": c(d.Oh**2), "eta_hat": c(d.eta_hat)}
        if self.phase_field:
            out.update(Cn=c(d.Cn), Pe=c(d.Pe))
        if self.scene.uses("wetting"):
            out["cos_theta"] = c(math.cos(math.radians(self.scene["wetting"]["theta_deg"])))
            out["wall_mobility"] = c(s.get("wall_mobility", 0.0))
        return out

    # --- the residual, block by block ------------------------------------------------------------
    def _residual(self, Y, Yd):
        k, ale, dx = self.constants, self.ale, self.dx
        phi, q = self.tests[0], self.tests[1]
        v, p, v_dot = Y[0], Y[1], Yd[0]
        if self.phase_field:
            c, mu, c_dot = Y[2], Y[3], Yd[2]
            r, s = self.tests[2], self.tests[3]
            viscosity = fluid.mixture_viscosity(c, k["Oh2"], k["eta_hat"])
            korteweg = self.scene["numerics"]["capillary_force"] == "korteweg"
            extra = phasefield.korteweg_stress(c, k["Cn"], k["Oh2"], ale) if korteweg else None
        else:
            viscosity, extra = k["Oh2"], None
        sigma = fluid.cauchy_stress(v, p, viscosity, ale, extra)
        F = fluid.momentum(v, v_dot, p, phi, sigma, viscosity, ale, dx)
        F += fluid.incompressibility(v, q, ale, dx)
        if self.phase_field and extra is None:
            F += phasefield.potential_force(c, mu, phi, k["Oh2"], ale, dx)
        if self.phase_field:
            open_ds = self.ds((T.INLET, T.OUTLET)) if self.axisymmetric else None
            F += phasefield.phase_transport(c, c_dot, mu, v, r, ale, k["Pe"], dx,
                                            open_ds=open_ds, n=ufl.FacetNormal(self.mesh))
            F += phasefield.chemical_potential(c, mu, s, ale, k["Cn"], dx)
            if self.scene.uses("wetting"):
                w = self.scene["wetting"]
                dynamic = w["D_w"] > 0
                F += wetting.wetting(c, s, k["cos_theta"], k["Cn"], self.ds(T.SURFACE),
                                     form=w["form"], c_dot=c_dot, v=v, ale=ale,
                                     wall_mobility=k["wall_mobility"] if dynamic else None)
        return F

    # --- boundary conditions ---------------------------------------------------------------------
    def _velocity_bc(self, tag, value=None, component=None):
        """v (or one component) = value (callable of x; default 0) on the facets of `tag`."""
        fdim = self.mesh.topology.dim - 1
        facets = self.md.facet_tags.indices[self.md.facet_tags.values == tag]
        sub = self.W.sub(0) if component is None else self.W.sub(0).sub(component)
        Vs, _ = sub.collapse()
        g = fem.Function(Vs)
        if value is not None:
            g.interpolate(value)
        dofs = fem.locate_dofs_topological((sub, Vs), fdim, facets)
        return fem.dirichletbc(g, dofs, sub)

    def _boundary_conditions(self):
        b = []
        if self.axisymmetric:
            Ca = self.dimless.scaled["inflow_mean_velocity"]
            b.append(self._velocity_bc(T.INLET, lambda x: np.vstack(
                [2 * Ca * (1 - x[1] ** 2), np.zeros(x.shape[1])])))
            b.append(self._velocity_bc(T.SURFACE))                      # the wall: no slip
            b.append(self._velocity_bc(T.AXIS, component=1))            # symmetry: v_r = 0
            b.append(self._velocity_bc(T.OUTLET, component=1))          # v_r = 0, free σ_xx
            return b
        bc = self.scene["boundary"]
        b.append(self._velocity_bc(T.SURFACE))                          # rigid wall: no slip
        b.append(self._velocity_bc(T.FLUID_TOP) if bc["top"] == "no_slip"
                 else self._velocity_bc(T.FLUID_TOP, component=1))
        for tag in (T.FLUID_LEFT, T.FLUID_RIGHT):
            b.append(self._velocity_bc(tag) if bc["sides"] == "no_slip"
                     else self._velocity_bc(tag, component=0))
        b.append(self._pressure_gauge())                                # closed box: fix p
        return b

    def _pressure_gauge(self):
        """p = 0 at the box's top-right corner (the pressure of a closed box is free)."""
        box = self.md.spec.box
        sub = self.W.sub(1)
        Q, _ = sub.collapse()
        dofs = fem.locate_dofs_geometrical(
            (sub, Q), lambda x: np.isclose(x[0], box[0]) & np.isclose(x[1], box[1]))
        return fem.dirichletbc(fem.Function(Q), dofs, sub)

    # --- state -----------------------------------------------------------------------------------
    def sub(self, name: str, which="y_n"):
        """A component of the state (y_n: last accepted; y: the current iterate)."""
        return getattr(self.ga, which).sub(self._index[name])

    def set_initial_state(self) -> None:
        """v = 0; c the equilibrium profile around the droplet (a cap on the wall, or a free
        circle) or the tube's flat interface; p, μ are found by the first solve; rates zero."""
        self.ga.y_n.x.array[:] = 0.0
        self.ga.ydot_n.x.array[:] = 0.0
        if self.phase_field:
            Vc, dofs = self.W.sub(self._index["c"]).collapse()
            c0 = fem.Function(Vc)
            c0.interpolate(lambda x: interface_profile(self.signed_distance(x), self.dimless.Cn))
            self.ga.y_n.x.array[dofs] = c0.x.array
            _, mu_dofs = self.W.sub(self._index["mu"]).collapse()
            self.ga.y_n.x.array[mu_dofs] = self._chemical_potential_of(c0).x.array
        self.ga.restore()

    def _chemical_potential_of(self, c0) -> fem.Function:
        """μ consistent with c0 (the L2 solution of the μ equation, wall term included): the
        first Newton solve then starts from a balanced state instead of μ = 0."""
        Vm, _ = self.W.sub(self._index["mu"]).collapse()
        mu, s = ufl.TrialFunction(Vm), ufl.TestFunction(Vm)
        k = self.constants
        F = phasefield.chemical_potential(c0, mu, s, self.ale, k["Cn"], self.dx)
        if self.scene.uses("wetting"):  # the static wall term (the dynamic one starts at rest)
            F += wetting.wetting(c0, s, k["cos_theta"], k["Cn"], self.ds(T.SURFACE),
                                 form=self.scene["wetting"]["form"], ale=self.ale)
        problem = fem.petsc.LinearProblem(ufl.lhs(F), ufl.rhs(F), petsc_options={
            "ksp_type": "preonly", "pc_type": "lu"}, **compat.jit_kwargs(
                {"quadrature_degree": self.scene["numerics"]["quadrature_degree"]}))
        return problem.solve()

    def signed_distance(self, x):
        """Signed distance to the initial liquid region (positive in the liquid), lengths in R."""
        s = self.dimless.scaled
        if self.axisymmetric:
            return x[0] - s["interface_x0"]
        spec = self.md.spec
        (cap,) = spec.caps
        r = np.sqrt(sum((x[i] - cap.centre[i]) ** 2 for i in range(len(cap.centre))))
        return cap.radius - r

    def step(self):
        return self.ga.step(self.solver)

    def field(self, name: str) -> fem.Function:
        """A copy of one field of the last accepted state, on its own (collapsed) space."""
        if name not in self._collapsed:
            self._collapsed[name] = self.W.sub(self._index[name]).collapse()
        V, dofs = self._collapsed[name]
        f = fem.Function(V, name=name)
        f.x.array[:] = self.ga.y_n.x.array[dofs]
        return f

    def boundary_dofs(self, name: str, tag: int) -> np.ndarray:
        """Dofs of a field's collapsed space on the facets of a tag."""
        V, _ = self.W.sub(self._index[name]).collapse()
        facets = self.md.facet_tags.indices[self.md.facet_tags.values == tag]
        return fem.locate_dofs_topological(V, self.mesh.topology.dim - 1, facets)

    # --- diagnostics (read only) -----------------------------------------------------------------
    def integral(self, expr, measure=None) -> float:
        form = fem.form(expr * (measure or self.dx))
        return self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def mass(self) -> float:
        """∫ c dx (weighted by r when axisymmetric)."""
        c = ufl.split(self.ga.y_n)[self._index["c"]]
        return self.integral(c * self.ale.weight)

    def energy(self) -> dict:
        """Kinetic, capillary and wall energies (units ρU²R², i.e. Oh² γR), and their total."""
        Y = ufl.split(self.ga.y_n)
        v = Y[0]
        out = {"kinetic": self.integral(0.5 * ufl.inner(v, v) * self.ale.weight)}
        if self.phase_field:
            c = Y[self._index["c"]]
            Oh2, Cn = self.constants["Oh2"], self.constants["Cn"]
            out["capillary"] = self.integral(Oh2 * phasefield.free_energy_density(c, Cn, self.ale)
                                             * self.ale.weight)
            if self.scene.uses("wetting"):
                out["wall"] = self.integral(Oh2 * wetting.wall_energy(c, self.constants["cos_theta"]),
                                            self.ds(T.SURFACE))
        out["total"] = sum(out.values())
        return out

    def max_speed(self, where: str = "all") -> float:
        """max |v| at the velocity nodes: everywhere, or where c > 1/2 ("liquid") or c < 1/2
        ("air")."""
        v = self.field("v")
        d = self.mesh.geometry.dim
        n = v.function_space.dofmap.index_map.size_local
        speed = np.linalg.norm(v.x.array.reshape(-1, d)[:n], axis=1)
        if where != "all":
            P2 = compat.function_space(self.mesh, "Lagrange", 2)
            c2 = fem.Function(P2)
            c2.interpolate(self.field("c"))  # P1 ⊂ P2: exact at the velocity nodes
            liquid = c2.x.array[:n] > 0.5
            speed = speed[liquid if where == "liquid" else ~liquid]
        local = speed.max() if speed.size else 0.0
        return self.mesh.comm.allreduce(local, op=MPI.MAX)
