"""Under mpirun -n 2: the pictures of a parallel run are drawn from the whole mesh, each
rank's owned cells gathered on rank 0 with the state on them."""

import numpy as np
import pytest
from mpi4py import MPI

from fibrotaxis import scene
from fibrotaxis.meshes import tags as T
from fibrotaxis.analysis.plotting import _state_grid, final_state_picture
from fibrotaxis.problem import build, set_initial_state
from meshtools import TINY_3D

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")


def _state(comm):
    """The tiny 3D half domain's initial state, with a displacement u = (0, x y, z x) so
    that both drawn fields vary."""
    problem = build(scene.load("fig2_3d", dict(TINY_3D, **{"geometry.half_domain": True})), comm)
    set_initial_state(problem)
    u = problem.ga.y_n.sub(problem.fields.names.index("u"))
    u.interpolate(lambda x: np.vstack([0.0 * x[0], x[0] * x[1], x[2] * x[0]]))
    return problem


def _sorted(grid):
    order = np.lexsort(np.round(grid.points, 12).T[::-1])
    return grid.points[order], grid.point_data["c"][order], grid.point_data["u"][order]


def test_the_picture_of_two_ranks_is_drawn_from_the_serial_grid(tmp_path_factory):
    par = _state(MPI.COMM_WORLD)
    grid = _state_grid(par)
    path = MPI.COMM_WORLD.bcast(str(tmp_path_factory.mktemp("pic")) if MPI.COMM_WORLD.rank == 0
                                else None, root=0)
    drawn = final_state_picture(par, f"{path}/final.png")
    if MPI.COMM_WORLD.rank != 0:
        assert grid is None and drawn is None
        return
    ser = _state_grid(_state(MPI.COMM_SELF))
    # every cell once, the ranks' shared points merged, each point with its own values
    assert grid.n_cells == ser.n_cells == par.mesh.topology.index_map(3).size_global
    assert grid.n_points == ser.n_points
    for a, b in zip(_sorted(grid), _sorted(ser)):
        assert np.allclose(a, b, rtol=0.0, atol=1e-12)
    for tag in (T.FLUID, T.SOLID):
        assert np.sum(grid.cell_data["tag"] == tag) == np.sum(ser.cell_data["tag"] == tag) > 0
    assert np.ptp(grid.point_data["c"]) > 0.9 and np.ptp(grid.point_data["u"][:, 1]) > 0
    assert drawn.stat().st_size > 10_000
