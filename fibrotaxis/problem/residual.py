"""A scene's residual: the sum of the terms of the physics blocks it uses (fibrotaxis.blocks),
each given the same :class:`Context`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from fibrotaxis.blocks import BLOCKS
from fibrotaxis.forms import interface

from fibrotaxis.problem.constants import constant

__all__ = ["Context", "compose"]


@dataclass(frozen=True)
class Context:
    """What a block's term sees (see fibrotaxis/blocks/block.py)."""
    scene: Any
    dimless: Any              # the scene's numbers and scales (fibrotaxis.parameters)
    mesh: Any
    Y: Any                    # Named stage values
    Yd: Any                   # Named stage rates
    end: Any                  # Named end values y_{n+1}
    test: Any                 # Named test functions
    ale: Any
    k: Any                    # the blocks' scaled inputs as Constants, by name (problem.constants)
    dx_fluid: Any
    dx_solid: Any
    wall: Any                 # the wetted surface's measure
    open_boundary: Any        # the tube's inlet and outlet, or None
    outlet: Any               # the channel's outlet, or None
    normal: Any
    indicator: Any            # DG0 indicator of the fluid cells (with a solid), else None
    material: Any
    h_interface: float
    rate_of: Callable | None  # tracked quantity → its stage rate (None when steady)
    rate_factor: Any          # the integrator's ∂(rate)/∂(value), α_m/(α_f γ Δt) (None when steady)
    value_factor: Any         # ∂(stage value)/∂(end value), α_f (None when steady)

    def constant(self, value):
        """A dolfinx Constant of `value` (a number or a vector) on the mesh: changing its
        `.value` later needs no recompilation."""
        return constant(self.mesh, value)

    def uses(self, block: str) -> bool:
        return self.scene.uses(block)

    @property
    def deformable(self) -> bool:
        return self.scene.uses("solid")

    @property
    def axisymmetric(self) -> bool:
        return self.scene["geometry"]["kind"] == "tube"

    def fluid_side(self, expr):
        return interface.fluid_side(expr, self.indicator)


def compose(ctx: Context):
    """Σ term(ctx) over the scene's blocks, in the registry's order."""
    terms = [b.term(ctx) for name, b in BLOCKS.items() if ctx.uses(name) and b.term is not None]
    residual = terms[0]
    for term in terms[1:]:
        residual += term
    return residual
