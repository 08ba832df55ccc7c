"""Under mpirun -n 2: the fluid model gives the serial numbers."""

import pytest
from mpi4py import MPI

from fibrotaxis.verification import fluid as FV
from fibrotaxis.analysis import observables as O

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")


def test_free_droplet_same_on_two_ranks_as_in_serial():
    parallel = FV.free_droplet(capillary_force="korteweg", t_end=3.0)
    serial = FV.free_droplet(capillary_force="korteweg", t_end=3.0, comm=MPI.COMM_SELF)
    for quantity in (FV.laplace_pressure, lambda r: O.mass(r.problem), lambda r: O.energy(r.problem)["total"]):
        assert quantity(parallel) == pytest.approx(quantity(serial), rel=1e-8)
    assert parallel.report.newton_iterations == serial.report.newton_iterations
    assert parallel.mass_drift < 1e-10
