"""The scaled inputs the blocks' terms use (`fibrotaxis.parameters`) as `fem.Constant`s, so that
a form built from them is compiled once and a sweep only assigns `.value`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from numbers import Real

import numpy as np
from dolfinx import fem
from petsc4py import PETSc

__all__ = ["constant", "as_constants", "problem_constants", "ProblemConstants"]


def constant(mesh, value):
    """A fem.Constant of a number, or of a vector given as a sequence of numbers."""
    if isinstance(value, Real):
        return fem.Constant(mesh, PETSc.ScalarType(value))
    return fem.Constant(mesh, np.array(value, dtype=PETSc.ScalarType))


def as_constants(params, mesh):
    """The same dataclass with every field a fem.Constant (created in field order), but those
    that are None (absent)."""
    values = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    return dataclasses.replace(params, **{name: constant(mesh, v) for name, v in values.items()
                                          if v is not None})


@dataclass(frozen=True)
class SolidConstants:
    """The solid's density ratio ρₛ*, and its gravity with the load λ that scales it in a
    continuation (None without gravity). The moduli are the material's (fibrotaxis.problem.materials)."""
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
    fluid = as_constants(dimless.fluid, mesh) if scene.uses("navier_stokes") else None
    phase = as_constants(dimless.phase, mesh) if scene.uses("cahn_hilliard") else None
    wetting = as_constants(dimless.wetting, mesh) if scene.uses("wetting") else None
    if not scene.uses("solid"):
        return ProblemConstants(fluid, phase, wetting)
    rho_s = constant(mesh, dimless.solid.rho_s)
    motion = MeshMotionConstants(constant(mesh, scene["numerics"]["mesh_extension"]))
    g = dimless.solid.gravity
    solid = SolidConstants(rho_s) if not (g and any(g)) else \
        SolidConstants(rho_s, constant(mesh, g), constant(mesh, 1.0))
    return ProblemConstants(fluid, phase, wetting, solid, motion)
