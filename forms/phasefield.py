"""Cahn–Hilliard in conservative ALE form, split into (c, μ) (paper Eq. nsch_ale_phfield and the
Appendix's weak form), dimensionless: lengths in R, μ in γ/R.

    ∂t c + ∇·(v c) = (1/Pe) Δμ,       μ = −(3/2) Cn Δc + (24/Cn) c (1 − c)(1 − 2c)

Conservative form on the reference mesh (exact discrete mass ∫ J c with r = 1):

    ∫ ∂t(J c) r − J c (v − w)·∇ₓr + (J/Pe) ∇ₓμ·∇ₓr dX  [+ ∫ c v·n r on open boundaries]
    ∫ J [μ s − (3/2) Cn ∇ₓc·∇ₓs − (24/Cn) c(1 − c)(1 − 2c) s] dX  [+ wall terms, forms.wetting]

Free energy (units γR in 2D): Ψ = ∫ (3/4) Cn |∇c|² + (12/Cn) c²(1 − c)² dx; its profile across
a flat interface is c = (1 + tanh(2ξ/Cn))/2 and its surface tension is exactly 1 (γ).
"""

from __future__ import annotations

import ufl


def double_well_derivative(c):
    """c(1 − c)(1 − 2c) = f′(c)/24 for the double well f(c) = 12 c²(1 − c)²."""
    return c * (1 - c) * (1 - 2 * c)


def phase_transport(c, c_dot, mu, v, r, ale, Pe, dx, open_ds=None, n=None, mass_rate=None):
    """∫ ∂t(J c) r − J c (v − w)·∇ₓr + (J/Pe) ∇ₓμ·∇ₓr dX [+ ∫ c (v·n) r ds on open_ds].
    ∂t(J c) is `mass_rate` when given (the integrator's rate of J c itself: exact discrete
    conservation on a moving mesh), else J ċ + J̇ c from the stage values."""
    rate = (ale.J * c_dot + ale.J_dot * c if mass_rate is None else mass_rate) * r  # ∂t(J c) r
    advection = -c * ufl.inner(v - ale.w, ale.grad(r)) * ale.J  # −J c (v − w)·∇ₓr
    diffusion = ufl.inner(ale.grad(mu), ale.grad(r)) * ale.J / Pe
    weight = 1.0 if ale.radius is None else ale.radius
    residual = (rate + advection + diffusion) * weight * dx
    if open_ds is not None:
        residual += c * ufl.inner(v, n) * r * weight * open_ds    # outflow of c
    return residual


def chemical_potential(c, mu, s, ale, Cn, dx):
    """∫ μ s − (3/2) Cn ∇ₓc·∇ₓs − (24/Cn) c(1 − c)(1 − 2c) s dx."""
    gradient = 1.5 * Cn * ufl.inner(ale.grad(c), ale.grad(s))
    bulk = 24.0 / Cn * double_well_derivative(c) * s
    return (mu * s - gradient - bulk) * ale.weight * dx


def korteweg_stress(c, Cn, Oh2, ale):
    """σ_K = −(3/2) Cn Oh² ∇ₓc ⊗ ∇ₓc (capillary stress in the units ρU²)."""
    g = ale.grad(c)
    return -1.5 * Cn * Oh2 * ufl.outer(g, g)


def potential_force(c, mu, phi, Oh2, ale, dx):
    """The same capillary force as −∇·σ_K up to a gradient (absorbed by the pressure):
    ∫ Oh² c ∇ₓμ·φ dx. At a discrete equilibrium (μ uniform) it vanishes exactly, so it has no
    parasitic currents there; the pressure is then p − Oh² (c μ − ...), not the physical one."""
    return Oh2 * c * ufl.inner(ale.grad(mu), phi) * ale.weight * dx


def capillary_traction(c, mu, n, Cn, Oh2, ale):
    """What the potential form leaves out at a boundary with normal n (out of the fluid):
    Oh² (σ_K/Oh² − Π I) n = −Oh² [(3/2) Cn (∇ₓc·n) ∇ₓc + Π n],  Π = c μ − ψ(c) the pressure
    the potential form's p absorbs (ψ the free energy density). From ∇·σ_K = −c∇μ + ∇Π:

        ∫ σ_K : ∇ₓφ dx = ∫ c ∇ₓμ·φ dx − ∫ Π ∇ₓ·φ dx + ∫_∂ (σ_K − Π I) n·φ da,

    so the potential form plus this traction on a deformable wall is the Korteweg form with
    p_K = p + Oh² Π: the wall feels the physical traction (the Laplace pressure, the pull of
    the interface at the contact line), while the bulk keeps the potential form's discrete
    balance (no parasitic currents)."""
    g = ale.grad(c)
    Pi = c * mu - free_energy_density(c, Cn, ale)
    return -Oh2 * (1.5 * Cn * ufl.inner(g, n) * g + Pi * n)


def free_energy_density(c, Cn, ale):
    """(3/4) Cn |∇ₓc|² + (12/Cn) c²(1 − c)² (units γ/R; integrate with ale.weight dx)."""
    g = ale.grad(c)
    return 0.75 * Cn * ufl.inner(g, g) + 12.0 / Cn * c**2 * (1 - c) ** 2


def liquid_indicator(c):
    """1 in the liquid (c ≥ 3/4), 0 in the gas (c ≤ 1/4), linear between: the droplet as a
    sharp-interface observer sees it (the region c > 1/2, to second order in the interface
    width), without the phase dissolved in the gas. The Cahn–Hilliard bulk phases shift by
    O(Cn) from 0 and 1 (Gibbs–Thomson), so weighting by c itself counts a droplet's dissolved
    mass at the centroid of the gas: a droplet near a wall then "moves" toward the box centre
    while it dissolves (docs/studies/wall-condition.md#the-droplet-centroid)."""
    return ufl.max_value(ufl.min_value(2.0 * c - 0.5, 1.0), 0.0)
