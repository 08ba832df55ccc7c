"""Mesh motion: the fluid mesh follows the solid by the extension of u into the fluid
(forms.mesh_motion), weighted by `numerics.mesh_extension`, stiffened near the solid by
`numerics.mesh_stiffening` and where compressed by `numerics.mesh_jacobian_stiffening`. With it
the fluid's equations are in ALE form on the reference mesh."""

from __future__ import annotations

from fibrotaxis.forms import mesh_motion

from fibrotaxis.blocks.block import Block


def term(ctx):
    numerics = ctx.scene["numerics"]
    weight = mesh_motion.extension_weight(ctx.mesh, ctx.k.mesh.extension,
                                          numerics["mesh_stiffening"], ctx.h_interface, ctx.ale.J,
                                          numerics["mesh_jacobian_stiffening"])
    return mesh_motion.extension(ctx.Y.u, ctx.test.u, weight, ctx.dx_fluid)


BLOCK = Block(
    name="mesh_motion",
    doc="ALE mesh motion: the fluid mesh follows the solid (extension of u)",
    needs=("solid", "navier_stokes"),
    term=term,
)
