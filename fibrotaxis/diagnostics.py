"""Diagnostics: read the state, never change it."""

from __future__ import annotations

from dataclasses import dataclass

import ufl
from dolfinx import fem
from mpi4py import MPI

from . import compat
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.forms.solid import EXP_MAX

__all__ = ["SolidHealth", "solid_health", "SolidBreakdown", "J_MIN"]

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
