"""Wetting: the wall condition of the phase field on the wetted surface (forms.wetting), the
natural boundary term of the μ equation.

    ∫_Γ (3/2) Cn q s da,   q = ∇c·n = (4/Cn) c(1 − c) cos θ      ("variational")
                                  or |∇ₓc| cos θ                 ("gradient", the paper's)
                          [− D_w* (∂t c + v·∇ₓc) on a rigid wall: dynamic wetting]

On a deformable solid Γ is the fluid–solid interface, da = J |F⁻ᵀN| dA, and ∇c is the fluid side's.
"""

from __future__ import annotations

from fibrotaxis.forms import wetting
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, choice, non_negative, open_interval

from fibrotaxis.blocks.block import Block

FORMS = ("variational", "gradient")


def surface_stretch(ctx, Y):
    """da/dA of the deformed solid surface for the state Y."""
    return wetting.surface_stretch(deformation_gradient(Y.u), ctx.normal)


def wall_term(ctx, c, s, ale, form, stretch=1.0, c_dot=None, v=None):
    """∫_Γ (3/2) Cn q s da for the wall condition `form`; with c_dot and v on a rigid wall with
    a wall mobility, the dynamic condition."""
    k = ctx.k
    if form == "variational":
        q = wetting.energy_flux(c, k.wetting.cos_theta, k.phase.Cn)
    else:
        q = wetting.gradient_flux(c, k.wetting.cos_theta, ale)
    if ctx.deformable:
        return ctx.fluid_side(wetting.wall_term(q, s, k.phase.Cn, ale, stretch)) * ctx.wall
    if c_dot is not None:
        q = q - wetting.relaxation_flux(c, c_dot, v, ale, k.wetting.wall_mobility)
    return wetting.wall_term(q, s, k.phase.Cn, ale) * ctx.wall


def term(ctx):
    """The scene's wall condition, tested with s (the μ equation's test function)."""
    Y, w = ctx.Y, ctx.scene["wetting"]
    if ctx.deformable:
        return wall_term(ctx, Y.c, ctx.test.mu, ctx.ale, w["form"], surface_stretch(ctx, Y))
    dynamic = w["D_w"] > 0
    return wall_term(ctx, Y.c, ctx.test.mu, ctx.ale, w["form"],
                     c_dot=ctx.Yd.c if dynamic else None, v=Y.v if dynamic else None)


BLOCK = Block(
    name="wetting",
    doc="the wall condition of the phase field (static contact angle; dynamic on rigid walls)",
    needs=("cahn_hilliard",),
    sections=("wetting",),
    keys={"wetting": {
        "theta_deg": Key(FLOAT, REQUIRED, open_interval(0.0, 180.0), "static contact angle [deg]"),
        "form": Key(str, "variational", choice(*FORMS),
                    "wall condition: (4/eps) c (1-c) cos(theta) or |grad c| cos(theta)"),
        "D_w": Key(FLOAT, 0.0, non_negative,
                   "dynamic wall mobility [kg/(m s)] (rigid walls only); 0: static"),
    }},
    term=term,
)
