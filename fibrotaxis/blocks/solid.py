"""The deformable solid in first-order form on the reference configuration (paper weak form
B^s, forms.solid): the displacement u and the velocity v (P2; `numerics.velocity_degree`), the
fluid's own v where there is a fluid (one field, continuous across the interface: the
kinematic condition; the traction balance is natural). Without a fluid (the channel's CSM
cases) the solid is alone.

    ∫ ρₛ ∂t v·φ + P(F) : ∇_X φ − ρₛ b·φ dX + ∫ (∂t u − v)·ψ dX = 0   (solid cells)

P = ∂W/∂F of the matrix and the fiber families (`fibers`); b the gravity, scaled by the load
of a continuation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import ufl

from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.forms.solid import solid_momentum, stress_tangent
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, choice, each, finite, open_interval, positive

from fibrotaxis.blocks.block import Block, Complement, Field, Scaled, Scales

#: matrix strain energies of the solid (fibrotaxis.forms.solid)
MATERIALS = ("neo_hookean", "neo_hookean_plane_strain", "saint_venant_kirchhoff")
#: the neo-Hookean bulk modulus κ from E and ν: the paper's formulas give E/(3(1 − 2ν)); its
#: printed P* has (1 + ν) there, i.e. κ = E/(3(1 + ν)) (docs/model.md)
BULK_MODULUS = {"3d": lambda E, nu: E / (3 * (1 - 2 * nu)),
                "printed_stress": lambda E, nu: E / (3 * (1 + nu))}


class Profile(NamedTuple):
    """A modulus linear in x between the box's ends (a stiffness gradient): its two end values."""

    left: float
    right: float


@dataclass(frozen=True)
class SolidParams:
    """The solid in the stress unit (ρU², the channel's ρ_f Ū²): density ratio ρₛ*, shear
    modulus μ* and the neo-Hookean bulk modulus κ* or the St. Venant–Kirchhoff Lamé λ* (the
    other None), each a `Profile` when E varies; gravity g* (channel only) and the layer's
    thickness (droplet scenes only), else None."""

    rho_s: float
    mu: float | Profile
    kappa: float | Profile | None
    lmbda: float | Profile | None
    gravity: tuple[float, ...] | None
    thickness: float | None


def _per_end(values: list):
    """One value, or the (left, right) `Profile` of a linear E profile."""
    return values[0] if len(values) == 1 else Profile(*values)


def scaled(s: dict, scales: Scales) -> SolidParams:
    """Density ratio, shear and bulk moduli (or Lamé's λ for St. Venant–Kirchhoff) in the stress
    unit, per end of the profile when E varies; gravity in L/T² (g L/U²), the thickness in L."""
    sol, stress = s["solid"], scales.stress
    nu = sol["nu"]
    Es = (sol["E"],) if sol["E"] is not None else (sol["E_left"], sol["E_right"])
    mu = _per_end([E / (2 * (1 + nu)) / stress for E in Es])
    kappa = lmbda = None
    if sol["material"] == "saint_venant_kirchhoff":
        lmbda = _per_end([E * nu / ((1 + nu) * (1 - 2 * nu)) / stress for E in Es])
    else:
        bulk = BULK_MODULUS[sol["bulk_modulus"]]
        kappa = _per_end([bulk(E, nu) / stress for E in Es])
    g, t = scales.gravity, s["geometry"]["solid_thickness"]
    return SolidParams(rho_s=sol["rho_s"] / scales.density, mu=mu, kappa=kappa, lmbda=lmbda,
                       gravity=tuple(x * scales.length / scales.velocity**2 for x in g)
                       if g is not None else None,
                       thickness=t / scales.length if t is not None else None)


def stiffness(s: dict) -> str | None:
    """The solid's modulus: uniform E, or a linear profile from E_left to E_right."""
    solid = s["solid"]
    uniform = solid["E"] is not None
    profile = solid["E_left"] is not None or solid["E_right"] is not None
    if uniform == profile or (profile and None in (solid["E_left"], solid["E_right"])):
        return "'solid': give either E (uniform) or both E_left and E_right (linear in x)"
    return None


def material_consistent(s: dict) -> str | None:
    """The 3D neo-Hookean law in plane strain is a 2D material; St. Venant–Kirchhoff has no
    bulk modulus of its own."""
    sol = s["solid"]
    if sol["material"] == "neo_hookean_plane_strain" and len(s["geometry"]["box"]) != 2:
        return "'solid.material' = 'neo_hookean_plane_strain' is a 2D law: this box is 3D"
    if sol["material"] == "saint_venant_kirchhoff" and sol["bulk_modulus"] != "3d":
        return ("'solid.bulk_modulus' must be '3d' for 'solid.material' = "
                "'saint_venant_kirchhoff' (its Lame constants come from E, nu)")
    return None


def term(ctx):
    Y, Yd, k = ctx.Y, ctx.Yd, ctx.k.solid
    gravity = k.load * k.gravity if k.gravity is not None else None
    F = solid_momentum(Y.u, Y.v, Yd.u, Yd.v, ctx.test.v, ctx.test.u, ctx.material, k.rho_s,
                       ctx.dx_solid, body_force=gravity)
    if not ctx.uses("navier_stokes"):
        # alone, u and v are pinned in the fluid cells: a zero-weighted term over them puts
        # their rows in the matrix's sparsity, where the conditions set the unit diagonal
        F += ctx.constant(0.0) * ufl.inner(Y.v, ctx.test.v) * ctx.dx_fluid
    return F


def velocity_schur(ctx, test, trial):
    """The velocity's Schur complement, the displacement eliminated: the kinematic equation
    ∂t u = v ties u to v/κ within a step in the solid (A_uu = α_f κ M, A_uv = −α_f M there),
    so S = A_vv − A_vu A_uu⁻¹ A_uv = A_vv + (α_f/κ) K, K the stiffness ∂P/∂F at the state:

        ∫ (α_f/κ) (∂P/∂F : ∇_X δv) : ∇_X φ dX   (solid cells)

    (the ALE terms of the fluid, which depend on the mesh's motion, left out; measured: a
    relative error of 3e-4 in S x against 0.4 for PETSc's diagonal approximation, 'selfp';
    docs/studies/block-preconditioning.md). Nothing when steady (no rate ties u to v)."""
    if ctx.rate_factor is None:
        return {}
    dP = stress_tangent(ctx.material, deformation_gradient(ctx.Y.u), ufl.grad(trial.v))
    stiffness = ctx.value_factor / ctx.rate_factor * ufl.inner(dP, ufl.grad(test.v)) * ctx.dx_solid
    return {"v": Complement((stiffness,), after=("u",), kind="added")}


BLOCK = Block(
    name="solid",
    doc="hyperelastic solid (u P2) sharing the fluid's velocity",
    sections=("solid",),
    keys={"solid": {
        "rho_s": Key(FLOAT, REQUIRED, positive, "solid reference density [kg/m^3]"),
        "E": Key(FLOAT, None, positive, "Young's modulus of the matrix [Pa] (uniform)"),
        "E_left": Key(FLOAT, None, positive, "Young's modulus at x = 0 [Pa] (linear profile)"),
        "E_right": Key(FLOAT, None, positive, "Young's modulus at x = box[0] [Pa] (linear profile)"),
        "nu": Key(FLOAT, REQUIRED, open_interval(-1.0, 0.5), "Poisson's ratio of the matrix"),
        "material": Key(str, "neo_hookean", choice(*MATERIALS),
                        "matrix strain energy: the paper's neo-Hookean (in 2D its d = 2 "
                        "isochoric split), the 3D neo-Hookean in plane strain (2D only), or St. "
                        "Venant-Kirchhoff (Lame constants of E, nu; plane strain in 2D)"),
        "bulk_modulus": Key(str, "3d", choice(*BULK_MODULUS),
                            "the neo-Hookean bulk modulus: E/(3(1-2nu)) from the paper's "
                            "formulas, or E/(3(1+nu)), whose stress is the printed P*'s "
                            "volumetric term Oh^2 (rho1/rho_s)/(6 zeta (1+nu)) F (J^2-1) C^-1"),
        "gravity": Key(list, None, each(finite, (2, 3)),
                       "body force per unit mass on the solid [m/s^2], a vector (default none)"),
    }},
    rules=(stiffness, material_consistent),
    scaled=Scaled("solid", scaled, constants=False),
    fields=(Field("u", "Lagrange", 2, vector=True, algebraic=False),
            Field("v", "Lagrange", 2, vector=True, algebraic=False)),
    term=term,
    schur=velocity_schur,
)
