"""Mesh motion: the fluid mesh follows the solid by an extension of its displacement.

    ∫ k ω(X) ∇_X u : ∇_X ψ dX = 0 in the fluid,   u = solid displacement on the interface

k (`numerics.mesh_extension`) is small, so the extension barely perturbs the momentum it is
added to; ω = (|K| / h^d)^(−χ) with |K| the reference cell's area (volume) and h the mesh size
at the interfaces stiffens the small cells near the solid for χ > 0, which then move more
rigidly (χ = 0: harmonic extension).
"""

from __future__ import annotations

import ufl


def extension_weight(mesh, k, stiffening: float, h: float):
    """k (|K| / h^d)^(−χ), or k itself for χ = 0."""
    if stiffening == 0:
        return k
    return k * (ufl.CellVolume(mesh) / h**mesh.geometry.dim) ** (-stiffening)


def extension(u, psi, weight, dx):
    """∫ ω ∇_X u : ∇_X ψ dX."""
    return weight * ufl.inner(ufl.grad(u), ufl.grad(psi)) * dx
