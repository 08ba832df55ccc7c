"""The scaled inputs the blocks' terms use (`Block.scaled`, made by `fibrotaxis.parameters`) as
`fem.Constant`s, ctx.k.<name>, so that a form built from them is compiled once and a sweep only
assigns `.value`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from numbers import Real
from types import SimpleNamespace

import numpy as np
from dolfinx import fem
from petsc4py import PETSc

from fibrotaxis.blocks import BLOCKS

__all__ = ["constant", "as_constants", "problem_constants", "ProblemConstants"]


def constant(mesh, value):
    """A fem.Constant of a number, or of a vector given as a sequence of numbers."""
    if isinstance(value, Real):
        return fem.Constant(mesh, PETSc.ScalarType(value))
    return fem.Constant(mesh, np.array(value, dtype=PETSc.ScalarType))


def as_constants(params, mesh):
    """The same dataclass with every number (or vector) field a fem.Constant, created in field
    order; a None (absent) or a string (a choice: the wall condition's form) kept as it is."""
    values = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    return dataclasses.replace(params, **{name: constant(mesh, v) for name, v in values.items()
                                          if v is not None and not isinstance(v, str)})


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


class ProblemConstants(SimpleNamespace):
    """ctx.k: the Constants the blocks' terms use, by the name of the block's scaled inputs
    (ctx.k.phase.Cn, ctx.k.wetting.cos_theta; None where a block is absent); the solid's
    density and gravity (`SolidConstants`) and the mesh motion's weight (`MeshMotionConstants`)."""


def problem_constants(dimless, scene, mesh) -> ProblemConstants:
    """The scene's scaled inputs as Constants (created in a fixed order: the generated kernels,
    hence the results, are then the same from run to run): the blocks' in the registry's order,
    then the solid's and the mesh motion's."""
    k = {b.scaled.name: as_constants(getattr(dimless, b.scaled.name), mesh) if scene.uses(name)
         else None for name, b in BLOCKS.items() if b.scaled is not None and b.scaled.constants}
    if not scene.uses("solid"):
        return ProblemConstants(**k, solid=None, mesh=None)
    rho_s = constant(mesh, dimless.solid.rho_s)
    motion = MeshMotionConstants(constant(mesh, scene["numerics"]["mesh_extension"]))
    g = dimless.solid.gravity
    solid = SolidConstants(rho_s) if not (g and any(g)) else \
        SolidConstants(rho_s, constant(mesh, g), constant(mesh, 1.0))
    return ProblemConstants(**k, solid=solid, mesh=motion)
