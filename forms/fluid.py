"""Incompressible Navier–Stokes in ALE form (paper Eqs. nsch_ale, weak form B^f), dimensionless.

    ∇ₓ·v = 0
    ∂t v|_X + (∇ₓv)(v − w) = ∇ₓ·σ,      σ = −p I + 2 η* ∇ₓˢv [+ σ_K]

with one density (1 in these units), η* the dimensionless viscosity (Oh² G(c) for the
two-phase mixture) and σ_K an extra stress (the Korteweg stress of the phase field). Written on
the reference mesh through an :class:`~fibrotaxis.forms.kinematics.ALEMap`.
"""

from __future__ import annotations

import ufl


def mixture_viscosity(c, Oh2, eta_hat):
    """η* = Oh² G(c), G(c) = c + (1 − c)/η̂, with c clamped to [0, 1]: phase-field undershoots
    of −1/(η̂ − 1) (−1.3e-5 for glycerol in air) would otherwise make the air's viscosity
    negative."""
    c01 = ufl.max_value(ufl.min_value(c, 1.0), 0.0)
    return Oh2 * (c01 + (1 - c01) / eta_hat)


def incompressibility(v, q, ale, dx):
    """∫ q ∇ₓ·v dx."""
    return q * ale.div(v) * ale.weight * dx


def cauchy_stress(v, p, viscosity, ale, extra=None):
    """σ = −p I + 2 η* ∇ₓˢv (+ extra)."""
    d = len(v)
    sigma = -p * ufl.Identity(d) + 2 * viscosity * ufl.sym(ale.grad(v))
    return sigma if extra is None else sigma + extra


#: δ of the shifted pressure Laplacian L_p + δ M (lengths in R): it lifts the Neumann
#: Laplacian's constant null space; the preconditioned spectrum is the same for δ <= 0.1
#: (docs/studies/block-preconditioning.md#the-pressures-schur-complement)
LAPLACIAN_SHIFT = 1e-2


def pressure_schur(p, q, viscosity, rate_factor, ale, dx):
    """Two forms whose inverses, summed, approximate the inverse of the pressure's Schur
    complement S = B A⁻¹ Bᵀ, A ≈ κ M + η* L the momentum's Jacobian (κ the integrator's rate
    factor; Cahouet & Chabard 1988):

        S⁻¹ ≈ M_{1/η*}⁻¹ + κ (L_p + δ M)⁻¹

    the viscous limit the pressure mass weighted by 1/η* (which follows the viscosity contrast
    across the interface), the inertial one the pressure Laplacian. Steady (κ None): the
    viscous one alone."""
    viscous = p * q / viscosity * ale.weight * dx                        # M_{1/η*}
    if rate_factor is None:
        return [viscous]
    laplacian = ufl.inner(ale.grad(p), ale.grad(q)) + LAPLACIAN_SHIFT * p * q
    return [viscous, laplacian / rate_factor * ale.weight * dx]         # (L_p + δ M)/κ


def gradient_outflow(v, phi, viscosity, n, ds):
    """− ∫ η* (∇v)ᵀn · φ ds on a fixed outlet: with it the natural condition of the symmetric
    form, σn = 0, becomes the do-nothing condition of the gradient form, (η* ∇v − p I) n = 0,
    which a parabolic outflow meets exactly."""
    return -viscosity * ufl.inner(ufl.grad(v).T * n, phi) * ds


def momentum(v, v_dot, p, phi, sigma, viscosity, ale, dx, conservative=False):
    """∫ [∂t v + (∇ₓv)(v − w)]·φ + σ : ∇ₓφ dx (+ the hoop term (−p + 2η* v_r/r) φ_r/r when
    axisymmetric). `conservative`: the inertia as [∂t(J v)|_X / J + ∇ₓ·(v ⊗ (v − w))]·φ,
    which with ∂t J = J ∇ₓ·w (the ALE map's own, exactly) is the convective one plus
    (∇ₓ·v) v·φ: the same in the continuum, not for a discrete v that is divergence-free only
    weakly."""
    inertia = ufl.inner(v_dot + ale.grad(v) * (v - ale.w), phi)     # ∂t v|_X + (∇ₓv)(v − w)
    if conservative:
        inertia += ale.div(v) * ufl.inner(v, phi)                    # (∇ₓ·v) v·φ
    stress = ufl.inner(sigma, ale.grad(phi))                         # σ : ∇ₓφ
    if ale.radius is not None:
        r = ale.radius
        stress += (-p + 2 * viscosity * v[1] / r) * phi[1] / r      # σ_θθ φ_r / r
    return (inertia + stress) * ale.weight * dx
