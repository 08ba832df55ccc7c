"""Under mpirun -n 2: the Turek–Hron FSI1 steady solve gives the serial numbers (1e-8 relative)."""

import tempfile

import pytest
from mpi4py import MPI

from fibrotaxis import scene
from fibrotaxis.run.driver import run_scene

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")
QUANTITIES = ("ux_A_m", "uy_A_m", "drag_N_per_m", "lift_N_per_m")


def _summary(comm):
    out = comm.bcast(tempfile.mkdtemp(prefix="fibrotaxis-th-") if comm.rank == 0 else None, root=0)
    s = scene.load("turek_hron_fsi1", {"outputs.fields": False, "outputs.pictures": False})
    return run_scene(s, out, comm=comm, progress=False)


def test_fsi1_same_on_two_ranks_as_in_serial():
    parallel = _summary(MPI.COMM_WORLD)
    serial = _summary(MPI.COMM_SELF)
    assert parallel["status"] == serial["status"] == "completed"
    for key in QUANTITIES:
        assert parallel[key] == pytest.approx(serial[key], rel=1e-8), key
    assert parallel["newton_iterations"] == serial["newton_iterations"]
