"""The deformable solid in first-order form on the reference configuration (paper weak form
B^s, forms.solid): the displacement u (P2) and the velocity v (P2), the fluid's own v where
there is a fluid (one field, continuous across the interface: the kinematic condition; the
traction balance is natural). Without a fluid (the channel's CSM cases) the solid is alone.

    ∫ ρₛ ∂t v·φ + P(F) : ∇_X φ − ρₛ b·φ dX + ∫ (∂t u − v)·ψ dX = 0   (solid cells)

P = ∂W/∂F of the matrix and the fiber families (`fibers`); b the gravity, scaled by the load
of a continuation.
"""

from __future__ import annotations

import ufl

from fibrotaxis.forms.kinematics import deformation_gradient
from fibrotaxis.forms.solid import solid_momentum, stress_tangent
from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, choice, each, finite, open_interval, positive

from fibrotaxis.blocks.block import Block, Complement, Field

#: matrix strain energies of the solid (fibrotaxis.forms.solid)
MATERIALS = ("neo_hookean", "saint_venant_kirchhoff")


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
                        "matrix strain energy: the paper's neo-Hookean, or St. Venant-Kirchhoff "
                        "(Lame constants of E, nu; plane strain in 2D)"),
        "gravity": Key(list, None, each(finite, (2, 3)),
                       "body force per unit mass on the solid [m/s^2], a vector (default none)"),
    }},
    fields=(Field("u", "Lagrange", 2, vector=True, algebraic=False),
            Field("v", "Lagrange", 2, vector=True, algebraic=False)),
    term=term,
    schur=velocity_schur,
)
