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


def test_the_partition_is_balanced_and_the_same_from_build_to_build():
    """`compat.banded_partition`: the parts differ by at most one cell, every shared facet has
    its other cell as a ghost (the interior-facet measures above), and a second build gives the
    same mesh on every rank (SCOTCH's partition changed from one build to the next)."""
    from fibrotaxis.run.checkpoint import fingerprint
    comm = MPI.COMM_WORLD
    _, first = build("fig3", comm)
    _, second = build("fig3", comm)
    tdim = first.dim
    owned = comm.allgather(first.mesh.topology.index_map(tdim).size_local)
    assert max(owned) - min(owned) <= 1
    ghosts = first.mesh.topology.index_map(tdim).num_ghosts
    assert 0 < ghosts < 0.1 * owned[comm.rank]                # a band's edge, not scattered cells
    assert comm.allreduce(fingerprint(first.mesh) == fingerprint(second.mesh), op=MPI.LAND)
