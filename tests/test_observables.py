"""What a state measures (fibrotaxis.analysis.observables), exactly, on a small Fig. 3 mesh
whose state is set by hand: the integrands are then constant or linear, so each observable is
known in closed form from the box (the fluid [0, Lx] × [H, Ly] over the layer [0, Lx] × [0, H])."""

import numpy as np
import pytest
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import problem as P, scene
from fibrotaxis.analysis import observables as O
from meshtools import COARSE


@pytest.fixture(scope="module")
def problem():
    s = scene.load("fig3", {**COARSE, "numerics.eps": 80e-6, "numerics.h_far": 400e-6})
    return P.build(s, MPI.COMM_SELF)


def _state(problem, **fields):
    """The accepted state set to the given fields (name: a function of x for `interpolate`),
    every other field 0, the rates 0."""
    problem.ga.y_n.x.array[:] = 0.0
    problem.ga.ydot_n.x.array[:] = 0.0
    for name, value in fields.items():
        V, dofs = problem.fields.collapsed(name)
        f = fem.Function(V)
        f.interpolate(value)
        problem.ga.y_n.x.array[dofs] = f.x.array
    return problem


def _box(problem):
    (Lx, Ly), H = problem.meshdata.spec.box, problem.meshdata.spec.solid_thickness
    return Lx, Ly, H, Lx * (Ly - H), Lx * H        # ..., fluid area, solid area


def _const(*values):
    return lambda x: np.vstack([np.full(x.shape[1], v) for v in values]) if len(values) > 1 \
        else np.full(x.shape[1], values[0])


def test_mass_and_liquid_volume_of_a_uniform_phase(problem):
    Lx, Ly, H, fluid, _ = _box(problem)
    _state(problem, c=_const(0.25))
    assert O.mass(problem) == pytest.approx(0.25 * fluid, rel=1e-12)
    # χ(1/4) = 0: all gas, to the round-off of the quadrature sum (2e-16 on dolfinx 0.9)
    assert abs(O.liquid_volume(problem)) <= 1e-12 * fluid
    _state(problem, c=_const(0.5))
    assert O.liquid_volume(problem) == pytest.approx(0.5 * fluid, rel=1e-12)   # χ(1/2) = 1/2
    assert abs(O.mass_rate(problem)) <= 1e-12 * fluid


def test_mass_on_a_stretched_mesh_counts_the_deformed_area(problem):
    """u = (s X, 0): J = 1 + s, the deformed fluid (1 + s) times the reference one."""
    _, _, _, fluid, _ = _box(problem)
    s = 0.1
    _state(problem, c=_const(0.25), u=lambda x: np.vstack([s * x[0], 0 * x[0]]))
    assert O.mass(problem) == pytest.approx(0.25 * (1 + s) * fluid, rel=1e-12)


def test_centroid_of_the_liquid_is_the_deformed_fluid_box_centre(problem):
    Lx, Ly, H, _, _ = _box(problem)
    _state(problem, c=_const(1.0))
    assert O.centroid(problem) == pytest.approx([Lx / 2, (H + Ly) / 2], rel=1e-12)
    _state(problem, c=_const(1.0), u=_const(0.3, -0.05))        # a rigid translation
    assert O.centroid(problem) == pytest.approx([Lx / 2 + 0.3, (H + Ly) / 2 - 0.05], rel=1e-12)


def test_kinetic_energy_of_a_uniform_flow_and_no_elastic_energy_at_rest(problem):
    _, _, _, fluid, solid = _box(problem)
    v0 = 0.2
    _state(problem, v=_const(v0, 0.0), c=_const(0.5))
    e = O.energy(problem)
    rho_s = float(problem.k.solid.rho_s.value)
    assert e["kinetic"] == pytest.approx(0.5 * v0**2 * (fluid + rho_s * solid), rel=1e-12)
    assert abs(e["elastic"]) < 1e-14
    assert e["total"] == pytest.approx(sum(v for k, v in e.items() if k != "total"), rel=1e-14)


def test_max_speed_over_the_velocity_nodes(problem):
    Lx, _, _, _, _ = _box(problem)
    _state(problem, v=lambda x: np.vstack([x[0], 0 * x[0]]), c=_const(1.0))
    assert O.max_speed(problem) == pytest.approx(Lx, rel=1e-14)
    assert O.max_speed(problem, "liquid") == pytest.approx(Lx, rel=1e-14)
    assert O.max_speed(problem, "air") == 0.0                  # no node with c < 1/2


def test_point_value_at_a_node_and_none_elsewhere(problem):
    Lx, Ly, _, _, _ = _box(problem)
    _state(problem, u=lambda x: np.vstack([x[0], 2 * x[1]]))
    assert O.point_value(problem, "u", (Lx, Ly)) == pytest.approx([Lx, 2 * Ly], rel=1e-14)
    with pytest.raises(ValueError, match="no node of 'u'"):
        O.point_value(problem, "u", (0.123456, 1.234567))
