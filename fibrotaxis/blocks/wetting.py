"""Wetting: the wall condition of the phase field on the wetted surface (forms.wetting), the
natural boundary term of the μ equation.

    ∫_Γ (3/2) Cn q s da,   q = ∇c·n = (4/Cn) c(1 − c) cos θ      ("variational")
                                  or |∇ₓc| cos θ                 ("gradient", the paper's)
                          [− D_w* (∂t c + v·∇ₓc) on a rigid wall: dynamic wetting]

On a deformable solid Γ is the fluid–solid interface, da = J |F⁻ᵀN| dA, and ∇c is the fluid side's.
The block's scaled inputs (`WettingParams`) are all the term reads of the scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fibrotaxis.forms import wetting
from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, choice, non_negative, open_interval

from fibrotaxis.blocks.block import Block, Scaled, Scales

FORMS = ("variational", "gradient")


@dataclass(frozen=True)
class WettingParams:
    """The wall condition: cos θ of the equilibrium angle, the wall mobility D_w/η₁ (0.0 for
    the static condition), the dry solid's surface energy γ_SV/γ (the surface_stress
    block's; None without it) and the condition's form (`FORMS`)."""

    cos_theta: float
    wall_mobility: float
    dry_energy: float | None
    form: str

    @property
    def dynamic(self) -> bool:
        """The dynamic condition: a wall mobility (on numbers, not on their Constants)."""
        return self.wall_mobility > 0


def scaled(s: dict, scales: Scales) -> WettingParams:
    """[wetting] scaled: D_w [Pa s] enters the dynamic wall condition like a viscosity, in
    units η₁; γ_SV of [surface_stress] in units γ."""
    w, fluid = s["wetting"], s["fluid"]
    mobility = w["D_w"] / fluid["eta1"] if w["D_w"] > 0 else 0.0
    dry = s["surface_stress"]["gamma_sv"] / fluid["gamma"] if "surface_stress" in s else None
    return WettingParams(cos_theta=math.cos(math.radians(w["theta_deg"])), wall_mobility=mobility,
                         dry_energy=dry, form=w["form"])


def static_on_a_solid(s: dict) -> str | None:
    """On a solid the wall condition is static (D_w = 0): the dynamic one is implemented on
    rigid walls only."""
    if "solid" in s["scene"]["physics"] and s["wetting"]["D_w"] > 0:
        return "on a deformable solid the wetting condition is static ('wetting.D_w' = 0)"
    return None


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
    Y, w = ctx.Y, ctx.dimless.wetting
    if ctx.deformable:
        return wall_term(ctx, Y.c, ctx.test.mu, ctx.ale, w.form, surface_stretch(ctx, Y))
    return wall_term(ctx, Y.c, ctx.test.mu, ctx.ale, w.form,
                     c_dot=ctx.Yd.c if w.dynamic else None, v=Y.v if w.dynamic else None)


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
    rules=(static_on_a_solid,),
    scaled=Scaled("wetting", scaled),
    term=term,
)
