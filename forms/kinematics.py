"""Kinematics, written once: F = I + ∇_X u, J = det F, C = FᵀF (reference configuration)."""

import ufl


def deformation_gradient(u):
    """F = I + ∇_X u."""
    return ufl.Identity(len(u)) + ufl.grad(u)


def right_cauchy_green(F):
    """C = Fᵀ F."""
    return F.T * F
