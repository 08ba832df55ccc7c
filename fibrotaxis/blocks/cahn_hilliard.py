"""Cahn–Hilliard in conservative ALE form, split into c and μ (P1), and its capillary force on
the fluid (forms.phasefield).

    ∫ ∂t(J c) r − J c (v − w)·∇ₓr + (J/Pe) ∇ₓμ·∇ₓr dX = 0
    ∫ J [μ s − (3/2) Cn ∇ₓc·∇ₓs − (24/Cn) c(1 − c)(1 − 2c) s] dX [+ wetting] = 0

Capillary force (`numerics.capillary_force`): the potential form Oh² c∇ₓμ (default), completed
on a deformable wall by the traction it leaves out, or the paper's Korteweg stress σ_K.
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl

from fibrotaxis.forms import phasefield
from fibrotaxis.forms.kinematics import deformation_gradient

from fibrotaxis.blocks.block import Block, Field, Scaled, Scales


@dataclass(frozen=True)
class PhaseFieldParams:
    """Cahn–Hilliard: the surface tension Oh², the viscosity ratio η̂ = η₁/η₂, the interface
    width Cn and the Péclet number Pe (the mobility 1/Pe)."""

    Oh2: float
    eta_hat: float
    Cn: float
    Pe: float
    mobility: float


def scaled(s: dict, scales: Scales) -> PhaseFieldParams:
    """The phase field's numbers, of the shared ones (Cn = ε/R, Pe = R²/(M η₁))."""
    return PhaseFieldParams(Oh2=scales.Oh**2, eta_hat=scales.eta_hat, Cn=scales.Cn,
                            Pe=scales.Pe, mobility=1.0 / scales.Pe)


def korteweg_stress(ctx):
    """σ_K = −(3/2) Cn Oh² ∇ₓc ⊗ ∇ₓc when the scene asks for it, else None."""
    if ctx.scene["numerics"]["capillary_force"] != "korteweg":
        return None
    k = ctx.k.phase
    return phasefield.korteweg_stress(ctx.Y.c, k.Cn, k.Oh2, ctx.ale)


def capillary_force(ctx, phi):
    """∫ Oh² c ∇ₓμ·φ dx, and on a deformable wall ∫_Γ t_K·φ da with t_K the traction the
    potential form leaves out (forms.phasefield.capillary_traction), evaluated with the fluid
    side's ∇c and the deformed normal n = F⁻ᵀN/|F⁻ᵀN| (da = J |F⁻ᵀN| dA)."""
    Y, ale, k = ctx.Y, ctx.ale, ctx.k.phase
    F = phasefield.potential_force(Y.c, Y.mu, phi, k.Oh2, ale, ctx.dx_fluid)
    if ctx.deformable:
        g = ale.Finv.T * ctx.normal
        n = g / ufl.sqrt(ufl.inner(g, g))
        t = phasefield.capillary_traction(Y.c, Y.mu, n, k.Cn, k.Oh2, ale)
        F += ctx.fluid_side(ufl.inner(t, phi) * ale.J * ufl.sqrt(ufl.inner(g, g))) * ctx.wall
    return F


def mass_rate(ctx):
    """On a moving mesh, ∂t(J c) as the integrator's own rate of J c (tracked at the quadrature
    points): the droplet's mass ∫ J c dX is then conserved to the Newton tolerance (the chain
    rule J ċ + J̇ c at the stage is not an exact discrete derivative of J c)."""
    if not ctx.deformable:
        return None
    return ctx.rate_of(ufl.det(deformation_gradient(ctx.end.u)) * ctx.end.c)


def term(ctx):
    """Phase transport tested with r, the chemical potential tested with s."""
    Y, Yd, k = ctx.Y, ctx.Yd, ctx.k.phase
    F = phasefield.phase_transport(Y.c, Yd.c, Y.mu, Y.v, ctx.test.c, ctx.ale, k.Pe, ctx.dx_fluid,
                                   open_ds=ctx.open_boundary, n=ctx.normal,
                                   mass_rate=mass_rate(ctx))
    return F + phasefield.chemical_potential(Y.c, Y.mu, ctx.test.mu, ctx.ale, k.Cn, ctx.dx_fluid)


BLOCK = Block(
    name="cahn_hilliard",
    doc="conservative Cahn-Hilliard phase field (c, mu P1) and its capillary force",
    needs=("navier_stokes",),
    scaled=Scaled("phase", scaled),
    fields=(Field("c", "Lagrange", 1, vector=False, algebraic=False),
            Field("mu", "Lagrange", 1, vector=False, algebraic=True)),
    term=term,
)
