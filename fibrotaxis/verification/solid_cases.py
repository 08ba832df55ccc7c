"""The solid with exact or semi-analytical answers: the closed-form stress, homogeneous
uniaxial stretch against the 1D answer, a manufactured finite-strain solution, an oscillating
layer (the locking table and the stiff cases: `stiff`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem, mesh as dmesh
from mpi4py import MPI
from petsc4py import PETSc

from fibrotaxis import compat
from fibrotaxis.analysis.diagnostics import SolidBreakdown, solid_health
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.forms.solid import (FiberFamily, FiberReinforced, NeoHookean, first_piola,
                                    solid_momentum, stress_tangent)
from fibrotaxis.time.genalpha import GeneralizedAlpha
from fibrotaxis.solve import NewtonOptions, NewtonResult, NewtonSolver
from fibrotaxis.time.stepping import step

from fibrotaxis.verification.ode import TIGHT

__all__ = ["closed_form_P", "paper_P_star", "ufl_P_at", "StaticSolid", "uniaxial_semi_analytic",
           "uniaxial_fe", "manufactured_error", "uniaxial_fe_lateral_free", "linearised_moduli",
           "oscillating_layer_energy"]

def closed_form_P(F, kappa, mu, fibers=()):
    """P = μ J^(−2/d)(F − (1/d) tr C F^−T) + κ/2 (J² − 1) F^−T + Σ 4 k₁ (H−1) e^{k₂(H−1)²} F A
    (fibers in tension only), written out by hand with numpy."""
    F = np.asarray(F, dtype=float)
    d = F.shape[0]
    J, C, FinvT = np.linalg.det(F), F.T @ F, np.linalg.inv(F).T
    P = mu * J ** (-2 / d) * (F - np.trace(C) / d * FinvT) + kappa / 2 * (J**2 - 1) * FinvT
    for k1, k2, a in fibers:
        a = np.asarray(a, dtype=float)
        H = a @ C @ a
        if H > 1:
            P = P + 4 * k1 * (H - 1) * math.exp(k2 * (H - 1) ** 2) * F @ np.outer(a, a)
    return P


def paper_P_star(F, Oh, zeta, nu, rho_ratio, Upsilon, k2, a, printed=False):
    """The paper's dimensionless P* (stress in ρ₀ˢU²), rho_ratio = ρ₁/ρ₀ˢ.

    printed=True reproduces the text as printed: (1 + ν) in the volumetric coefficient where
    κ/(ρ₀ˢU²)/2 = Oh² (ρ₁/ρ₀ˢ) / (6 ζ (1 − 2ν)) is needed, and 4Υ/k₂ where the energy gives 4Υ."""
    F = np.asarray(F, dtype=float)
    d = F.shape[0]
    J, C = np.linalg.det(F), F.T @ F
    Cinv = np.linalg.inv(C)
    a = np.asarray(a, dtype=float)
    H = a @ C @ a
    base = Oh**2 * rho_ratio / zeta
    iso = base / (2 * (1 + nu)) * F @ (J ** (-2 / d) * (np.eye(d) - np.trace(C) / d * Cinv))
    vol = base / (6 * ((1 + nu) if printed else (1 - 2 * nu))) * (J**2 - 1) * F @ Cinv
    fib = (4 * Upsilon / (k2 if printed else 1.0)) * math.exp(k2 * (H - 1) ** 2) * (H - 1) \
        * F @ np.outer(a, a) if H > 1 else 0.0
    return iso + vol + fib


def ufl_P_at(F, material, dF=None) -> np.ndarray:
    """P = ∂W/∂F from UFL at one constant deformation gradient (assembled on a unit cell), or
    with `dF` its linearisation (∂P/∂F) : dF (`stress_tangent`)."""
    F = np.asarray(F, dtype=float)
    d = F.shape[0]
    m = dmesh.create_unit_square(MPI.COMM_SELF, 1, 1) if d == 2 else \
        dmesh.create_unit_cube(MPI.COMM_SELF, 1, 1, 1)
    Fc = fem.Constant(m, PETSc.ScalarType(F))
    P = first_piola(material(m), Fc) if dF is None else \
        stress_tangent(material(m), Fc, fem.Constant(m, PETSc.ScalarType(np.asarray(dF, dtype=float))))
    return np.array([[fem.assemble_scalar(fem.form(P[i, j] * ufl.dx)) for j in range(d)]
                     for i in range(d)])


# === solid: static solves ========================================================================

@dataclass
class StaticSolid:
    """A static hyperelastic problem on a unit square/cube: Div P + f = 0."""
    mesh: object
    degree: int
    material: object

    def __post_init__(self):
        d = self.mesh.topology.dim
        self.V = compat.function_space(self.mesh, "Lagrange", self.degree, (d,))
        self.u = fem.Function(self.V, name="u")
        self.w = ufl.TestFunction(self.V)

    def residual(self, body_force=None, traction=None, ds=None, quadrature_degree=None):
        dx = ufl.dx(metadata={"quadrature_degree": quadrature_degree}) if quadrature_degree else ufl.dx
        F = deformation_gradient(self.u)
        r = ufl.inner(first_piola(self.material, F), ufl.grad(self.w)) * dx
        if body_force is not None:
            r -= ufl.inner(body_force, self.w) * dx
        if traction is not None:
            r -= ufl.inner(traction, self.w) * ds
        return r

    def bc(self, where, value, component=None):
        """Dirichlet u (or u_component) = value(x) on the boundary facets where(x) is true."""
        fdim = self.mesh.topology.dim - 1
        facets = dmesh.locate_entities_boundary(self.mesh, fdim, where)
        if component is None:
            g = fem.Function(self.V)
            g.interpolate(value)
            return fem.dirichletbc(g, fem.locate_dofs_topological(self.V, fdim, facets))
        Vi, _ = self.V.sub(component).collapse()
        g = fem.Function(Vi)
        g.interpolate(value)
        dofs = fem.locate_dofs_topological((self.V.sub(component), Vi), fdim, facets)
        return fem.dirichletbc(g, dofs, self.V.sub(component))

    def solve(self, residual, bcs, options: NewtonOptions):
        """Newton from the current u; a failed solve leaves u as it was (never NaN).

        Returns (Newton result, the kept state's solid health, the health check's message or
        None). The check is of the state Newton reached, converged or not, and first of the
        Dirichlet data itself: a deformation imposed beyond the model's range (an overflowing
        fiber law, a collapsed element) is reported as such, whichever way the round-off of
        Newton iterations on it would go."""
        start = self.u.x.array.copy()
        solver = NewtonSolver(residual, self.u, bcs, options=options)
        error = self._breakdown(self._with_boundary_data(bcs), "the start: u with its Dirichlet data")
        result = solver.solve() if error is None else NewtonResult(
            converged=False, iterations=0, reason="imposed state out of range", residuals={},
            initial_residuals={})
        if error is None and np.all(np.isfinite(self.u.x.array)):
            error = self._breakdown(self.u, "the state Newton reached")
        if not result.converged or not np.all(np.isfinite(self.u.x.array)):
            result.converged = False
            self.u.x.array[:] = start
        return result, solid_health(self.u, self.material), error


    def _with_boundary_data(self, bcs) -> fem.Function:
        """u with the Dirichlet values set at their dofs."""
        lifted = fem.Function(self.V)
        lifted.x.array[:] = self.u.x.array
        fem.petsc.set_bc(compat.petsc_vec(lifted), bcs)
        return lifted

    def _breakdown(self, u, which: str) -> str | None:
        """The solid-health check's message for the state u (named `which`), None when it is in
        range."""
        try:
            solid_health(u, self.material).check()
        except SolidBreakdown as err:
            return f"{err} (at {which})"
        return None


def _everywhere(x):
    return np.full(x.shape[1], True)


def _affine(G):
    """x ↦ G x (2D), for interpolation."""
    return lambda x: np.vstack([G[0, 0] * x[0] + G[0, 1] * x[1], G[1, 0] * x[0] + G[1, 1] * x[1]])


def uniaxial_semi_analytic(lam, kappa, mu, fibers, d=2):
    """Uniaxial stress along x at stretch λ: F = [[λ, a], [0, b]] (rotation fixed by F21 = 0,
    and F_zz = c in 3D) with all stress components but P11 zero. Returns (F, P)."""
    from scipy.optimize import fsolve

    def F_of(z):
        F = np.eye(d)
        F[0, 0], F[0, 1], F[1, 1] = lam, z[0], z[1]
        if d == 3:
            F[2, 2] = z[2]
        return F

    def lateral(z):
        P = closed_form_P(F_of(z), kappa, mu, fibers)
        return [P[0, 1], P[1, 1]] + ([P[2, 2]] if d == 3 else [])

    z0 = [0.0, 1.0 / math.sqrt(lam)] + ([1.0 / math.sqrt(lam)] if d == 3 else [])
    z = fsolve(lateral, z0, xtol=1e-13)
    F = F_of(z)
    P = closed_form_P(F, kappa, mu, fibers)
    if np.abs(lateral(z)).max() > 1e-12 * abs(P[0, 0]) + 1e-15 * (kappa + mu):
        raise RuntimeError(f"uniaxial semi-analytical solve failed at stretch {lam}")
    return F, P


def _material(kappa, mu, fibers, delta=0.0):
    return FiberReinforced(NeoHookean(kappa=kappa, mu=mu),
                           tuple(FiberFamily(k1, k2, list(a), delta) for k1, k2, a in fibers))


def uniaxial_fe(lam, kappa, mu, fibers, n=2, degree=1):
    """Homogeneous stretch of the unit square, u = (F − I) X on its boundary with the
    semi-analytical F: returns (FE traction on the right edge, on the top edge, semi-analytical
    P11, max |u_h − u_exact| at the nodes)."""
    F, P = uniaxial_semi_analytic(lam, kappa, mu, fibers)
    m = dmesh.create_unit_square(MPI.COMM_SELF, n, n, dmesh.CellType.triangle)
    prob = StaticSolid(m, degree, _material(kappa, mu, fibers))
    exact = _affine(F - np.eye(2))
    bc = prob.bc(_everywhere, exact)
    result, _, _ = prob.solve(prob.residual(), [bc], NewtonOptions(**TIGHT, prefix="uni_"))
    if not result.converged:
        raise RuntimeError(f"uniaxial FE solve: {result.reason}")
    u_ex = fem.Function(prob.V)
    u_ex.interpolate(exact)
    facets = dmesh.locate_entities_boundary(m, 1, lambda x: np.isclose(x[0], 1.0) | np.isclose(x[1], 1.0))
    marker = np.where(np.isclose(compat.entity_coordinates(m, 1, facets)[:, :, 0], 1.0).all(axis=1), 1, 2)
    order = np.argsort(facets)
    tags = dmesh.meshtags(m, 1, facets[order].astype(np.int32), marker[order].astype(np.int32))
    ds = ufl.Measure("ds", domain=m, subdomain_data=tags)
    Ph = first_piola(prob.material, deformation_gradient(prob.u))
    right = fem.assemble_scalar(fem.form(Ph[0, 0] * ds(1)))
    top = max(abs(fem.assemble_scalar(fem.form(Ph[i, 1] * ds(2)))) for i in range(2))
    return right, top, P[0, 0], float(np.abs(prob.u.x.array - u_ex.x.array).max())


def manufactured_error(n: int, degree: int, comm=MPI.COMM_SELF) -> float:
    """L2 error of a manufactured finite-strain solution with fibers (β = 30°) in tension
    everywhere: a 20 % stretch along them plus a smooth perturbation. (Where fibers switch on,
    H = 1, the body force jumps and the solution is not smooth enough for P2's third order.)"""
    m = dmesh.create_unit_square(comm, n, n)
    a = (math.cos(math.pi / 6), math.sin(math.pi / 6))
    material = _material(5.0 / 3.0, 1.0, [(2.0, 2.0, a)])
    prob = StaticSolid(m, degree, material)
    x = ufl.SpatialCoordinate(m)
    av = ufl.as_vector(a)
    u_exact = 0.2 * ufl.inner(av, x) * av + 0.05 * ufl.as_vector(
        [ufl.sin(ufl.pi * x[0]) * ufl.cos(ufl.pi * x[1]), x[0] ** 2 * ufl.sin(ufl.pi * x[1])])
    f = -ufl.div(first_piola(material, deformation_gradient(u_exact)))
    ex = fem.Function(prob.V)
    compat.interpolate_expression(ex, u_exact)
    fdim = 1
    facets = dmesh.locate_entities_boundary(m, fdim, _everywhere)
    bc = fem.dirichletbc(ex, fem.locate_dofs_topological(prob.V, fdim, facets))
    prob.u.x.array[:] = ex.x.array  # start near the answer: this checks the discretisation
    result, _, _ = prob.solve(prob.residual(f, quadrature_degree=2 * degree + 6), [bc],
                           NewtonOptions(**TIGHT, prefix="mms_"))
    if not result.converged:
        raise RuntimeError(f"manufactured solve: {result.reason}")
    e = prob.u - u_exact
    err2 = fem.assemble_scalar(fem.form(ufl.inner(e, e) * ufl.dx(metadata={"quadrature_degree": 2 * degree + 6})))
    return math.sqrt(comm.allreduce(err2, op=MPI.SUM))


def uniaxial_fe_lateral_free(lam, kappa, mu, fibers, n=4, degree=1):
    """Stretch along x with rollers (u_x = 0 on the left, u_y = 0 at the bottom, u_x = λ − 1 on the
    right, top free): for fibers along x or y the answer is homogeneous. Returns (FE reaction on
    the right edge, FE lateral stretch F22, semi-analytical P11, semi-analytical F22)."""
    F, P = uniaxial_semi_analytic(lam, kappa, mu, fibers)
    m = dmesh.create_unit_square(MPI.COMM_SELF, n, n)
    prob = StaticSolid(m, degree, _material(kappa, mu, fibers))
    bcs = [prob.bc(lambda x: np.isclose(x[0], 0.0), lambda x: np.zeros(x.shape[1]), 0),
           prob.bc(lambda x: np.isclose(x[1], 0.0), lambda x: np.zeros(x.shape[1]), 1),
           prob.bc(lambda x: np.isclose(x[0], 1.0), lambda x: np.full(x.shape[1], lam - 1), 0)]
    result, _, _ = prob.solve(prob.residual(), bcs, NewtonOptions(**TIGHT, prefix="unilat_"))
    if not result.converged:
        raise RuntimeError(f"uniaxial FE solve: {result.reason}")
    right = dmesh.locate_entities_boundary(m, 1, lambda x: np.isclose(x[0], 1.0))
    tags = dmesh.meshtags(m, 1, np.sort(right).astype(np.int32), np.ones(len(right), np.int32))
    ds = ufl.Measure("ds", domain=m, subdomain_data=tags)
    Fh = deformation_gradient(prob.u)
    reaction = fem.assemble_scalar(fem.form(first_piola(prob.material, Fh)[0, 0] * ds(1)))
    F22 = fem.assemble_scalar(fem.form(Fh[1, 1] * ufl.dx))
    return reaction, F22, P[0, 0], F[1, 1]


def linearised_moduli(kappa, mu, d, fibers=(), strain=1e-6):
    """(Young's modulus, Poisson's ratio) of the model in uniaxial stress at a tiny stretch."""
    F, P = uniaxial_semi_analytic(1 + strain, kappa, mu, fibers, d=d)
    return P[0, 0] / strain, -(F[1, 1] - 1) / strain


def oscillating_layer_energy(rho_inf, dt, steps, n=4, degree=2, amplitude=0.05, fibers=True,
                             delta=0.0):
    """A square clamped at the bottom, set moving by an initial velocity, no load: the total
    energy (kinetic + elastic) after each step divided by the initial one."""
    m = dmesh.create_unit_square(MPI.COMM_SELF, n, n)
    W = compat.mixed_space(m, [("Lagrange", degree, (2,)), ("Lagrange", degree, (2,))])
    y = fem.Function(W)
    ga = GeneralizedAlpha(y, dt, rho_inf)
    material = _material(5.0 / 3.0, 1.0, [(1.0, 2.0, (0.5, math.sqrt(3) / 2))] if fibers else [],
                         delta)
    w, psi = ufl.TestFunctions(W)
    residual = ga.residual(lambda Y, Yd: solid_momentum(Y[0], Y[1], Yd[0], Yd[1], w, psi,
                                                        material, 1.0, ufl.dx))
    bottom = dmesh.locate_entities_boundary(m, 1, lambda x: np.isclose(x[1], 0.0))
    bcs = []
    for i in range(2):
        Vi, _ = W.sub(i).collapse()
        zero = fem.Function(Vi)
        bcs.append(fem.dirichletbc(zero, fem.locate_dofs_topological((W.sub(i), Vi), 1, bottom),
                                   W.sub(i)))
    # initial velocity: a sway of the top, zero at the clamped bottom
    V1, dofs1 = W.sub(1).collapse()
    v0 = fem.Function(V1)
    v0.interpolate(lambda x: np.vstack([amplitude * x[1] ** 2, 0.5 * amplitude * x[0] * x[1]]))
    ga.y_n.x.array[dofs1] = v0.x.array
    ga.ydot_n.x.array[W.sub(0).collapse()[1]] = v0.x.array  # consistent rates: du/dt = v, dv/dt = 0
    ga.restore()
    solver = NewtonSolver(residual, y, bcs, options=NewtonOptions(**TIGHT, prefix="layer_"))
    u, v = ufl.split(ga.y_n)
    energy = fem.form((0.5 * ufl.inner(v, v) + material.strain_energy(deformation_gradient(u))
                       - material.strain_energy(ufl.Identity(2))) * ufl.dx)
    e0 = fem.assemble_scalar(energy)
    out = []
    for _ in range(steps):
        result = step(ga, solver)
        if not result.converged:
            raise RuntimeError(f"oscillating layer step did not converge: {result}")
        out.append(fem.assemble_scalar(energy) / e0)
    return np.array(out)
