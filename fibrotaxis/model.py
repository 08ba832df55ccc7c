"""A scene's discrete problem: the mixed space of the blocks it uses, their residual, boundary
conditions (one function per geometry kind), initial state, and the time stepper. Composes
forms/; knows no solver internals.

Fields v (P2), p (P1); with the phase field c (P1) and μ (P1); with a solid u (P2). Time:
generalized-α with v, c, u differential and p, μ algebraic (at t_{n+1}); or, for a steady
scene, the same residual with every time derivative zero (`solve_steady`).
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

from . import compat, materials
from .genalpha import GeneralizedAlpha
from .solver import NewtonOptions, NewtonSolver, field_dofs
from .stepping import policy_from_numerics
from fibrotaxis.forms import fluid, phasefield, wetting
from fibrotaxis.forms.kinematics import ALEMap, deformation_gradient
from fibrotaxis.forms.solid import solid_momentum
from fibrotaxis.meshes import tags as T

__all__ = ["Model", "interface_profile"]


def interface_profile(signed_distance, Cn):
    """The equilibrium profile c = (1 + tanh(2 ξ / Cn)) / 2, ξ the signed distance (liquid > 0)."""
    return 0.5 * (1.0 + np.tanh(2.0 * signed_distance / Cn))


@dataclass
class Field:
    name: str
    element: tuple
    algebraic: bool


class Model:
    """The blocks a scene uses, on one mixed space over the whole mesh.

    Rigid walls: v (P2), p (P1) [, c, μ (P1)] on the fluid. With a solid (monolithic ALE FSI):
    also u (P2), the solid displacement in the solid cells and its harmonic extension (the mesh
    displacement) in the fluid cells; v is one velocity over fluid and solid, continuous across
    the interface (the kinematic condition), tested by one momentum test function (the traction
    balance is natural); p, c, μ are pinned to 0 at the dofs inside the solid (they live on the
    fluid and its boundary). The wetting condition acts on the deformed solid surface.

    Parameters
    ----------
    scene, meshdata, dimless
        a validated scene, its mesh (lengths in R), its numbers
    options
        Newton options (default: the scene's numerics.newton_*, the paper's tolerances)
    """

    def __init__(self, scene, meshdata, dimless, options: NewtonOptions | None = None):
        self.scene, self.md, self.dimless = scene, meshdata, dimless
        mesh = meshdata.mesh
        self.mesh = mesh
        d = mesh.geometry.dim
        self.kind = scene["geometry"]["kind"]
        self.axisymmetric = self.kind == "tube"
        self.phase_field = scene.uses("cahn_hilliard")
        self.solid = scene.uses("solid")
        self.steady = scene["numerics"]["steady"]
        if self.solid and not scene.uses("mesh_motion"):
            raise ValueError("a deformable solid needs the 'mesh_motion' block")
        if self.solid and scene.uses("wetting") and scene["wetting"]["D_w"] > 0:
            raise ValueError("on a deformable solid the wetting condition is static "
                             "('wetting.D_w' = 0)")
        self.fields = [Field("v", ("Lagrange", 2, (d,)), False), Field("p", ("Lagrange", 1, ()), True)]
        if self.phase_field:
            self.fields += [Field("c", ("Lagrange", 1, ()), False), Field("mu", ("Lagrange", 1, ()), True)]
        if self.solid:
            self.fields += [Field("u", ("Lagrange", 2, (d,)), False)]
        self._index = {f.name: i for i, f in enumerate(self.fields)}
        self._collapsed = {}
        self.W = compat.mixed_space(mesh, [f.element for f in self.fields])
        self.y = fem.Function(self.W, name="state")
        num = scene["numerics"]
        # a steady scene keeps its state in the stepper too (Δt unused, the rates stay zero)
        self.ga = GeneralizedAlpha(self.y, dimless.scaled.get("dt", 1.0), num["rho_inf"],
                                   [f.algebraic for f in self.fields])
        self.constants = self._constants()
        q = num["quadrature_degree"]
        meta = {"quadrature_degree": q}
        self.dx = ufl.Measure("dx", domain=mesh, subdomain_data=meshdata.cell_tags, metadata=meta)
        self.ds = ufl.Measure("ds", domain=mesh, subdomain_data=meshdata.facet_tags, metadata=meta)
        self.dS = ufl.Measure("dS", domain=mesh, subdomain_data=meshdata.facet_tags, metadata=meta)
        self.material = materials.solid_material(dimless, mesh, scene["solid"]["material"]) \
            if self.solid else None
        self.tests = ufl.TestFunctions(self.W)
        self.fluid_indicator = self._cell_indicator(T.FLUID) if self.solid else None
        if self.steady:
            self.residual = self._residual(ufl.split(self.y), ufl.split(self.ga.ydot_n))
        else:
            self.residual = self.ga.residual(self._residual)
        self.inflow = None   # the channel's inlet velocity (a Function, updated with the load)
        self._reactions = {}
        self.bcs = {"layer": self._layer_bcs, "tube": self._tube_bcs,
                    "turek_hron": self._channel_bcs}[self.kind]()
        dofs = {self.fields[int(k)].name: v for k, v in field_dofs(self.W).items()}
        self.solver = NewtonSolver(self.residual, self.y, self.bcs, fields=dofs,
                                   options=options or self._newton_options(num),
                                   form_compiler=meta, jit={"timeout": 120})

    # --- parameters ------------------------------------------------------------------------------
    @staticmethod
    def _newton_options(num) -> NewtonOptions:
        options = NewtonOptions(rtol=num["newton_rtol"], atol=num["newton_atol"],
                                stol=num["newton_stol"], max_it=num["newton_max_it"])
        options.petsc["snes_linesearch_type"] = num["newton_linesearch"]
        return options

    def _constants(self) -> dict:
        d, s = self.dimless, self.dimless.scaled
        c = lambda v: fem.Constant(self.mesh, PETSc.ScalarType(v))  # noqa: E731
        out = {"viscosity": c(s["viscosity"])}
        if self.phase_field:
            out.update(Oh2=c(d.Oh**2), eta_hat=c(d.eta_hat), Cn=c(d.Cn), Pe=c(d.Pe))
        if self.scene.uses("wetting"):
            out["cos_theta"] = c(math.cos(math.radians(self.scene["wetting"]["theta_deg"])))
            out["wall_mobility"] = c(s.get("wall_mobility", 0.0))
        if self.solid:
            out["rho_s"] = c(s["rho_s"])
            out["mesh_extension"] = c(self.scene["numerics"]["mesh_extension"])
            if s.get("gravity") and any(s["gravity"]):
                # the gravity load, scaled by `load` in a continuation
                out["gravity"] = fem.Constant(self.mesh, np.array(s["gravity"], dtype=PETSc.ScalarType))
                out["load"] = c(1.0)
        return out

    def ale_map(self, Y, Yd):
        """The fluid's ALE map for the state (Y, Yd): moving with u when there is a solid."""
        if not self.solid:
            return ALEMap.fixed(self.mesh, self.axisymmetric)
        i = self._index["u"]
        return ALEMap.moving(Y[i], Yd[i])

    @property
    def dx_fluid(self):
        return self.dx(T.FLUID)

    # --- the residual, block by block ------------------------------------------------------------
    def _momentum(self, Y, Yd, ale, phi):
        """The fluid's momentum residual tested with φ (the capillary force included)."""
        k, dx = self.constants, self.dx_fluid
        v, p, v_dot = Y[0], Y[1], Yd[0]
        extra = None
        viscosity = self._viscosity(Y)
        if self.phase_field:
            c, mu = Y[2], Y[3]
            if self.scene["numerics"]["capillary_force"] == "korteweg":
                extra = phasefield.korteweg_stress(c, k["Cn"], k["Oh2"], ale)
        sigma = fluid.cauchy_stress(v, p, viscosity, ale, extra)
        F = fluid.momentum(v, v_dot, p, phi, sigma, viscosity, ale, dx)
        if self.phase_field and extra is None:
            F += phasefield.potential_force(c, mu, phi, k["Oh2"], ale, dx)
            if self.solid:   # the deformable wall feels the physical (Korteweg) traction
                F += self._capillary_traction(c, mu, phi, ale)
        return F

    def _viscosity(self, Y):
        """η*: the mixture's Oh² G(c) with a phase field, else the scene's constant one."""
        k = self.constants
        if self.phase_field:
            return fluid.mixture_viscosity(Y[self._index["c"]], k["viscosity"], k["eta_hat"])
        return k["viscosity"]

    def _capillary_traction(self, c, mu, phi, ale):
        """∫_Γ t_K·φ da on the solid surface, t_K = forms.phasefield.capillary_traction with the
        fluid side's ∇c and deformed normal n = F⁻ᵀN/|F⁻ᵀN| (da = J |F⁻ᵀN| dA)."""
        N = ufl.FacetNormal(self.mesh)
        g = ale.Finv.T * N
        n = g / ufl.sqrt(ufl.inner(g, g))
        t = phasefield.capillary_traction(c, mu, n, self.constants["Cn"], self.constants["Oh2"], ale)
        return self._fluid_side(ufl.inner(t, phi) * ale.J * ufl.sqrt(ufl.inner(g, g))) \
            * self.dS(T.SURFACE)

    def _fluid_side(self, expr):
        """expr on the solid surface, restricted to its fluid cell: χ(+) expr(+) + χ(−) expr(−)
        with χ the fluid cells' indicator (the orientation of interior facets is arbitrary)."""
        chi = self.fluid_indicator
        return chi("+") * expr("+") + chi("-") * expr("-")

    def _cell_indicator(self, tag) -> fem.Function:
        """1 on the cells of `tag`, 0 elsewhere (DG0)."""
        V = compat.function_space(self.mesh, "DG", 0)
        chi = fem.Function(V)
        ct = self.md.cell_tags
        tdim = self.mesh.topology.dim
        self.mesh.topology.create_connectivity(tdim, tdim)   # dolfinx 0.9 asks for it
        chi.x.array[fem.locate_dofs_topological(V, tdim, ct.indices[ct.values == tag])] = 1.0
        chi.x.scatter_forward()
        return chi

    def _residual(self, Y, Yd):
        k, dx = self.constants, self.dx_fluid
        ale = self.ale_map(Y, Yd)
        phi, q = self.tests[0], self.tests[1]
        v, v_dot = Y[0], Yd[0]
        # fluid: momentum, mass
        F = self._momentum(Y, Yd, ale, phi)
        F += fluid.incompressibility(v, q, ale, dx)
        if self.phase_field:
            c, mu, c_dot = Y[2], Y[3], Yd[2]
            r, s = self.tests[2], self.tests[3]
            open_ds = self.ds((T.INLET, T.OUTLET)) if self.axisymmetric else None
            F += phasefield.phase_transport(c, c_dot, mu, v, r, ale, k["Pe"], dx,
                                            open_ds=open_ds, n=ufl.FacetNormal(self.mesh),
                                            mass_rate=self._mass_rate())
            F += phasefield.chemical_potential(c, mu, s, ale, k["Cn"], dx)
            if self.scene.uses("wetting"):
                F += self._wetting(c, c_dot, v, s, ale, Y)
        if self.solid:
            i = self._index["u"]
            u, u_dot, psi = Y[i], Yd[i], self.tests[i]
            # solid: ρₛ ∂t v = Div P + ρₛ b, ∂t u = v in the reference configuration
            gravity = k["load"] * k["gravity"] if "gravity" in k else None
            F += solid_momentum(u, v, u_dot, v_dot, phi, psi, self.material, k["rho_s"],
                                self.dx(T.SOLID), body_force=gravity)
            # mesh motion: harmonic extension of the solid's displacement into the fluid
            F += self._extension_weight() * ufl.inner(ufl.grad(u), ufl.grad(psi)) * dx
        return F

    def _mass_rate(self):
        """On a moving mesh, ∂t(J c) as the integrator's rate of J c itself (stored at the
        quadrature points): the droplet's mass ∫ J c dX is then conserved to the Newton
        tolerance, not only to the time discretisation's (3e-6 with J ċ + J̇ c)."""
        if not self.solid:
            return None
        end = self.ga.end_values()
        J = ufl.det(deformation_gradient(end[self._index["u"]]))
        Q = compat.quadrature_space(self.mesh, self.scene["numerics"]["quadrature_degree"])
        return self.ga.track(J * end[self._index["c"]], Q)

    def _extension_weight(self):
        """The mesh extension's weight: `mesh_extension`, times (|K| / h²)^(−χ) with |K| the
        reference cell's area (volume) and h the mesh size at the interfaces: with χ > 0 the
        small cells near the solid are stiffer and move more rigidly (χ = 0: harmonic)."""
        chi = self.scene["numerics"]["mesh_stiffening"]
        weight = self.constants["mesh_extension"]
        if chi == 0:
            return weight
        h = self.dimless.scaled["h_interface"]
        return weight * (ufl.CellVolume(self.mesh) / h**self.mesh.geometry.dim) ** (-chi)

    def _wetting(self, c, c_dot, v, s, ale, Y, variational=False):
        """The wall term: on a rigid wall (boundary facets), or on the deformed solid surface
        (`_solid_wall_term`). `variational`: the static variational term whatever the scene's
        (the wall energy's c-variation, for the energy law)."""
        k, w = self.constants, self.scene["wetting"]
        form = "variational" if variational else w["form"]
        if not self.solid:
            dynamic = w["D_w"] > 0 and not variational
            return wetting.wetting(c, s, k["cos_theta"], k["Cn"], self.ds(T.SURFACE), form=form,
                                   c_dot=c_dot, v=v, ale=ale,
                                   wall_mobility=k["wall_mobility"] if dynamic else None)
        return self._solid_wall_term(c, s, ale, self._surface_stretch(Y), form)

    def _solid_wall_term(self, c, s, ale, stretch=1.0, form=None):
        """The static wall term on the solid surface, an interior facet: c, s and the stretch
        are continuous across it, ∇c (the gradient form) is the fluid side's."""
        k = self.constants
        return self._fluid_side(wetting.wetting(
            c, s, k["cos_theta"], k["Cn"], None, stretch=stretch,
            form=form or self.scene["wetting"]["form"], ale=ale)) * self.dS(T.SURFACE)

    def _surface_stretch(self, Y):
        """da/dA of the solid surface."""
        return wetting.surface_stretch(deformation_gradient(Y[self._index["u"]]),
                                       ufl.FacetNormal(self.mesh))

    # --- boundary conditions ---------------------------------------------------------------------
    def _bc(self, name, tag, value=None, component=None):
        """Dirichlet: field `name` (or one component) = value (callable of x, or a Function on
        the collapsed sub-space; default 0) on the facets of `tag`."""
        fdim = self.mesh.topology.dim - 1
        facets = self.md.facet_tags.indices[self.md.facet_tags.values == tag]
        sub = self.W.sub(self._index[name])
        sub = sub if component is None else sub.sub(component)
        Vs, _ = sub.collapse()
        g = value if isinstance(value, fem.Function) else fem.Function(Vs)
        if callable(value):
            g.interpolate(value)
        dofs = fem.locate_dofs_topological((sub, Vs), fdim, facets)
        return fem.dirichletbc(g, dofs, sub)

    def _tube_bcs(self):
        Ca = self.dimless.scaled["inflow_mean_velocity"]
        return [self._bc("v", T.INLET, lambda x: np.vstack([2 * Ca * (1 - x[1] ** 2),
                                                             np.zeros(x.shape[1])])),
                self._bc("v", T.SURFACE),                 # the wall: no slip
                self._bc("v", T.AXIS, component=1),       # symmetry: v_r = 0
                self._bc("v", T.OUTLET, component=1)]     # v_r = 0, free σ_xx

    def _channel_bcs(self):
        """Turek–Hron: parabolic inflow U(y) = 1.5 Ū y (H − y)/(H/2)² (times the load or the
        ramp), no slip on the walls, the cylinder and a rigid flag; do-nothing outlet (σn = 0,
        natural). With a solid: the flag clamped at its root, the mesh fixed on the channel's
        boundary and the cylinder."""
        s = self.dimless.scaled
        H, U = s["box"][1], s["inflow_mean_velocity"]
        V, _ = self.W.sub(0).collapse()
        self.inflow_profile = fem.Function(V)
        self.inflow_profile.interpolate(lambda x: np.vstack([
            1.5 * U * x[1] * (H - x[1]) / (H / 2) ** 2, np.zeros(x.shape[1])]))
        self.inflow = fem.Function(V)
        b = [self._bc("v", T.INLET, self.inflow)] + [self._bc("v", t) for t in (T.WALLS, T.CYLINDER)]
        if not self.solid:
            return b + [self._bc("v", T.FLAG)]                                 # rigid flag
        b += [self._bc(name, T.FLAG_ROOT) for name in ("v", "u")]             # clamped root
        b += [self._bc("u", t) for t in (T.INLET, T.OUTLET, T.WALLS, T.CYLINDER)]
        return b + self._pin_fluid_fields_in_the_solid(T.FLAG)

    def set_load(self, load: float) -> None:
        """Scale the loads (inflow, gravity) by `load`: the continuation parameter of a steady
        solve, the inflow ramp in time."""
        if self.inflow is not None:
            self.inflow.x.array[:] = load * self.inflow_profile.x.array
        if "load" in self.constants:
            self.constants["load"].value = load

    def inflow_ramp(self, t: float) -> float:
        """(1 − cos(π t/T))/2 for t < T (the channel's start-up; 1 without a ramp)."""
        T_ramp = self.dimless.scaled.get("inflow_ramp", 0.0)
        return 0.5 * (1 - math.cos(math.pi * t / T_ramp)) if t < T_ramp else 1.0

    def _layer_bcs(self):
        bc = self.scene["boundary"]
        b = []
        for name in ["v", "u"] if self.solid else ["v"]:       # u follows v's conditions
            # fluid: top no slip (or slip), sides slip (no normal velocity; the mesh slides)
            b += self._walls(name, T.FLUID_TOP, bc["top"] == "no_slip",
                             (T.FLUID_LEFT, T.FLUID_RIGHT, T.FLUID_FRONT, T.FLUID_BACK),
                             bc["sides"] == "no_slip" and name == "v")
        if not self.solid:
            b.append(self._bc("v", T.SURFACE))                # rigid wall: no slip
        else:
            for name in ("v", "u"):   # solid: bottom clamped or on rollers, sides on rollers
                b += self._walls(name, T.SOLID_BOTTOM, bc["bottom"] == "clamped",
                                 (T.SOLID_LEFT, T.SOLID_RIGHT, T.SOLID_FRONT, T.SOLID_BACK), False)
            b += self._pin_fluid_fields_in_the_solid(T.SURFACE)
        if not self.solid:
            # a closed box with rigid walls leaves p free up to a constant; with a deformable
            # wall the pressure level loads the solid and is determined: a gauge there would
            # drop one incompressibility equation (and break mirror symmetry)
            b.append(self._pressure_gauge())
        return b

    def _walls(self, name, cap, cap_all, sides, sides_all):
        """Conditions on a box's horizontal face `cap` (all components, or the normal y one)
        and on its vertical faces `sides` (x: left, right; z: front, back in 3D)."""
        b = [self._bc(name, cap) if cap_all else self._bc(name, cap, component=1)]
        faces = [(sides[0], 0), (sides[1], 0)]
        if self.mesh.geometry.dim == 3:
            faces += [(sides[2], 2), (sides[3], 2)]
        b += [self._bc(name, tag) if sides_all else self._bc(name, tag, component=axis)
              for tag, axis in faces]
        return b

    def _pin_fluid_fields_in_the_solid(self, interface_tag):
        """p, c, μ = 0 at the dofs of solid cells that are not on the interface (facets of
        `interface_tag`)."""
        tdim = self.mesh.topology.dim
        ct, ft = self.md.cell_tags, self.md.facet_tags
        solid_cells = ct.indices[ct.values == T.SOLID]
        interface = ft.indices[ft.values == interface_tag]
        for dim in (tdim, tdim - 1):  # dolfinx 0.9 asks for entity-to-cell connectivity
            self.mesh.topology.create_connectivity(dim, tdim)
        out = []
        for name in ("p", "c", "mu") if self.phase_field else ("p",):
            sub = self.W.sub(self._index[name])
            Vs, _ = sub.collapse()
            inside = fem.locate_dofs_topological((sub, Vs), tdim, solid_cells)
            on_surface = fem.locate_dofs_topological((sub, Vs), tdim - 1, interface)
            keep = ~np.isin(inside[1], on_surface[1])
            out.append(fem.dirichletbc(fem.Function(Vs), [inside[0][keep], inside[1][keep]], sub))
        return out

    def _pressure_gauge(self):
        """p = 0 at the box's top-right corner (the pressure of a closed box is free)."""
        box = self.md.spec.box
        sub = self.W.sub(1)
        Q, _ = sub.collapse()
        dofs = fem.locate_dofs_geometrical(
            (sub, Q), lambda x: np.isclose(x[0], box[0]) & np.isclose(x[1], box[1]))
        return fem.dirichletbc(fem.Function(Q), dofs, sub)

    # --- state -----------------------------------------------------------------------------------
    def set_initial_state(self) -> None:
        """At rest (v = 0, u = 0, zero rates); c the equilibrium profile around the droplet (a
        cap on the undeformed surface, or a free circle) or the tube's flat interface; μ
        consistent with c; p is found by the first solve."""
        self.ga.y_n.x.array[:] = 0.0
        self.ga.ydot_n.x.array[:] = 0.0
        if self.phase_field:
            Vc, dofs = self.W.sub(self._index["c"]).collapse()
            c0 = fem.Function(Vc)
            c0.interpolate(lambda x: interface_profile(self.signed_distance(x), self.dimless.Cn))
            self.ga.y_n.x.array[dofs] = c0.x.array
            _, mu_dofs = self.W.sub(self._index["mu"]).collapse()
            self.ga.y_n.x.array[mu_dofs] = self._chemical_potential_of(c0).x.array
        # the state satisfies its Dirichlet conditions from the start (c = 0 in the solid, not
        # the interpolated profile): the first step's change is then O(Δt) everywhere
        fem.petsc.set_bc(compat.petsc_vec(self.ga.y_n), self.bcs)
        self.ga.y_n.x.scatter_forward()
        self.ga.restore()
        self.ga.reset_tracked()

    def _chemical_potential_of(self, c0) -> fem.Function:
        """μ consistent with c0 on the fluid (the L2 solution of the μ equation, static wall
        term included, mesh at rest): the first Newton solve then starts from a balanced state
        instead of μ = 0 (3 iterations instead of 36 for a cap 30° off equilibrium)."""
        Vm, _ = self.W.sub(self._index["mu"]).collapse()
        mu, s = ufl.TrialFunction(Vm), ufl.TestFunction(Vm)
        k = self.constants
        ale = ALEMap.fixed(self.mesh, self.axisymmetric)
        F = phasefield.chemical_potential(c0, mu, s, ale, k["Cn"], self.dx_fluid)
        if self.scene.uses("wetting") and self.solid:
            F += self._solid_wall_term(c0, s, ale)
        elif self.scene.uses("wetting"):
            F += wetting.wetting(c0, s, k["cos_theta"], k["Cn"], self.ds(T.SURFACE),
                                 form=self.scene["wetting"]["form"], ale=ale)
        if self.solid:  # μ has no equation inside the solid: give it one (μ = 0 there)
            F += mu * s * self.dx(T.SOLID)
        problem = fem.petsc.LinearProblem(ufl.lhs(F), ufl.rhs(F), petsc_options={
            "ksp_type": "preonly", "pc_type": "lu", "pc_factor_mat_solver_type": "mumps"},
            **compat.jit_kwargs({"quadrature_degree": self.scene["numerics"]["quadrature_degree"]}))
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

    def set_time(self, t: float) -> None:
        """Time-dependent data at t (stepping.march calls it with t_{n+1}): the inflow ramp."""
        if self.inflow is not None:
            self.set_load(self.inflow_ramp(t))

    def step(self):
        """One time step from t_n to t_n + Δt (the inflow ramp at t_{n+1})."""
        self.set_time(self.ga.t + float(self.ga.dt.value))
        return self.ga.step(self.solver)

    def time_policy(self):
        """The scene's time stepping (fixed or adaptive), in dimensionless time."""
        return policy_from_numerics(self.scene["numerics"], self.dimless.time, self.error_scales())

    def error_scales(self) -> tuple:
        """The natural scale of each differential field, in the order of the mixed space, for
        the time-error norm (fibrotaxis.stepping.Adaptive), or None for a field not judged.

        With a phase field only c is judged (scale 1, its range): the droplet's motion is in c,
        and v and u are slaved to it on time scales far below the motion's, which
        generalized-α (ρ∞ < 1) damps instead of resolving: the velocity's start-up transient
        and the air's capillary oscillations (1e-8–1e-5 s; judging v held a Fig. 3 run at
        Δt ≈ 2e-8 s), the solid's elastic waves (period ~ thickness / shear-wave speed,
        ≈ 25 µs for Fig. 3; judging u held it at 1–7 µs while the ridge formed). Without a
        phase field v (velocity unit) and u (elastocapillary length ζ, or 1) are judged."""
        zeta = self.dimless.zeta
        slaved = self.phase_field
        scale = {"c": 1.0, "v": None if slaved else 1.0,
                 "u": None if slaved else (min(np.atleast_1d(zeta)) if zeta is not None else 1.0)}
        return tuple(scale[f.name] for f in self.fields if not f.algebraic)

    def solve_steady(self):
        """Newton on the steady residual from the last accepted state; accept it (y_n ← y), or
        restore y on failure. The rates stay zero."""
        if not self.steady:
            raise RuntimeError("solve_steady needs a scene with numerics.steady = true")
        self.ga.restore()
        result = self.solver.solve()
        result.converged = result.converged and bool(np.all(np.isfinite(self.y.x.array)))
        if result.converged:
            self.ga.y_n.x.array[:] = self.y.x.array
        else:
            self.ga.restore()
        return result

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
        return self.assemble(expr * (measure or self.dx))

    def assemble(self, form) -> float:
        """A scalar UFL form, summed over the ranks."""
        compiled = fem.form(form, **compat.jit_kwargs(
            {"quadrature_degree": self.scene["numerics"]["quadrature_degree"]}))
        return self.mesh.comm.allreduce(fem.assemble_scalar(compiled), op=MPI.SUM)

    def _state(self):
        """(Y, Yd, ALE map) of the last accepted state."""
        Y, Yd = ufl.split(self.ga.y_n), ufl.split(self.ga.ydot_n)
        return Y, Yd, self.ale_map(Y, Yd)

    def mass(self) -> float:
        """∫ c dx over the deformed fluid (J c dX; weighted by r when axisymmetric)."""
        Y, _, ale = self._state()
        return self.integral(Y[self._index["c"]] * ale.weight, self.dx_fluid)

    def centroid(self) -> np.ndarray:
        """Centroid of the liquid, ∫ x χ(c) dx / ∫ χ(c) dx with χ the liquid indicator
        (forms.phasefield.liquid_indicator: not c itself, whose dissolved part in the gas
        would drag the centroid toward the box centre), x = X + u the deformed position."""
        Y, _, ale = self._state()
        chi = phasefield.liquid_indicator(Y[self._index["c"]]) * ale.weight
        x = ufl.SpatialCoordinate(self.mesh)
        if self.solid:
            x = x + Y[self._index["u"]]
        volume = self.integral(chi, self.dx_fluid)
        return np.array([self.integral(x[i] * chi, self.dx_fluid) / volume
                         for i in range(self.mesh.geometry.dim)])

    def energy(self) -> dict:
        """Kinetic, capillary, wall and elastic energies (units ρU²R² in 2D, i.e. Oh² γR) and
        their total."""
        Y, _, ale = self._state()
        v = Y[0]
        out = {"kinetic": self.integral(0.5 * ufl.inner(v, v) * ale.weight, self.dx_fluid)}
        if self.phase_field:
            c = Y[self._index["c"]]
            Oh2, Cn = self.constants["Oh2"], self.constants["Cn"]
            out["capillary"] = self.integral(Oh2 * phasefield.free_energy_density(c, Cn, ale)
                                             * ale.weight, self.dx_fluid)
            if self.scene.uses("wetting"):
                gamma_w = Oh2 * wetting.wall_energy(c, self.constants["cos_theta"])
                if self.solid:
                    out["wall"] = self.integral((gamma_w * self._surface_stretch(Y))("+"),
                                                self.dS(T.SURFACE))
                else:
                    out["wall"] = self.integral(gamma_w, self.ds(T.SURFACE))
        if self.solid:
            u = Y[self._index["u"]]
            out["kinetic"] += self.integral(0.5 * self.constants["rho_s"] * ufl.inner(v, v),
                                            self.dx(T.SOLID))
            out["elastic"] = self.integral(self.material.strain_energy(deformation_gradient(u)),
                                           self.dx(T.SOLID))
        out["total"] = sum(out.values())
        return out

    def energy_rates(self) -> dict:
        """The terms of the energy law dE/dt = −dissipation + wall_source at the last accepted
        state (units of `energy` per unit dimensionless time):

          dissipation  ∫ 2η* |∇ₓˢv|² dx + (Oh²/Pe) ∫ |∇ₓμ|² dx   (viscous + diffusive)
          wall_source  Oh² ∫_Γ γ_w(c) ∂t(da)                       (the wall energy's change
                       by the stretching of the solid surface, which no force of the paper's
                       model balances; 0 on a rigid wall)
                       + Oh² ∫_Γ (3/2) Cn (q − q_w) ∂t c da            (the wall condition's
                       work beyond the wall energy's, q the scene's ∇c·n and q_w = 4/ε c(1−c)
                       cos θ: 0 for the static variational form, −(3/2) Cn D_w* ∫(∂t c)² for
                       the dynamic one on a wall at rest; the paper's |∇c| cos θ has no energy)

        The integrator's numerical damping is not in them: the budget's residual
        E(t₂) − E(t₁) + ∫(dissipation − wall_source) dt measures it (and the time error)."""
        Y, Yd, ale = self._state()
        v, k = Y[0], self.constants
        strain_rate = ufl.sym(ale.grad(v))
        viscosity = self._viscosity(Y)
        out = {"wall_source": 0.0}
        diffusive = 0.0
        if self.phase_field:
            mu = Y[self._index["mu"]]
            diffusive = k["Oh2"] / k["Pe"] * ufl.inner(ale.grad(mu), ale.grad(mu))
        viscous = 2 * viscosity * ufl.inner(strain_rate, strain_rate)
        if ale.radius is not None:
            viscous += 2 * viscosity * (v[1] / ale.radius) ** 2         # the hoop strain rate
        out["dissipation"] = self.integral((viscous + diffusive) * ale.weight, self.dx_fluid)
        if not self.scene.uses("wetting"):
            return out
        c, c_dot = Y[self._index["c"]], Yd[self._index["c"]]
        if self.scene["wetting"]["form"] != "variational" or self.scene["wetting"]["D_w"] > 0:
            out["wall_source"] += float(k["Oh2"].value) * self.assemble(
                self._wetting(c, c_dot, v, c_dot, ale, Y)
                - self._wetting(c, c_dot, v, c_dot, ale, Y, variational=True))
        if self.solid:
            out["wall_source"] += self.assemble(wetting.wall_stretch_work(
                c, v, deformation_gradient(Y[self._index["u"]]), ufl.FacetNormal(self.mesh),
                k["cos_theta"], k["Oh2"], self.dS(T.SURFACE)))
        return out

    def reaction(self, tags) -> np.ndarray:
        """The force the fluid exerts on the boundaries `tags` (per unit depth in 2D, units
        ρU²L): F·eᵢ = −R_f(φᵢ), the fluid's momentum residual at the last accepted state tested
        with φᵢ = eᵢ at the velocity nodes on those facets and 0 at all others. This is the
        traction consistent with the discrete weak form (more accurate than integrating σn,
        which needs the velocity's derivative at the wall); on a moving mesh it is written on
        the reference configuration like the residual itself."""
        tags = tuple(tags)
        if tags not in self._reactions:
            V, _ = self.W.sub(0).collapse()
            phi = fem.Function(V)
            Y, Yd, ale = self._state()
            form = fem.form(self._momentum(Y, Yd, ale, phi), **compat.jit_kwargs(
                {"quadrature_degree": self.scene["numerics"]["quadrature_degree"]}))
            # a node on those facets may be another rank's ghost without the facet: mark on
            # every rank that has the facet, add up into the owners, copy back to the ghosts
            marked = fem.Function(V)
            for tag in tags:
                marked.x.array.reshape(-1, V.dofmap.index_map_bs)[self.boundary_dofs("v", tag)] = 1.0
            vec = compat.petsc_vec(marked)
            vec.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            vec.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
            on_body = marked.x.array.reshape(-1, V.dofmap.index_map_bs)[:, 0] > 0
            self._reactions[tags] = (phi, form, on_body)
        phi, form, on_body = self._reactions[tags]
        d = self.mesh.geometry.dim
        force = np.zeros(d)
        for i in range(d):
            phi.x.array[:] = 0.0
            phi.x.array.reshape(-1, d)[on_body, i] = 1.0
            force[i] = -self.mesh.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)
        return force

    def point_value(self, name: str, point) -> np.ndarray:
        """A field's value at the node of its (collapsed) space at `point`, e.g. the flag's tip
        (a mesh vertex); the same on every rank."""
        f = self.field(name)
        V = f.function_space
        dofs = fem.locate_dofs_geometrical(
            V, lambda x: np.all([np.isclose(x[i], c) for i, c in enumerate(point)], axis=0))
        values = f.x.array.reshape(-1, V.dofmap.index_map_bs)
        found = [row for part in self.mesh.comm.allgather([values[j] for j in dofs]) for row in part]
        if not found:
            raise ValueError(f"no node of {name!r} at {tuple(point)}")
        return np.array(found[0])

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
