"""Scene → the solid's material in scaled units, every modulus a `fem.Constant` (a sweep over
E or k1 never recompiles a form)."""

from __future__ import annotations

import ufl
from dolfinx import fem
from petsc4py import PETSc

from fibrotaxis.forms.solid import (FiberFamily, FiberReinforced, NeoHookean, PlaneStrainNeoHookean,
                                    SaintVenantKirchhoff)

__all__ = ["solid_material"]


def _constant(mesh, value):
    return fem.Constant(mesh, PETSc.ScalarType(value))


#: the matrix laws of `solid.material` and their moduli (fields of `parameters.SolidParams`)
MATRICES = {"neo_hookean": (NeoHookean, ("kappa", "mu")),
            "neo_hookean_plane_strain": (PlaneStrainNeoHookean, ("kappa", "mu")),
            "saint_venant_kirchhoff": (SaintVenantKirchhoff, ("lmbda", "mu"))}


def solid_material(dimless, mesh, material: str = "neo_hookean") -> FiberReinforced:
    """The matrix (`material`: neo-Hookean or St. Venant–Kirchhoff; moduli uniform, or linear
    in x between the box's ends for a stiffness gradient: all scale with E at fixed ν) and the
    scene's fiber families."""
    s = dimless.solid
    law, moduli = MATRICES[material]
    if isinstance(s.mu, tuple):  # a (left, right) Profile
        x = ufl.SpatialCoordinate(mesh)
        ramp = x[0] / dimless.geometry.box[0]

        def modulus(values):
            left, right = (_constant(mesh, v) for v in values)
            return left + (right - left) * ramp
    else:
        def modulus(value):
            return _constant(mesh, value)
    matrix = law(**{name: modulus(getattr(s, name)) for name in moduli})
    fibers = tuple(FiberFamily(k1=_constant(mesh, f.k1), k2=_constant(mesh, f.k2),
                               direction=ufl.as_vector([_constant(mesh, c) for c in f.direction]),
                               delta=f.switch_delta)
                   for f in dimless.fibers)
    return FiberReinforced(matrix, fibers)
