"""A problem rebuilt on another mesh with its state carried over (fibrotaxis.problem.transfer):
on the same mesh the state is copied exactly and the run continues bitwise as without the
transfer; on another mesh each field is interpolated, with the error of its source mesh's
interpolant (order 2 in h for the P1 fields, 3 for the P2 velocity, in L2), and the phase
field keeps its mass exactly, with a zero rate."""

import math

import numpy as np
import pytest
import ufl
from dolfinx import fem

from fibrotaxis import compat, problem as P, scene
from fibrotaxis.analysis import observables as O
from fibrotaxis.time.stepping import FixedSteps, march, step
from meshtools import COARSE

#: uniform meshes of the rigid droplet's box (5 R × 2.5 R), eps wide enough for h = 80 µm; at
#: that eps the cap's contact lines start 1.3 eps from the side walls, inside the run's stop
#: there (droplet.stop_at_wall), which these meshes, never run, do without
UNIFORM = {"numerics.eps": 190e-6, "droplet.stop_at_wall": 0.0}


def _uniform(h):
    return P.build(scene.load("rigid_droplet", dict(UNIFORM, **{
        "numerics.h_interface": h, "numerics.h_far": h})))


def test_same_mesh_is_an_exact_restart():
    """Fig. 3 (coarse, 3 steps), carried over to its own mesh: state, rates, step history and
    the tracked J c equal; the next step on both gives the same state to the last bit."""
    s = scene.load("fig3", {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3,
                            "numerics.time_stepping": "fixed", "outputs.pictures": False})
    old = P.build(s)
    P.set_initial_state(old)
    solver = P.newton_solver(old)
    march(old.ga, solver, 3 * 5e-5 / old.dimless.time, FixedSteps(5e-5 / old.dimless.time, 1.0))
    new = P.transfer(old, old.meshdata)
    assert new.ga.t == old.ga.t and len(new.ga.history) == 2
    for a, b in [(new.ga.y_n, old.ga.y_n), (new.ga.ydot_n, old.ga.ydot_n)] + \
            [(x[1], y[1]) for x, y in zip(new.ga.tracked, old.ga.tracked)]:
        assert np.array_equal(a.x.array, b.x.array)
    assert step(old.ga, solver).converged and step(new.ga, P.newton_solver(new)).converged
    assert np.array_equal(new.ga.y_n.x.array, old.ga.y_n.x.array)


FIELDS = {  # smooth fields on the box (lengths in R), one per field of the rigid droplet; v
    # vanishes on the walls, as the carried state's conditions then make it
    "v": lambda x: ufl.as_vector([ufl.sin(ufl.pi * x[0] / 5) * ufl.sin(ufl.pi * x[1] / 2.5),
                                  0.1 * ufl.sin(2 * ufl.pi * x[0] / 5) * ufl.sin(ufl.pi * x[1] / 2.5)]),
    "p": lambda x: ufl.cos(0.7 * x[0] + x[1]) - ufl.cos(0.7 * 5 + 2.5),   # 0 at the pinned corner
    "c": lambda x: 0.5 + 0.4 * ufl.sin(2 * x[0]) * ufl.cos(3 * x[1]),
    "mu": lambda x: x[0] * ufl.exp(-x[1]),
}


def _set_state(problem):
    x = ufl.SpatialCoordinate(problem.mesh)
    for name, field in FIELDS.items():
        V, dofs = problem.fields.collapsed(name)
        f = fem.Function(V)
        compat.interpolate_expression(f, field(x))
        problem.ga.y_n.x.array[dofs] = f.x.array
        problem.ga.ydot_n.x.array[dofs] = 2 * f.x.array


def _errors(problem):
    """L2 errors of the accepted state's fields against FIELDS."""
    x = ufl.SpatialCoordinate(problem.mesh)
    dx = ufl.dx(domain=problem.mesh, metadata={"quadrature_degree": 8})
    Y = problem.fields.split(problem.ga.y_n)
    return {name: math.sqrt(problem.assemble(ufl.inner(Y[name] - f(x), Y[name] - f(x)) * dx))
            for name, f in FIELDS.items()}


def test_another_mesh_interpolates_at_the_order_of_the_source_mesh():
    """Sources at h = 80 and 40 µm carried onto a 10 µm mesh: the L2 error halves h → 4× (P1)
    and 8× (P2); measured orders within 0.3 of 2 and 3; the rates carried the same way."""
    target = _uniform(10e-6).meshdata
    errors = []
    for h in (80e-6, 40e-6):
        source = _uniform(h)
        _set_state(source)
        moved = P.transfer(source, target)
        errors.append(_errors(moved))
        not_c = np.setdiff1d(np.arange(len(moved.ga.y_n.x.array)), moved.fields.collapsed("c")[1])
        assert np.allclose(moved.ga.ydot_n.x.array[not_c], 2 * moved.ga.y_n.x.array[not_c])
        assert np.array_equal(moved.ga.y.x.array, moved.ga.y_n.x.array)
        # the phase field keeps its mass, at rest (restore_mass), to round-off
        assert O.mass(moved) == pytest.approx(O.mass(source), rel=1e-12)
        assert abs(O.mass_rate(moved)) < 1e-12 * O.mass(source)
    orders = {name: math.log2(errors[0][name] / errors[1][name]) for name in FIELDS}
    for name, expected in (("v", 3.0), ("p", 2.0), ("c", 2.0), ("mu", 2.0)):
        assert orders[name] == pytest.approx(expected, abs=0.3), orders


def test_the_chemical_potential_solves_its_equation_and_leaves_no_petsc_options():
    """μ of a given c (`chemical_potential_of`: at the start and at every remesh) solves its
    linear equation to round-off, and the solve leaves PETSc's options database as it found it.
    dolfinx's LinearProblem left three entries there per call, and a run remeshing some 170
    times would have filled the database (512 entries) and stopped."""
    from petsc4py import PETSc
    from fibrotaxis.problem.initial import _mu_equation, chemical_potential_of
    p = P.build(scene.load("fig3", {**COARSE, "numerics.eps": 40e-6}))
    P.set_initial_state(p)
    c0 = p.field("c")
    before = len(PETSc.Options().getAll())
    for _ in range(3):
        mu = chemical_potential_of(p, c0)
    assert len(PETSc.Options().getAll()) == before
    s = ufl.TestFunction(mu.function_space)
    residual = fem.petsc.assemble_vector(p.compile(_mu_equation(p, c0, mu, s)))
    scale = fem.petsc.assemble_vector(p.compile(mu * s * p.dx))
    assert residual.norm() < 1e-10 * scale.norm()
