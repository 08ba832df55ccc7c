"""Diagnostics: read the state, never change it."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.forms.solid import EXP_MAX
from fibrotaxis.time.guards import J_MIN

__all__ = ["SolidHealth", "solid_health", "RidgeTips", "SolidBreakdown", "J_MIN",
           "level_set_points", "on_plane", "fit_circle", "contact_angle", "crossings_along", "surface_profile", "apparent_angles"]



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


class RidgeTips:
    """The solid at the ridge tips: the largest fiber strain H − 1 (over the families; 0
    without fibers) and the largest |∇u| in the solid (its cells `solid_cells`) within a radius
    of given surface points (reference coordinates), at the nodes of the DG space in which
    both are exact for the displacement's degree k (degree 2 (k − 1)). The expressions are
    compiled once, on the displacement's space `V_u`."""

    def __init__(self, V_u, material, solid_cells, y_surface: float):
        mesh = V_u.mesh
        V = compat.function_space(mesh, "DG", 2 * (compat.element_degree(V_u) - 1))
        self.u = fem.Function(V_u)
        F = deformation_gradient(self.u)
        grad = F - ufl.Identity(F.ufl_shape[0])
        exprs = {"grad": ufl.sqrt(ufl.inner(grad, grad))}
        if material.fibers:
            strain = material.fibers[0].stretch_invariant(F) - 1
            for f in material.fibers[1:]:
                strain = ufl.max_value(strain, f.stretch_invariant(F) - 1)
            exprs["strain"] = ufl.max_value(strain, 0.0)
        self.expressions = {k: compat.expression(e, V) for k, e in exprs.items()}
        self.values = {k: fem.Function(V) for k in exprs}
        self.n = V.dofmap.index_map.size_local
        self.x = V.tabulate_dof_coordinates()[:self.n]
        cells = mesh.topology.index_map(mesh.topology.dim)
        dofs = compat.cell_dofs(V, cells.size_local + cells.num_ghosts)[solid_cells].ravel()
        self.solid = np.zeros(self.n, dtype=bool)
        self.solid[dofs[dofs < self.n]] = True
        self.y_surface, self.comm = y_surface, mesh.comm

    def __call__(self, u, xs, radius: float) -> list[tuple[float, float]]:
        """(H − 1, |∇u|) at each point of `xs` for the displacement u (on `V_u`)."""
        self.u.x.array[:] = u.x.array
        for name, f in self.values.items():
            f.interpolate(self.expressions[name])

        def largest(name, near):
            if name not in self.values:
                return 0.0
            local = self.values[name].x.array[:self.n][near].max(initial=0.0)
            return self.comm.allreduce(float(local), op=MPI.MAX)

        out = []
        for x in xs:
            near = self.solid & (np.hypot(self.x[:, 0] - x, self.x[:, 1] - self.y_surface)
                                 <= radius)
            out.append((largest("strain", near), largest("grad", near)))
        return out


# --- the phase field's interface ------------------------------------------------------------------

def level_set_points(c, level: float = 0.5, displacement=None, plane=None) -> np.ndarray:
    """Points where a P1 field crosses `level` (a field of higher degree: its P1 interpolant):
    on every mesh edge whose end values straddle it, the linear interpolant's zero. With a P1
    vector `displacement` on the same dof layout, the deformed points. With `plane` = (axis,
    value), only on the edges that lie in that plane of the reference mesh (a section through
    nodes), and without that coordinate. Gathered on every rank, shape (n, gdim) (gdim - 1
    with `plane`)."""
    if compat.element_degree(c.function_space) > 1:   # its P1 interpolant
        c1 = fem.Function(compat.function_space(c.function_space.mesh, "Lagrange", 1))
        c1.interpolate(c)
        c = c1
    V = c.function_space
    mesh = V.mesh
    gdim = mesh.geometry.dim
    X = x = V.tabulate_dof_coordinates()[:, :gdim]
    if displacement is not None:
        n_cells = mesh.topology.index_map(mesh.topology.dim).size_local
        if not np.array_equal(compat.cell_dofs(displacement.function_space, n_cells),
                              compat.cell_dofs(V, n_cells)):
            raise ValueError("the displacement must share the P1 dof layout of c")
        x = x + displacement.x.array.reshape(-1, gdim)[: len(x)]
    values = c.x.array
    n_cells = mesh.topology.index_map(mesh.topology.dim).size_local
    cells = compat.cell_dofs(V, n_cells)
    k = cells.shape[1]
    edges = np.vstack([cells[:, [i, j]] for i in range(k) for j in range(i + 1, k)])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    a, b = values[edges[:, 0]] - level, values[edges[:, 1]] - level
    cut = a * b < 0
    if plane is not None:
        on = on_plane(X, *plane)
        cut &= on[edges[:, 0]] & on[edges[:, 1]]
    t = (a[cut] / (a[cut] - b[cut]))[:, None]
    local = x[edges[cut, 0]] + t * (x[edges[cut, 1]] - x[edges[cut, 0]])
    if plane is not None:
        local = np.delete(local, plane[0], axis=1)
    points = np.vstack(mesh.comm.allgather(local))
    return np.unique(np.round(points, 12), axis=0)


def on_plane(x: np.ndarray, axis: int, value: float) -> np.ndarray:
    """Which of the points x (rows) lie on the plane x[axis] = value (mesh nodes placed there:
    to round-off of the coordinates' scale)."""
    return np.abs(x[:, axis] - value) <= 1e-10 * max(1.0, abs(value))


def fit_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle (Kåsa): |x|² = 2 a·x + k; returns (centre, radius)."""
    A = np.column_stack([2 * points, np.ones(len(points))])
    sol, *_ = np.linalg.lstsq(A, (points**2).sum(axis=1), rcond=None)
    centre = sol[:-1]
    return centre, float(np.sqrt(sol[-1] + centre @ centre))


def contact_angle(points: np.ndarray, y_wall: float, exclude: float) -> tuple[float, np.ndarray, float]:
    """Contact angle [deg] of a droplet on the wall y = y_wall, θ measured in the liquid.

    Method: a least-squares circle (:func:`fit_circle`) through the c = 1/2 contour points
    above y_wall + exclude (the diffuse contact-line region is left out; `exclude` = ε), and
    θ the angle at which that circle meets the wall: cos θ = (y_wall − y_centre) / radius (the
    macroscopic angle; the tangent of the fitted circle at its intersection with the wall).
    Its accuracy on exact caps and its sensitivity to `exclude`: docs/verification.md."""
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


# --- the solid surface and the triple points (coupled runs) --------------------------------------

def surface_profile(u, surface_dofs: np.ndarray, y_surface: float) -> np.ndarray:
    """Deformed solid surface sampled at the P2 nodes of u on it: rows (X, x, y, u_y) sorted by
    X (reference x), gathered on every rank."""
    V = u.function_space
    X = V.tabulate_dof_coordinates()[surface_dofs]
    d = V.mesh.geometry.dim
    values = u.x.array.reshape(-1, d)[surface_dofs]
    local = np.column_stack([X[:, 0], X[:, 0] + values[:, 0], y_surface + values[:, 1], values[:, 1]])
    rows = np.vstack(V.mesh.comm.allgather(local))
    rows = np.unique(np.round(rows, 13), axis=0)
    return rows[np.argsort(rows[:, 0])]


def apparent_angles(points: np.ndarray, profile: np.ndarray, contact_x: tuple[float, float],
                    exclude: float) -> tuple[float, float, np.ndarray, float]:
    """Apparent contact angles (α_L, α_R) [deg] on a deformed surface.

    A circle is fitted to the deformed c = 1/2 contour above the ridges (points higher than
    `exclude` above the highest surface point between the contact lines); at each triple point
    (deformed x of the contact line, surface height there) the angle between the circle's
    tangent and the local surface tangent, measured through the liquid."""
    xs, ys = profile[:, 1], profile[:, 2]
    (xl, xr) = contact_x
    top = ys[(xs >= xl) & (xs <= xr)].max() if np.any((xs >= xl) & (xs <= xr)) else ys.max()
    centre, radius = fit_circle(points[points[:, 1] > top + exclude])
    slope = np.gradient(ys, xs)
    out = []
    for x_cl, side in ((xl, -1.0), (xr, 1.0)):
        y_s = np.interp(x_cl, xs, ys)
        phi = math.atan(np.interp(x_cl, xs, slope))
        sin_b = np.clip((y_s - centre[1]) / radius, -1.0, 1.0)
        cos_b = side * math.sqrt(1.0 - sin_b**2)
        tangent = np.array([-sin_b, cos_b]) * side          # along the interface, upwards
        into_liquid = -side * np.array([math.cos(phi), math.sin(phi)])
        out.append(math.degrees(math.acos(np.clip(tangent @ into_liquid, -1.0, 1.0))))
    return out[0], out[1], centre, radius


def facet_size_near(mesh, facet_tags, tag: int, xs, radius: float) -> float:
    """Largest length (2D) / diameter (3D) of the `tag` facets whose midpoint lies within
    `radius` of one of the x positions `xs` (e.g. the contact lines), over all ranks; nan if none."""
    facets = facet_tags.indices[facet_tags.values == tag]
    coords = compat.entity_coordinates(mesh, mesh.topology.dim - 1, facets)
    mid = coords.mean(axis=1)
    size = np.linalg.norm(coords[:, :, None, :] - coords[:, None, :, :], axis=-1).max(axis=(1, 2))
    near = np.zeros(len(facets), dtype=bool)
    for x in xs:
        near |= np.abs(mid[:, 0] - x) < radius
    local = size[near].max() if near.any() else -1.0
    h = mesh.comm.allreduce(local, op=MPI.MAX)
    return float(h) if h >= 0 else float("nan")


def energy_budget(t, energy, dissipation, source) -> dict:
    """The energy law dE/dt = −D + S integrated over a run's samples (trapezoidal rule):
    `dissipated` ∫D dt, `source_work` ∫S dt and the `residual` E(t_end) − E(t_0) + ∫(D − S) dt,
    what neither explains (the integrator's damping, the time error, a force that is not the
    variation of the energy). Arrays of equal length, in consistent units."""
    t, E, D, S = (np.asarray(a, dtype=float) for a in (t, energy, dissipation, source))
    dt = np.diff(t)
    dissipated = float(np.sum(0.5 * (D[1:] + D[:-1]) * dt))
    work = float(np.sum(0.5 * (S[1:] + S[:-1]) * dt))
    return {"dissipated": dissipated, "source_work": work,
            "residual": float(E[-1] - E[0] + dissipated - work)}


def oscillation(t, q, periods: int = 2) -> dict:
    """Turek & Hron's `mean ± amplitude [frequency]` of a periodic signal q(t) over its last
    `periods` periods: mean ½(max + min), amplitude ½(max − min), frequency from the first
    and last upward crossings of the mean (linear between samples). Raises ValueError when the
    series holds fewer periods."""
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    late = q[t >= t[-1] / 2]
    level = 0.5 * (late.max() + late.min())
    up = np.flatnonzero((q[:-1] < level) & (q[1:] >= level))
    if len(up) < periods + 1:
        raise ValueError(f"{len(up) - 1 if len(up) else 0} periods in the series, "
                         f"{periods} asked for")
    times = [t[i] + (level - q[i]) / (q[i + 1] - q[i]) * (t[i + 1] - t[i]) for i in up]
    start, end = times[-periods - 1], times[-1]
    window = q[(t >= start) & (t <= end)]
    return {"mean": float(0.5 * (window.max() + window.min())),
            "amplitude": float(0.5 * (window.max() - window.min())),
            "frequency": periods / (end - start), "periods": periods, "from_s": float(start)}
