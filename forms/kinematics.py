"""Kinematics, written once.

Solid (reference configuration): F = I + ∇_X u, J = det F, C = FᵀF.

Fluid in ALE form on the reference mesh: the mesh map has deformation gradient F = I + ∇_X u
(u the mesh displacement), Jacobian J and velocity w = ∂t u. Spatial derivatives pull back as
∇ₓf = F⁻ᵀ∇_X f (scalar), ∇ₓv = ∇_X v F⁻¹ (vector), and dx = J dX. On a fixed mesh
(`ALEMap.fixed`) F = I, J = 1, w = 0 and the forms reduce to the Eulerian ones at no cost.

Axisymmetric (x the axis, y = r the radius): the measure carries the weight 2πr (2π dropped),
the divergence and the strain rate gain the hoop terms v_r / r.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import ufl


def deformation_gradient(u):
    """F = I + ∇_X u."""
    return ufl.Identity(len(u)) + ufl.grad(u)


def right_cauchy_green(F):
    """C = Fᵀ F."""
    return F.T * F


@dataclass(frozen=True)
class ALEMap:
    """The fluid mesh's map from the reference configuration (or the identity)."""
    F: Any
    Finv: Any
    J: Any
    w: Any                      # mesh velocity
    J_dot: Any = 0.0            # ∂t J = J tr(F⁻¹ ∇_X w)
    radius: Any = None          # axisymmetric: the radial coordinate (spatial), else None

    @classmethod
    def fixed(cls, mesh, axisymmetric: bool = False) -> "ALEMap":
        d = mesh.geometry.dim
        zero = ufl.as_vector([0.0] * d)
        r = ufl.SpatialCoordinate(mesh)[1] if axisymmetric else None
        return cls(F=ufl.Identity(d), Finv=ufl.Identity(d), J=1.0, w=zero, J_dot=0.0, radius=r)

    @classmethod
    def moving(cls, u, u_dot) -> "ALEMap":
        F = deformation_gradient(u)
        Finv = ufl.inv(F)
        J = ufl.det(F)
        return cls(F=F, Finv=Finv, J=J, w=u_dot, J_dot=J * ufl.tr(Finv * ufl.grad(u_dot)))

    @property
    def weight(self):
        """dx = weight dX: J, times r when axisymmetric."""
        return self.J if self.radius is None else self.J * self.radius

    def grad(self, f):
        """∇ₓ of a scalar (a vector) or of a vector (a matrix)."""
        if len(f.ufl_shape) == 0:
            return self.Finv.T * ufl.grad(f)
        return ufl.grad(f) * self.Finv

    def div(self, v):
        """∇ₓ·v (+ v_r / r axisymmetric)."""
        d = ufl.tr(self.grad(v))
        return d if self.radius is None else d + v[1] / self.radius
