"""The ALE momentum's two forms of the inertia (`numerics.ale_momentum`, forms.fluid.momentum) on
a moving unit square with known fields: the conservative one equals ∂t(J v) + J ∇ₓ·(v ⊗ (v − w)),
written here another way (the spatial divergence of the tensor, ∂t J from the map), and it
differs from the convective one by the (∇ₓ·v) v·φ that vanishes for a divergence-free v."""

import numpy as np
import pytest
import ufl
from dolfinx import fem, mesh as dmesh
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.forms import fluid
from fibrotaxis.forms.kinematics import ALEMap


@pytest.fixture(scope="module")
def square():
    return dmesh.create_unit_square(MPI.COMM_SELF, 8, 8)


def _vector(m, value):
    f = fem.Function(compat.function_space(m, "Lagrange", 2, (2,)))
    f.interpolate(value)
    return f


def _integral(form) -> float:
    return fem.assemble_scalar(fem.form(form))


def _fields(m, v_value):
    """A mesh map that shears and stretches (u, u_dot), v and v_dot, φ."""
    u = _vector(m, lambda x: np.vstack([0.2 * x[1] ** 2, 0.1 * x[0] * x[1]]))
    u_dot = _vector(m, lambda x: np.vstack([0.3 * x[0] * x[1], -0.2 * x[0] ** 2]))
    v = _vector(m, v_value)
    v_dot = _vector(m, lambda x: np.vstack([np.sin(x[1]), x[0] * x[1]]))
    phi = _vector(m, lambda x: np.vstack([1 + x[0] * x[1], np.cos(x[0])]))
    return u, u_dot, v, v_dot, phi


def _inertia(square, v_value, conservative):
    u, u_dot, v, v_dot, phi = _fields(square, v_value)
    ale = ALEMap.moving(u, u_dot)
    no_stress = ufl.as_matrix([[0.0, 0.0], [0.0, 0.0]])
    F = fluid.momentum(v, v_dot, 0.0, phi, no_stress, 1.0, ale, ufl.dx, conservative)
    return _integral(F), (u, u_dot, v, v_dot, phi, ale)


def test_the_conservative_inertia_is_the_rate_of_J_v_plus_the_flux_divergence(square):
    got, (u, u_dot, v, v_dot, phi, ale) = _inertia(
        square, lambda x: np.vstack([x[0] ** 2 + x[1], x[0] * x[1] ** 2]), True)
    flux = ufl.outer(v, v - u_dot)
    div_flux = ufl.as_vector([ufl.tr(ale.grad(flux[i, :])) for i in range(2)])   # ∂x_j T_ij
    J = ufl.det(ufl.Identity(2) + ufl.grad(u))
    J_dot = ufl.derivative(J, u, u_dot)          # d/dt det F(u(t)) along u_dot
    want = _integral(ufl.inner(J_dot * v + J * v_dot + J * div_flux, phi) * ufl.dx)
    assert got == pytest.approx(want, rel=1e-12)


def test_the_two_forms_differ_by_the_divergence_of_v_only(square):
    field = lambda x: np.vstack([x[0] ** 2 + x[1], x[0] * x[1] ** 2])   # noqa: E731
    convective, (_, _, v, _, phi, ale) = _inertia(square, field, False)
    conservative, _ = _inertia(square, field, True)
    extra = _integral(ale.div(v) * ufl.inner(v, phi) * ale.J * ufl.dx)
    assert abs(extra) > 1e-2 * abs(convective)
    assert conservative - convective == pytest.approx(extra, rel=1e-12)
    # on the reference mesh (no motion) a divergence-free v: the same inertia
    fixed = ALEMap.fixed(square)
    rotation = _vector(square, lambda x: np.vstack([-x[1] ** 2, x[0] ** 2]))   # ∇·v = 0
    args = (rotation, rotation, 0.0, phi, ufl.as_matrix([[0.0, 0.0], [0.0, 0.0]]), 1.0, fixed,
            ufl.dx)
    assert _integral(fluid.momentum(*args, True)) == pytest.approx(
        _integral(fluid.momentum(*args, False)), rel=1e-13)
