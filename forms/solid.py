"""The solid: a compressible neo-Hookean matrix reinforced by fiber families active in tension
(or a St. Venant–Kirchhoff matrix, the Turek–Hron benchmark's material).

Strain energy (paper, Eqs. w_solidgeneral, w_iso, w_solid), d the space dimension::

    W     = W_vol + W_iso + Σ_families W_aniso
    W_vol = κ/2 (½ (J² − 1) − ln J)
    W_iso = μ/2 (J^(−2/d) tr C − d)      (or plane strain of the 3D law, PlaneStrainNeoHookean)
    W_aniso = k₁/k₂ (exp(k₂ ⟨H − 1⟩²) − 1),   H = tr(C A) = d₀·C d₀,   A = d₀ ⊗ d₀

⟨·⟩ is the positive part: fibers carry no load in compression (H < 1). St. Venant–Kirchhoff::

    W_SVK = μ tr(E²) + λ/2 (tr E)²,   E = (C − I)/2

P = ∂W/∂F (= 2F ∂W/∂C)
comes from UFL, so the energy is written once. Moduli may be numbers, `fem.Constant`s or UFL
expressions of X (a stiffness gradient); every modulus is in the stress unit of the caller (the
scaled runs use ρU², see `fibrotaxis.parameters`).

Note on d = 2: W_iso with J^(−2/d) makes the 2D model a 2D continuum with bulk modulus κ and
shear modulus μ (σ ≈ κ tr ε I + 2μ dev₂ ε at small strain), which is not plane strain of the 3D
material with the same E, ν; the tests check each against its own linearisation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import ufl

from fibrotaxis.forms.kinematics import deformation_gradient, right_cauchy_green

__all__ = ["NeoHookean", "PlaneStrainNeoHookean", "SaintVenantKirchhoff", "FiberFamily",
           "FiberReinforced", "first_piola", "stress_tangent", "solid_momentum", "EXP_MAX", "bulk_shear_from_E_nu"]

#: exponents k₂⟨H−1⟩² beyond this are continued by a quadratic Taylor expansion of exp, so the
#: residual stays finite (e^200 ≈ 7e86: any such state is far outside the model's validity and
#: is reported as an error by `fibrotaxis.analysis.diagnostics.solid_health`).
EXP_MAX = 200.0


def bulk_shear_from_E_nu(E, nu):
    """κ = E / (3 (1 − 2ν)), μ = E / (2 (1 + ν)) (the paper's definitions of E and ν)."""
    return E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu))


@dataclass(frozen=True)
class NeoHookean:
    """Compressible neo-Hookean matrix: W_vol + W_iso."""
    kappa: Any
    mu: Any

    def strain_energy(self, F):
        return self.volumetric(ufl.det(F)) + self.isochoric(F)

    def volumetric(self, J):
        """W_vol = κ/2 (½ (J² − 1) − ln J)."""
        return self.kappa / 2 * ((J**2 - 1) / 2 - ufl.ln(J))

    def isochoric(self, F):
        """W_iso = μ/2 (J^(−2/d) tr C − d)."""
        d = F.ufl_shape[0]
        return self.mu / 2 * (ufl.det(F) ** (-2 / d) * ufl.tr(right_cauchy_green(F)) - d)


@dataclass(frozen=True)
class PlaneStrainNeoHookean(NeoHookean):
    """The 3D neo-Hookean law in plane strain (F₃₃ = 1, so J₃ = J and tr C₃ = tr C + 1), a 2D
    alternative to the paper's d = 2 split: W_vol as above, W_iso = μ/2 (J^(−2/3) (tr C + 1) − 3).
    At small strain σ = λ tr ε I + 2μ ε with the 3D λ = κ − 2μ/3."""

    def isochoric(self, F):
        if F.ufl_shape[0] != 2:
            raise ValueError("plane strain is a 2D law")
        return self.mu / 2 * (ufl.det(F) ** (-2 / 3) * (ufl.tr(right_cauchy_green(F)) + 1) - 3)


@dataclass(frozen=True)
class SaintVenantKirchhoff:
    """W = μ tr(E²) + λ/2 (tr E)² with the Green–Lagrange strain E. In 2D, with the 3D Lamé
    constants λ = Eν/((1 + ν)(1 − 2ν)), μ = E/(2(1 + ν)), this is plane strain exactly (E₃₃ = 0)."""
    lmbda: Any
    mu: Any

    def strain_energy(self, F):
        E = (right_cauchy_green(F) - ufl.Identity(F.ufl_shape[0])) / 2
        return self.mu * ufl.tr(E * E) + self.lmbda / 2 * ufl.tr(E) ** 2


def positive_part(x, delta: float = 0.0):
    """⟨x⟩ = max(x, 0); with δ > 0 the C¹ ramp 0 (x ≤ 0), x²/(2δ) (0 < x < δ), x − δ/2 (x ≥ δ):
    no energy and no stress at x ≤ 0 (no prestress of the reference state) and a continuous
    tangent at x = 0, where the sharp switch jumps."""
    if delta == 0.0:
        return ufl.conditional(ufl.gt(x, 0), x, 0)
    return ufl.conditional(ufl.le(x, 0), 0,
                           ufl.conditional(ufl.lt(x, delta), x**2 / (2 * delta), x - delta / 2))


def safe_exp(x, x_max: float = EXP_MAX):
    """exp(x) for x < x_max, its quadratic Taylor continuation beyond (finite, C²)."""
    s = x - x_max
    return ufl.conditional(ufl.lt(x, x_max), ufl.exp(x), ufl.exp(x_max) * (1 + s + s**2 / 2))


@dataclass(frozen=True)
class FiberFamily:
    """One fiber family along the reference unit vector d₀, active in tension only.

    delta: width of the smoothed switch (0: sharp, as in the paper)."""
    k1: Any
    k2: Any
    direction: Sequence[float] | Any
    delta: float = 0.0

    def stretch_invariant(self, F):
        """H = tr(C A) = d₀·C d₀ (the squared fiber stretch)."""
        a = ufl.as_vector(self.direction) if isinstance(self.direction, (list, tuple)) \
            else self.direction
        return ufl.inner(right_cauchy_green(F) * a, a)

    def exponent(self, F):
        """k₂ ⟨H − 1⟩²."""
        return self.k2 * positive_part(self.stretch_invariant(F) - 1, self.delta) ** 2

    def strain_energy(self, F):
        return self.k1 / self.k2 * (safe_exp(self.exponent(F)) - 1)


@dataclass(frozen=True)
class FiberReinforced:
    """Matrix + fiber families (none: the isotropic solid)."""
    matrix: NeoHookean | SaintVenantKirchhoff
    fibers: tuple[FiberFamily, ...] = field(default=())

    def strain_energy(self, F):
        return self.matrix.strain_energy(F) + sum(f.strain_energy(F) for f in self.fibers)


def first_piola(material, F):
    """P = ∂W/∂F."""
    F = ufl.variable(F)
    return ufl.diff(material.strain_energy(F), F)


def stress_tangent(material, F, dF):
    """dP = (∂P/∂F) : dF, the first Piola stress linearised at F in the direction dF (the
    solid's stiffness, for preconditioners)."""
    F = ufl.variable(F)
    A = ufl.diff(ufl.diff(material.strain_energy(F), F), F)      # ∂²W/∂F∂F
    i, j, k, l = ufl.indices(4)
    return ufl.as_tensor(A[i, j, k, l] * dF[k, l], (i, j))


def solid_momentum(u, v, u_dot, v_dot, w, psi, material, rho_s, dx, traction=None, ds=None,
                   body_force=None):
    """Solid dynamics in first-order form on the reference configuration (weak form B^s)::

        ∫ ρₛ ∂t v · w + P(F) : ∇w dX − ∫ t̄ · w dS − ∫ ρₛ b · w dX  +  ∫ (∂t u − v) · ψ dX  = 0

    u, v: displacement and velocity (stage values); u_dot, v_dot their rates; w, ψ test
    functions; t̄ an optional reference traction on ds; b an optional body force per unit mass
    (gravity)."""
    F = deformation_gradient(u)
    inertia = rho_s * ufl.inner(v_dot, w) * dx                    # ρₛ ∂t v · w
    stress = ufl.inner(first_piola(material, F), ufl.grad(w)) * dx  # P : ∇w
    kinematic = ufl.inner(u_dot - v, psi) * dx                     # ∂t u = v
    residual = inertia + stress + kinematic
    if traction is not None:
        residual -= ufl.inner(traction, w) * ds                    # applied traction
    if body_force is not None:
        residual -= rho_s * ufl.inner(body_force, w) * dx          # ρₛ b (gravity)
    return residual
