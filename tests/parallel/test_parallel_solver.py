"""Under mpirun -n 2: the Newton solver (ghost updates, per-field norms) gives the serial answer."""

import pytest
from mpi4py import MPI

from fibrotaxis import verification as V

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")


@pytest.mark.parametrize("degree", [1, 2])
def test_manufactured_solid_same_in_parallel(degree):
    serial = V.manufactured_error(8, degree, MPI.COMM_SELF)
    parallel = V.manufactured_error(8, degree, MPI.COMM_WORLD)
    assert parallel == pytest.approx(serial, rel=1e-8)
