"""Run under `mpirun -n 2` (make test-parallel): tags and measures survive distribution."""

import numpy as np
import pytest
from mpi4py import MPI

from meshtools import build, expected_measures, measure

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")


@pytest.mark.parametrize("kind", ["fig3", "tube", "rigid", "symmetric"])
def test_distributed_mesh_keeps_its_tags(kind):
    comm = MPI.COMM_WORLD
    scene, md = build(kind, comm)
    _, serial = build(kind, MPI.COMM_SELF)
    tdim = md.dim
    assert md.mesh.topology.index_map(tdim).size_global == \
        serial.mesh.topology.index_map(tdim).size_global
    # each rank owns a part, and the interface integrals see both sides on every rank
    assert comm.allreduce(md.mesh.topology.index_map(tdim).size_local, op=MPI.MIN) > 0
    for (what, tag), value in expected_measures(md).items():
        assert measure(md, what, tag) == pytest.approx(value, rel=1e-12, abs=1e-12), (what, tag)
    # the number of owned tagged facets per tag adds up to the serial one
    n_owned = md.mesh.topology.index_map(tdim - 1).size_local
    owned = md.facet_tags.values[md.facet_tags.indices < n_owned]
    for tag in np.unique(serial.facet_tags.values):
        assert comm.allreduce(int((owned == tag).sum()), op=MPI.SUM) == \
            int((serial.facet_tags.values == tag).sum())
