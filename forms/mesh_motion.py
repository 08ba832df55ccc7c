"""Mesh motion: the fluid mesh follows the solid by an extension of its displacement.

    ∫ k ω(X) ∇_X u : ∇_X ψ dX = 0 in the fluid,   u = solid displacement on the interface

k (`numerics.mesh_extension`) is small, so the extension barely perturbs the momentum it is
added to; ω = (|K| / h^d)^(−χ) J^(−ξ) with |K| the reference cell's area (volume), h the mesh
size at the interfaces and J = det(I + ∇_X u) the mesh map's Jacobian:

- χ > 0 stiffens the small cells near the solid, which then move more rigidly;
- ξ > 0 stiffens a cell as it is compressed (Jacobian-based stiffening, Stein, Tezduyar &
  Benney 2003), so that a sharp bump of the wall (the ridge under a contact line) is passed on
  to the cells above it instead of flattening the one on its tip;
- χ = ξ = 0: the harmonic extension.
"""

from __future__ import annotations

import ufl


def extension_weight(mesh, k, stiffening: float, h: float, J=None, jacobian_stiffening: float = 0.0):
    """k (|K| / h^d)^(−χ) J^(−ξ), J the mesh map's Jacobian; the factors with a zero exponent
    are left out."""
    weight = k
    if stiffening:
        weight = weight * (ufl.CellVolume(mesh) / h**mesh.geometry.dim) ** (-stiffening)
    if jacobian_stiffening:
        weight = weight * J ** (-jacobian_stiffening)
    return weight


def extension(u, psi, weight, dx):
    """∫ ω ∇_X u : ∇_X ψ dX."""
    return weight * ufl.inner(ufl.grad(u), ufl.grad(psi)) * dx
