"""The solid's surface stress on the wetted surface (not in the paper's model; opt-in): the
u-variation of the surface energy the wetting block's condition is the c-variation of,

    + Oh² ∫_Γ γ_s(c) ∂s/∂F : ∇_X φ dA,   γ_s(c) = γ_SV/γ + γ_w(c),   s = da/dA = J |F⁻ᵀN|

in the momentum equation (forms.wetting.surface_stress_work). A liquid-like surface: its stress
equals its energy, γ_SV where dry, γ_SL = γ_SV − γ cos θ under the liquid. The paper's model
leaves the stretching of the wetted surface unbalanced (the energy law's source
∫_Γ γ_w(c) ∂t(da)); with this block dE/dt = −D for the variational wall condition, and the
ridge of a soft isotropic layer is steady instead of running away (docs/studies/stability.md).
"""

from __future__ import annotations

from fibrotaxis.forms import wetting
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, non_negative

from fibrotaxis.blocks.block import Block


def surface_energy(ctx, c):
    """γ_s(c) in units γ."""
    k = ctx.k.wetting
    return wetting.solid_surface_energy(c, k.cos_theta, k.dry_energy)


def term(ctx):
    """The surface stress's work on the momentum test function."""
    Y = ctx.Y
    return wetting.surface_stress_work(surface_energy(ctx, Y.c), ctx.test.v,
                                       deformation_gradient(Y.u), ctx.normal, ctx.k.phase.Oh2,
                                       ctx.wall)


BLOCK = Block(
    name="surface_stress",
    doc="the wetted solid's surface stress gamma_SV + gamma_w(c) (closes the energy law)",
    needs=("solid", "wetting"),
    sections=("surface_stress",),
    keys={"surface_stress": {
        "gamma_sv": Key(FLOAT, REQUIRED, non_negative,
                        "surface energy of the dry solid gamma_SV [N/m]; under the liquid it is "
                        "gamma_SV - gamma cos(theta), which must not be negative"),
    }},
    term=term,
)
