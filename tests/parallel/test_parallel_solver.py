"""Under mpirun -n 2: the Newton solver (ghost updates, per-field norms, the step limit's
residuals) gives the serial answer, and the blocks its preconditioner assembles are those of
the whole space."""

import pytest
from mpi4py import MPI

from fibrotaxis import problem as P, scene, verification as V
from blocktools import assert_field_forms_are_their_blocks
from meshtools import COARSE
from test_solve import exponential_solve

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")


@pytest.mark.parametrize("degree", [1, 2])
def test_manufactured_solid_same_in_parallel(degree):
    serial = V.manufactured_error(8, degree, MPI.COMM_SELF)
    parallel = V.manufactured_error(8, degree, MPI.COMM_WORLD)
    assert parallel == pytest.approx(serial, rel=1e-8)


def test_the_step_limit_halves_as_in_serial():
    serial = exponential_solve(-5.0, 10.0, MPI.COMM_SELF)
    parallel = exponential_solve(-5.0, 10.0, MPI.COMM_WORLD)
    assert parallel[0].converged and parallel[1] == serial[1] == 5
    assert parallel[0].iterations == serial[0].iterations


def test_a_fields_form_on_its_own_space_is_its_block_on_two_ranks():
    """The Schur approximations assembled on their field's own space and reordered into the
    field's block (each rank's rows, the columns of every rank) are the mixed space's block."""
    assert_field_forms_are_their_blocks(P.build(scene.load("fig3", {**COARSE, "numerics.eps": 40e-6})))
