"""Diagnostics: read the state, never change it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from . import compat
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.forms.solid import EXP_MAX

__all__ = ["SolidHealth", "solid_health", "SolidBreakdown", "J_MIN", "level_set_points",
           "fit_circle", "contact_angle", "crossings_along"]

#: a state with det F below this is treated as collapsed: W_vol's ln J is beyond any physical
#: meaning and the next Newton step may cross J = 0
J_MIN = 1e-3


class SolidBreakdown(RuntimeError):
    """The solid left the model's range: a collapsed element or an overflowing fiber law."""


@dataclass(frozen=True)
class SolidHealth:
    min_J: float
    max_fiber_exponent: float   # max over families of k2 <H - 1>^2

    def check(self) -> None:
        """Raise SolidBreakdown with the reason and the allowed range."""
        if not self.min_J > J_MIN:
            raise SolidBreakdown(f"the solid collapsed: min det F = {self.min_J:.3g} "
                                 f"(must stay > {J_MIN:g}); reduce the load or the time step")
        if not self.max_fiber_exponent < EXP_MAX:
            raise SolidBreakdown(f"fiber law overflow: k2 <H-1>^2 reached {self.max_fiber_exponent:.4g}"
                                 f" (exp is exact only below {EXP_MAX:g}); lower k2 or the stretch")


def _extrema(expr, mesh, degree: int) -> tuple[float, float]:
    """Global min and max of a UFL expression, sampled at the nodes of a DG(degree) space."""
    V = compat.function_space(mesh, "DG", degree)
    f = fem.Function(V)
    compat.interpolate_expression(f, expr)
    owned = f.x.array[: V.dofmap.index_map.size_local]
    comm = mesh.comm
    return comm.allreduce(owned.min(), op=MPI.MIN), comm.allreduce(owned.max(), op=MPI.MAX)


def solid_health(u, material) -> SolidHealth:
    """min det F and the largest fiber exponent, at the nodes of the DG space in which det F of
    the displacement's polynomial degree k is exact (degree d (k − 1))."""
    mesh = u.function_space.mesh
    d, k = mesh.topology.dim, compat.element_degree(u.function_space)
    F = deformation_gradient(u)
    degree = d * (k - 1)
    min_J = _extrema(ufl.det(F), mesh, degree)[0]
    exponents = [_extrema(f.exponent(F), mesh, 2 * (k - 1))[1] for f in material.fibers]
    return SolidHealth(min_J=min_J, max_fiber_exponent=max(exponents, default=0.0))


# --- the phase field's interface ------------------------------------------------------------------

def level_set_points(c, level: float = 0.5) -> np.ndarray:
    """Points where a P1 field crosses `level`: on every mesh edge whose end values straddle
    it, the linear interpolant's zero (exact for P1). Gathered on every rank, shape (n, gdim)."""
    V = c.function_space
    mesh = V.mesh
    gdim = mesh.geometry.dim
    x = V.tabulate_dof_coordinates()[:, :gdim]
    values = c.x.array
    n_cells = mesh.topology.index_map(mesh.topology.dim).size_local
    cells = compat.cell_dofs(V, n_cells)
    k = cells.shape[1]
    edges = np.vstack([cells[:, [i, j]] for i in range(k) for j in range(i + 1, k)])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    a, b = values[edges[:, 0]] - level, values[edges[:, 1]] - level
    cut = a * b < 0
    t = (a[cut] / (a[cut] - b[cut]))[:, None]
    local = x[edges[cut, 0]] + t * (x[edges[cut, 1]] - x[edges[cut, 0]])
    points = np.vstack(mesh.comm.allgather(local))
    return np.unique(np.round(points, 12), axis=0)


def fit_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle (Kåsa): |x|² = 2 a·x + k; returns (centre, radius)."""
    A = np.column_stack([2 * points, np.ones(len(points))])
    sol, *_ = np.linalg.lstsq(A, (points**2).sum(axis=1), rcond=None)
    centre = sol[:-1]
    return centre, float(np.sqrt(sol[-1] + centre @ centre))


def contact_angle(points: np.ndarray, y_wall: float, exclude: float) -> tuple[float, np.ndarray, float]:
    """Contact angle [deg] of a droplet on the wall y = y_wall from a circle fitted to its
    c = 1/2 contour above y_wall + exclude (the diffuse contact-line region is left out):
    cos θ = (y_wall − y_centre) / radius, θ measured in the liquid."""
    above = points[points[:, 1] > y_wall + exclude]
    if len(above) < 5:
        raise ValueError(f"only {len(above)} contour points above the wall: lower `exclude`")
    centre, radius = fit_circle(above)
    cos_theta = np.clip((y_wall - centre[1]) / radius, -1.0, 1.0)
    return float(np.degrees(np.arccos(cos_theta))), centre, radius


def crossings_along(c, tag_dofs: np.ndarray, axis: int = 0, level: float = 0.5) -> list[float]:
    """Coordinates (along `axis`) where a P1 field crosses `level` on a straight boundary line,
    given the dofs on that line (sorted by position; gathered on every rank)."""
    V = c.function_space
    x = V.tabulate_dof_coordinates()[tag_dofs, axis]
    local = np.column_stack([x, c.x.array[tag_dofs]])
    data = np.vstack(V.mesh.comm.allgather(local))
    data = np.unique(np.round(data, 14), axis=0)
    data = data[np.argsort(data[:, 0])]
    s, v = data[:, 0], data[:, 1] - level
    i = np.flatnonzero(v[:-1] * v[1:] < 0)
    return list(s[i] + v[i] / (v[i] - v[i + 1]) * (s[i + 1] - s[i]))
