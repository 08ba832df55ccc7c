"""Scene → the solid's material in scaled units, every modulus a `fem.Constant` (a sweep over
E or k1 never recompiles a form)."""

from __future__ import annotations

import ufl
from dolfinx import fem
from petsc4py import PETSc

from fibrotaxis.forms.solid import FiberFamily, FiberReinforced, NeoHookean

__all__ = ["solid_material"]


def _constant(mesh, value):
    return fem.Constant(mesh, PETSc.ScalarType(value))


def solid_material(dimless, mesh) -> FiberReinforced:
    """The neo-Hookean matrix (μ*, κ* uniform, or linear in x between the box's ends for a
    stiffness gradient: both scale with E at fixed ν) and the scene's fiber families."""
    s = dimless.scaled
    if isinstance(s["mu_s"], list):
        x = ufl.SpatialCoordinate(mesh)
        ramp = x[0] / s["box"][0]

        def linear(values):
            left, right = (_constant(mesh, v) for v in values)
            return left + (right - left) * ramp

        matrix = NeoHookean(kappa=linear(s["kappa_s"]), mu=linear(s["mu_s"]))
    else:
        matrix = NeoHookean(kappa=_constant(mesh, s["kappa_s"]), mu=_constant(mesh, s["mu_s"]))
    fibers = tuple(FiberFamily(k1=_constant(mesh, f["k1"]), k2=_constant(mesh, f["k2"]),
                               direction=ufl.as_vector([_constant(mesh, c) for c in f["direction"]]),
                               delta=f["switch_delta"])
                   for f in s.get("fibers", []))
    return FiberReinforced(matrix, fibers)
