"""The solid's surface stress on the wetted surface (not in the paper's model; opt-in): the
u-variation of the surface energy the wetting block's condition is the c-variation of,

    + Oh² ∫_Γ γ_s(c) ∂s/∂F : ∇_X φ dA,   γ_s(c) = γ_SV/γ + γ_w(c),   s = da/dA = J |F⁻ᵀN|

in the momentum equation (forms.wetting.surface_stress_work). A liquid-like surface: its stress
equals its energy, γ_SV where dry, γ_SL = γ_SV − γ cos θ under the liquid. The paper's model
leaves the stretching of the wetted surface unbalanced (the energy law's source
∫_Γ γ_w(c) ∂t(da)); with this block dE/dt = −D for the variational wall condition, and the
ridge of a soft isotropic layer is steady instead of running away (docs/studies/stability.md).
γ_SV/γ is scaled with the wetting block's inputs (`wetting.WettingParams.dry_energy`), beside
the cos θ it is used with.
"""

from __future__ import annotations

import math

import ufl

from fibrotaxis.forms import wetting
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, non_negative

from fibrotaxis.blocks.block import Block


def wetted_energy(s: dict) -> str | None:
    """The surface stress needs a solid surface energy that is nowhere negative: under the
    liquid γ_SL = γ_SV − γ cos θ ≥ 0 (a negative surface stress compresses the surface, whose
    short waves then grow without bound)."""
    gamma_sv, gamma = s["surface_stress"]["gamma_sv"], s["fluid"]["gamma"]
    theta = s["wetting"]["theta_deg"]
    if not s["surface_stress"]["wetted"]:
        return None
    gamma_sl = gamma_sv - gamma * math.cos(math.radians(theta))
    if gamma_sl < 0:
        return (f"'surface_stress.gamma_sv' = {gamma_sv:g} N/m: the wetted surface's energy "
                f"gamma_SV - gamma cos(theta) = {gamma_sl:.3g} N/m is negative at "
                f"'wetting.theta_deg' = {theta:g}; gamma_sv must be >= "
                f"{gamma * math.cos(math.radians(theta)):.4g} N/m")
    return None


def surface_energy(ctx, c):
    """γ_s(c) in units γ; with `wetted = false` the dry γ_SV alone, a uniform surface tension
    of the solid that rounds the ridge's tip (elastocapillary length γ_SV/E) and leaves the
    wetted surface's stretching unbalanced, as the paper's model does."""
    k = ctx.k.wetting
    if not ctx.scene["surface_stress"]["wetted"]:
        return ufl.as_ufl(k.dry_energy)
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
        "wetted": Key(bool, True, None,
                      "the stress of the wetted surface gamma_SV + gamma_w(c) (closes the energy "
                      "law), or false: gamma_SV everywhere (a uniform surface tension of the "
                      "solid that rounds the ridge tip)"),
    }},
    rules=(wetted_energy,),
    term=term,
)
