"""The solid's hard cases: P1/P2 locking as ν → 1/2 under a ridge load, and the stiff and
extreme deformations (large fiber exponents, near-collapse) with their Newton counts and how
each run ends."""

from __future__ import annotations

import math

import numpy as np
import ufl
from dolfinx import mesh as dmesh
from mpi4py import MPI

from fibrotaxis.forms.solid import bulk_shear_from_E_nu
from fibrotaxis.solve import NewtonOptions

from fibrotaxis.verification.ode import TIGHT
from fibrotaxis.verification.solid_cases import StaticSolid, _affine, _everywhere, _material

__all__ = ["ridge_load", "homogeneous_deformation", "stiff_cases", "locking_table"]


def _from_rest(max_it: int, prefix: str) -> NewtonOptions:
    """Newton for a static solve from the undeformed state under the whole load: backtracking
    throughout (full steps invert cells here; the counts of these cases are bt's)."""
    options = NewtonOptions(**TIGHT, max_it=max_it, prefix=prefix, fallback_linesearch=None)
    options.petsc["snes_linesearch_type"] = "bt"
    return options


def _status(result, health_error=None) -> str:
    if health_error is not None:
        return f"stopped: {health_error}"
    return "converged" if result.converged else f"failed cleanly: {result.reason}"


def ridge_load(nu=0.25, degree=2, n=16, k1=0.0, k2=1.0, beta_deg=30.0, delta=0.0, load=0.5,
               width=0.05, max_it=50):
    """A unit square clamped at the bottom, pulled up at the middle of its top by a Gaussian
    traction (a wetting ridge in miniature); μ = 1. Returns (u_y at the top centre, Newton
    result, health, the error raised by the health check or None)."""
    kappa, mu = bulk_shear_from_E_nu(2 * (1 + nu), nu)  # μ = 1
    a = (math.cos(math.radians(beta_deg)), math.sin(math.radians(beta_deg)))
    m = dmesh.create_unit_square(MPI.COMM_SELF, n, n)
    prob = StaticSolid(m, degree, _material(kappa, mu, [(k1, k2, a)] if k1 else [], delta))
    bc = prob.bc(lambda x: np.isclose(x[1], 0.0), lambda x: np.zeros((2, x.shape[1])))
    top = dmesh.locate_entities_boundary(m, 1, lambda x: np.isclose(x[1], 1.0))
    tags = dmesh.meshtags(m, 1, np.sort(top).astype(np.int32), np.ones(len(top), np.int32))
    x = ufl.SpatialCoordinate(m)
    t = ufl.as_vector([0.0, load / (width * math.sqrt(math.pi)) * ufl.exp(-((x[0] - 0.5) / width) ** 2)])
    residual = prob.residual(traction=t, ds=ufl.Measure("ds", domain=m, subdomain_data=tags)(1),
                             quadrature_degree=2 * degree + 2)
    result, health, error = prob.solve(residual, [bc], _from_rest(max_it, "ridge_"))
    top_dof = np.flatnonzero(np.isclose(prob.V.tabulate_dof_coordinates()[:, 0], 0.5)
                             & np.isclose(prob.V.tabulate_dof_coordinates()[:, 1], 1.0))
    uy = float(prob.u.x.array[2 * top_dof[0] + 1]) if top_dof.size else float("nan")
    return uy, result, health, error


def homogeneous_deformation(F, kappa=5.0 / 3.0, mu=1.0, fibers=(), n=2):
    """Impose u = (F − I) X on the unit square's boundary: (Newton result, health, error)."""
    m = dmesh.create_unit_square(MPI.COMM_SELF, n, n)
    prob = StaticSolid(m, 1, _material(kappa, mu, fibers))
    G = np.asarray(F) - np.eye(2)
    bc = prob.bc(_everywhere, _affine(G))
    return prob.solve(prob.residual(), [bc], _from_rest(50, "homog_"))


def stiff_cases() -> list[dict]:
    """The extreme cases of the solid, each with its outcome (never a NaN passed on as a result)."""
    rows = []
    along = [(500.0, 50.0, (1.0, 0.0))]  # k1 = 500 mu (1 MPa on a 5 kPa matrix), k2 = 50
    # 2.2: k2 (H - 1)^2 = 737 > 709, beyond double precision's exp; 3.2: far beyond
    for lam in (1.1, 1.3, 2.2, 3.2):
        result, health, error = homogeneous_deformation(np.diag([lam, 1.0]), fibers=along)
        rows.append(dict(case=f"k1 = 500 mu, k2 = 50, stretch {lam} along fibers",
                         newton=result.iterations, status=_status(result, error),
                         exponent=health.max_fiber_exponent, min_J=health.min_J))
    result, health, error = homogeneous_deformation(np.diag([0.03, 0.03]))
    rows.append(dict(case="compression to det F = 9e-4", newton=result.iterations,
                     status=_status(result, error), exponent=0.0, min_J=health.min_J))
    result, health, error = homogeneous_deformation(np.diag([-0.2, 1.0]))
    rows.append(dict(case="inverted (det F < 0) imposed", newton=result.iterations,
                     status=_status(result, error), exponent=0.0, min_J=health.min_J))
    for k1, k2 in ((44.0, 10.0), (500.0, 50.0)):
        for delta in (0.0, 0.01, 0.05):
            uy, result, health, error = ridge_load(k1=k1, k2=k2, delta=delta, load=0.5)
            rows.append(dict(case=f"ridge load, k1 = {k1:g} mu, k2 = {k2:g}, 30 deg, switch "
                                  f"delta = {delta:g}", newton=result.iterations,
                             status=_status(result, error), exponent=health.max_fiber_exponent,
                             min_J=health.min_J, uy=uy))
    return rows


def locking_table(n=8, reference_n=64) -> list[dict]:
    """Ridge load at nu = 0.25 and 0.499: u_y at the top centre, P1 and P2 on an n x n mesh,
    against P2 on reference_n x reference_n. P1 triangles lock as nu -> 1/2; P2 does not."""
    rows = []
    for nu in (0.25, 0.499):
        ref = ridge_load(nu=nu, degree=2, n=reference_n, load=0.05)[0]
        for degree in (1, 2):
            uy = ridge_load(nu=nu, degree=degree, n=n, load=0.05)[0]
            rows.append(dict(nu=nu, degree=degree, n=n, uy=uy, reference=ref,
                             error=abs(uy - ref) / abs(ref)))
    return rows
