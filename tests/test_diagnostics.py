"""Diagnostics of a state (fibrotaxis.analysis.diagnostics), exactly, on small unit-square
meshes with known fields: det F and the fiber exponent of a known displacement, the level set
of a linear field, circles and caps, the deformed surface, the energy budget and a periodic
signal's numbers."""

import math

import numpy as np
import pytest
from dolfinx import fem, mesh as dmesh
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.analysis import diagnostics as D
from fibrotaxis.forms.solid import EXP_MAX, FiberFamily, FiberReinforced, NeoHookean

MATERIAL = FiberReinforced(NeoHookean(1.0, 1.0), (FiberFamily(1.0, 3.0, [1.0, 0.0]),))


@pytest.fixture(scope="module")
def square():
    return dmesh.create_unit_square(MPI.COMM_SELF, 6, 6)


def _function(m, degree, value, shape=()):
    f = fem.Function(compat.function_space(m, "Lagrange", degree, shape))
    f.interpolate(value)
    return f


def test_det_F_and_the_fiber_exponent_of_a_known_displacement(square):
    """u = (−0.4 x², 0): J = 1 − 0.8 x, least at x = 1; the fibers along x stretch by
    H = J² (compressed fibers, H < 1, carry no exponent)."""
    u = _function(square, 2, lambda x: np.vstack([-0.4 * x[0] ** 2, 0 * x[0]]), (2,))
    health = D.solid_health(u, MATERIAL)
    assert health.min_J == pytest.approx(0.2, rel=1e-12) and health.max_fiber_exponent == 0.0
    s = 0.1                                                    # a uniform stretch: H = (1 + s)²
    u = _function(square, 2, lambda x: np.vstack([s * x[0], 0 * x[0]]), (2,))
    health = D.solid_health(u, MATERIAL)
    assert health.min_J == pytest.approx(1 + s, rel=1e-12)
    assert health.max_fiber_exponent == pytest.approx(3.0 * ((1 + s) ** 2 - 1) ** 2, rel=1e-12)


def test_the_solid_health_check_names_what_left_the_range():
    D.SolidHealth(min_J=0.5, max_fiber_exponent=1.0).check()
    with pytest.raises(D.SolidBreakdown, match="collapsed: min det F = 0.0001"):
        D.SolidHealth(min_J=1e-4, max_fiber_exponent=1.0).check()
    with pytest.raises(D.SolidBreakdown, match="fiber law overflow"):
        D.SolidHealth(min_J=0.5, max_fiber_exponent=EXP_MAX).check()


def test_level_set_of_a_linear_field_and_its_displaced_points(square):
    """c = x + 0.05 crosses 1/2 on the line x = 0.45, between the nodes (P1 is exact there):
    on the 7 horizontal edges and the 6 diagonals that cross it; u = (0.1, 0.2) moves it."""
    c = _function(square, 1, lambda x: x[0] + 0.05)
    points = D.level_set_points(c)
    assert np.allclose(points[:, 0], 0.45, atol=1e-14) and len(points) == 13
    u = _function(square, 1, lambda x: np.vstack([0.1 + 0 * x[0], 0.2 + 0 * x[0]]), (2,))
    moved = D.level_set_points(c, displacement=u)
    assert np.allclose(np.sort(moved, axis=0), np.sort(points + [0.1, 0.2], axis=0), atol=1e-12)
    # on the edges in the plane y = 0 only, without y: the one crossing there
    assert D.level_set_points(c, plane=(1, 0.0)) == pytest.approx(np.array([[0.45]]), abs=1e-14)


def test_crossings_along_a_boundary_line(square):
    c = _function(square, 1, lambda x: x[0] ** 2)            # P1: linear between the nodes
    V = c.function_space
    dofs = fem.locate_dofs_geometrical(V, lambda x: np.isclose(x[1], 0.0))
    x = V.tabulate_dof_coordinates()[dofs, 0]
    # nodes at k/6: c = 16/36 and 25/36 at x = 4/6 and 5/6, between which it crosses 1/2
    crossing, = D.crossings_along(c, dofs[np.argsort(x)])
    assert crossing == pytest.approx(4 / 6 + (1 / 2 - 16 / 36) / (9 / 36) / 6, rel=1e-12)


def test_a_circle_and_the_contact_angle_of_an_exact_cap():
    centre, radius = np.array([0.3, -0.2]), 0.7
    phi = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    ring = centre + radius * np.column_stack([np.cos(phi), np.sin(phi)])
    c, r = D.fit_circle(ring)
    assert c == pytest.approx(centre, abs=1e-12) and r == pytest.approx(radius, rel=1e-12)
    theta = D.contact_angle(ring, y_wall=0.0, exclude=0.05)[0]   # cos θ = (0 − y_c) / R
    assert theta == pytest.approx(math.degrees(math.acos(0.2 / 0.7)), rel=1e-12)
    with pytest.raises(ValueError, match="contour points above the wall"):
        D.contact_angle(ring, y_wall=0.49, exclude=0.0)


def test_apparent_angles_on_a_flat_surface_are_the_cap_angle():
    theta = math.radians(110)
    R, H = 1.0, 0.5
    yc = H - R * math.cos(theta)
    phi = np.linspace(-math.pi / 2 + (math.pi - theta), 3 * math.pi / 2 - (math.pi - theta), 200)
    cap = np.column_stack([R * np.cos(phi), yc + R * np.sin(phi)])
    X = np.linspace(-2, 2, 81)
    flat = np.column_stack([X, X, np.full_like(X, H), 0 * X])
    half_base = R * math.sin(theta)
    a_l, a_r, centre, radius = D.apparent_angles(cap, flat, (-half_base, half_base), 0.05)
    assert a_l == pytest.approx(110, rel=1e-9) and a_r == pytest.approx(110, rel=1e-9)
    assert radius == pytest.approx(R, rel=1e-12)


def test_the_ridge_tips_of_a_known_displacement(square):
    """u = (s x², 0) on the cells below y = 1/2 (the "solid", surface y = 1/2): H − 1 =
    (1 + 2 s x)² − 1 and |∇u| = 2 s x, exact at the DG2 nodes (every 1/12): their largest
    within r = 0.2 of x = 0.5 are at x = 8/12; no solid cells: zeros."""
    s = 0.05
    u = _function(square, 2, lambda x: np.vstack([s * x[0] ** 2, 0 * x[0]]), (2,))
    tdim = square.topology.dim
    below = dmesh.locate_entities(square, tdim, lambda x: x[1] <= 0.5 + 1e-12)
    tips = D.RidgeTips(u.function_space, MATERIAL, below, 0.5)
    (strain, grad), = tips(u, [0.5], 0.2)
    x = 8 / 12
    assert strain == pytest.approx((1 + 2 * s * x) ** 2 - 1, rel=1e-12)
    assert grad == pytest.approx(2 * s * x, rel=1e-12)
    assert D.RidgeTips(u.function_space, MATERIAL, np.zeros(0, dtype=np.int32), 0.5)(
        u, [0.5], 0.2) == [(0.0, 0.0)]


def test_surface_profile_of_a_known_displacement(square):
    u = _function(square, 2, lambda x: np.vstack([0.01 * x[0], 0.1 * x[0] * (1 - x[0])]), (2,))
    V = u.function_space
    dofs = fem.locate_dofs_geometrical(V, lambda x: np.isclose(x[1], 1.0))
    rows = D.surface_profile(u, dofs, y_surface=1.0)
    X = np.arange(13) / 12                                    # the P2 nodes on y = 1
    assert rows == pytest.approx(np.column_stack([X, 1.01 * X, 1 + 0.1 * X * (1 - X),
                                                  0.1 * X * (1 - X)]), abs=1e-12)


def test_the_largest_facet_near_a_point(square):
    tdim = square.topology.dim
    square.topology.create_connectivity(tdim - 1, tdim)
    facets = dmesh.locate_entities_boundary(square, tdim - 1, lambda x: np.isclose(x[1], 0.0))
    tags = dmesh.meshtags(square, tdim - 1, facets, np.full(len(facets), 7, dtype=np.int32))
    assert D.facet_size_near(square, tags, 7, [0.5], 0.2) == pytest.approx(1 / 6, rel=1e-12)
    assert math.isnan(D.facet_size_near(square, tags, 7, [5.0], 0.2))


def test_energy_budget_of_a_known_law():
    """E = 1 − t² with D = 2t, S = 0: dE/dt = −D holds, the residual is the trapezoidal
    rule's error alone (0 for the linear D)."""
    t = np.linspace(0, 1, 11)
    budget = D.energy_budget(t, 1 - t**2, 2 * t, 0 * t)
    assert budget["dissipated"] == pytest.approx(1.0, rel=1e-14)
    assert budget["source_work"] == 0.0 and abs(budget["residual"]) < 1e-14


def test_oscillation_of_a_sampled_sine():
    """3 + 2 sin(2π 5 t) sampled at 40 points per period, its peaks among them."""
    t = np.arange(0, 2.0 + 1e-12, 1 / 200)
    signal = D.oscillation(t, 3 + 2 * np.sin(2 * np.pi * 5 * t))
    assert signal["mean"] == pytest.approx(3, abs=1e-12)
    assert signal["amplitude"] == pytest.approx(2, abs=1e-12)
    assert signal["frequency"] == pytest.approx(5, rel=1e-12)
    with pytest.raises(ValueError, match="periods in the series"):
        D.oscillation(t[:30], np.sin(2 * np.pi * 5 * t[:30]), periods=2)
