"""Typed parameter blocks (`fibrotaxis.parameters`) → the same blocks of `fem.Constant`s, so that
a form built from them is compiled once and a sweep only assigns `.value`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from numbers import Real

import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from fibrotaxis.parameters import Profile

__all__ = ["as_constants", "problem_constants", "ProblemConstants"]


def as_constants(params, mesh):
    """The same dataclass with every float (and tuple of floats) field turned into a fem.Constant
    (arrays for tuples), in field order; None and str fields unchanged; a (left, right) pair
    stays a tuple of two Constants.

    A (left, right) pair is a `parameters.Profile` (a modulus linear in x): two scalar Constants,
    the same `Profile` type. Any other tuple of numbers (a vector: gravity, a fiber direction,
    the box) is one array Constant. A nested dataclass, or a tuple of them (the fiber families),
    is converted field by field; anything else (bool, dict, ...) is kept as it is."""
    if not dataclasses.is_dataclass(params) or isinstance(params, type):
        raise TypeError(f"as_constants needs a dataclass instance, not {type(params).__name__}")
    values = {f.name: _as_constant(getattr(params, f.name), mesh)
              for f in dataclasses.fields(params)}
    return dataclasses.replace(params, **values)


def _is_number(v) -> bool:
    return isinstance(v, Real) and not isinstance(v, bool)


def _as_constant(v, mesh):
    if _is_number(v):
        return fem.Constant(mesh, PETSc.ScalarType(v))
    if isinstance(v, Profile):
        return Profile(*(fem.Constant(mesh, PETSc.ScalarType(x)) for x in v))
    if isinstance(v, tuple) and v and all(_is_number(x) for x in v):
        return fem.Constant(mesh, np.array(v, dtype=PETSc.ScalarType))
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return as_constants(v, mesh)
    if isinstance(v, tuple) and any(dataclasses.is_dataclass(x) for x in v):
        return tuple(_as_constant(x, mesh) for x in v)
    return v


@dataclass(frozen=True)
class SolidConstants:
    """The solid's density ratio ρₛ*, and its gravity with the load λ that scales it in a
    continuation (None without gravity). The moduli are the material's (fibrotaxis.materials)."""
    rho_s: object
    gravity: object = None
    load: object = None


@dataclass(frozen=True)
class MeshMotionConstants:
    extension: object          # numerics.mesh_extension


@dataclass(frozen=True)
class ProblemConstants:
    """The constants the blocks' terms use, by block (None where a block is absent)."""
    fluid: object
    phase: object = None
    wetting: object = None
    solid: SolidConstants | None = None
    mesh: MeshMotionConstants | None = None


def problem_constants(dimless, scene, mesh) -> ProblemConstants:
    """The scene's scaled inputs as Constants (created in a fixed order: the generated kernels,
    hence the results, are then the same from run to run)."""
    fluid = as_constants(dimless.fluid, mesh)
    phase = as_constants(dimless.phase, mesh) if scene.uses("cahn_hilliard") else None
    wetting = as_constants(dimless.wetting, mesh) if scene.uses("wetting") else None
    if not scene.uses("solid"):
        return ProblemConstants(fluid, phase, wetting)
    rho_s = _as_constant(dimless.solid.rho_s, mesh)
    motion = MeshMotionConstants(_as_constant(scene["numerics"]["mesh_extension"], mesh))
    g = dimless.solid.gravity
    solid = SolidConstants(rho_s) if not (g and any(g)) else \
        SolidConstants(rho_s, _as_constant(tuple(g), mesh), _as_constant(1.0, mesh))
    return ProblemConstants(fluid, phase, wetting, solid, motion)
