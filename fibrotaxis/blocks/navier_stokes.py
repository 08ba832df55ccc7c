"""Incompressible Navier–Stokes in ALE form (paper weak form B^f): fields v (P2) and p (P1), or
P3 and P2 (`numerics.velocity_degree`).

    ∫ [∂t v + (∇ₓv)(v − w)]·φ + σ : ∇ₓφ dx + ∫ q ∇ₓ·v dx = 0,   σ = −p I + 2 η* ∇ₓˢv

With a phase field, η* = Oh² G(c) and the capillary force of `cahn_hilliard` enters the momentum.
"""

from __future__ import annotations

from dataclasses import dataclass

from fibrotaxis.forms import fluid
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, positive

from fibrotaxis.blocks import cahn_hilliard
from fibrotaxis.blocks.block import Block, Complement, Field, Scaled, Scales


@dataclass(frozen=True)
class FluidParams:
    """The momentum equation: the viscosity η* (Oh² in the droplet units, ν_f/(U D) = 1/Re in
    the channel's)."""

    viscosity: float


def scaled(s: dict, scales: Scales) -> FluidParams:
    """η* = η₁/(ρ U L): Oh² in the droplet units (U = γ/η₁); in the channel's, which have no
    surface tension (no Oh), ν_f/(Ū D)."""
    if scales.Oh is not None:
        return FluidParams(viscosity=scales.Oh**2)
    return FluidParams(viscosity=s["fluid"]["eta1"] / scales.density
                       / (scales.velocity * scales.length))


def viscosity(ctx, Y):
    """η*: the mixture's Oh² G(c) with a phase field, else the scene's constant one."""
    k = ctx.k
    if ctx.uses("cahn_hilliard"):
        return fluid.mixture_viscosity(Y.c, k.fluid.viscosity, k.phase.eta_hat)
    return k.fluid.viscosity


def momentum(ctx, phi):
    """The fluid's momentum residual tested with φ, the capillary force included: the
    Korteweg stress in σ, or the potential force c∇μ (with its traction on a deformable wall).
    Also the consistent traction on a body (`fibrotaxis.analysis.observables.reaction`)."""
    Y, Yd, ale = ctx.Y, ctx.Yd, ctx.ale
    eta = viscosity(ctx, Y)
    phase = ctx.uses("cahn_hilliard")
    korteweg = cahn_hilliard.korteweg_stress(ctx) if phase else None
    sigma = fluid.cauchy_stress(Y.v, Y.p, eta, ale, korteweg)
    conservative = ctx.scene["numerics"]["ale_momentum"] == "conservative"
    F = fluid.momentum(Y.v, Yd.v, Y.p, phi, sigma, eta, ale, ctx.dx_fluid, conservative)
    if phase and korteweg is None:
        F += cahn_hilliard.capillary_force(ctx, phi)
    return F


def term(ctx):
    """Momentum tested with φ, mass tested with q (and the channel's outflow condition)."""
    F = momentum(ctx, ctx.test.v) + fluid.incompressibility(ctx.Y.v, ctx.test.p, ctx.ale,
                                                            ctx.dx_fluid)
    if ctx.outlet is not None and ctx.scene["inflow"]["outflow"] == "gradient":
        F += fluid.gradient_outflow(ctx.Y.v, ctx.test.v, viscosity(ctx, ctx.Y), ctx.normal,
                                    ctx.outlet)
    return F


def pressure_schur(ctx, test, trial):
    """The pressure's Schur complement, the velocity eliminated, approximated by the sum of
    the inverses of the pressure mass and Laplacian (`forms.fluid.pressure_schur`), at the
    current state. With a solid, p is pinned inside it: a zero-weighted term there puts
    those rows in the matrices' sparsity, where the conditions set the unit diagonal (as in
    the Jacobian; an empty row breaks the AMG)."""
    forms = fluid.pressure_schur(trial.p, test.p, viscosity(ctx, ctx.Y), ctx.rate_factor,
                                 ctx.ale, ctx.dx_fluid)
    if ctx.deformable:
        forms = [a + ctx.constant(0.0) * trial.p * test.p * ctx.dx_solid for a in forms]
    return {"p": Complement(tuple(forms), after=("v",))}


BLOCK = Block(
    name="navier_stokes",
    doc="incompressible Navier-Stokes in ALE form (v P2, p P1)",
    sections=("fluid",),
    keys={"fluid": {
        "gamma": Key(FLOAT, None, positive, "liquid-air surface tension [N/m] (with cahn_hilliard)"),
        "rho": Key(FLOAT, REQUIRED, positive, "density of both fluids [kg/m^3]"),
        "eta1": Key(FLOAT, REQUIRED, positive,
                    "dynamic viscosity [Pa s]: the liquid's (c = 1) with cahn_hilliard"),
        "eta2": Key(FLOAT, None, positive, "air viscosity (c = 0) [Pa s] (with cahn_hilliard)"),
    }},
    scaled=Scaled("fluid", scaled),
    fields=(Field("v", "Lagrange", 2, vector=True, algebraic=False),
            Field("p", "Lagrange", 1, vector=False, algebraic=True)),
    term=term,
    schur=pressure_schur,
)
