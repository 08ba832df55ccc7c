"""docs/extending.md's example block, run as written: registered, its key's range and its rule
refuse a bad gravity, its scaled input is in the dimensionless description, and a box of fluid
at rest under gravity stays at rest with the hydrostatic pressure (a linear pressure is exact in
P1)."""

import re
import types
from pathlib import Path

import numpy as np
import pytest
import ufl

from fibrotaxis import blocks, problem as P, scene
from fibrotaxis.time.stepping import step

DOC = Path(__file__).parents[1] / "docs" / "extending.md"


@pytest.fixture
def gravity_block():
    code = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)[0]
    module = types.ModuleType("gravity")
    exec(compile(code, str(DOC), "exec"), module.__dict__)
    blocks.register(module.BLOCK)
    yield module.BLOCK
    del blocks.BLOCKS[module.BLOCK.name]


BOX = {
    "scene": {"name": "hydrostatic", "physics": ["navier_stokes", "gravity"]},
    "fluid": {"gamma": 0.046, "rho": 1260.0, "eta1": 1.412, "eta2": 1.85e-5},
    "gravity": {"g": [0.0, -9.81]},
    "geometry": {"box": [400e-6, 200e-6]},
    "boundary": {"top": "no_slip", "sides": "no_slip"},
    "numerics": {"eps": 40e-6, "dt": 1e-3, "t_end": 1e-2, "time_stepping": "fixed"},
}


def test_a_registered_block_is_a_scene_key_and_a_term(gravity_block):
    with pytest.raises(scene.SceneError, match="gravity"):
        scene.validate(dict(BOX, gravity={"g": [0.0, float("inf")]}))
    with pytest.raises(scene.SceneError, match=r"'gravity.g' = \[0.0, -9.81, 0.0\] must have 2"):
        scene.validate(dict(BOX, gravity={"g": [0.0, -9.81, 0.0]}))
    s = scene.Scene(scene.validate(BOX), "hydrostatic")
    problem = P.build(s)
    P.set_initial_state(problem)
    problem.ga.set_dt(s["numerics"]["dt"] / problem.dimless.time)
    assert step(problem.ga, P.newton_solver(problem)).converged
    d = problem.dimless
    g_star = 9.81 * d.length / d.velocity**2
    assert d.gravity.g == (0.0, -g_star) and d.as_dict()["gravity"] == {"g": [0.0, -g_star]}
    H = problem.dimless.geometry.box[1]
    Y = problem.fields.split(problem.ga.y_n)
    x = ufl.SpatialCoordinate(problem.mesh)
    dx = ufl.dx(domain=problem.mesh)
    area = problem.assemble(1.0 * dx)
    p_error = np.sqrt(problem.assemble((Y.p - g_star * (H - x[1])) ** 2 * dx) / area)
    speed = np.sqrt(problem.assemble(ufl.inner(Y.v, Y.v) * dx) / area)
    assert p_error < 1e-8 * g_star * H and speed < 1e-10
