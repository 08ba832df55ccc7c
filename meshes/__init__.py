"""gmsh builders of the conforming fluid/solid meshes, with named tags (:mod:`.tags`).

Each builder meshes its spec (a dataclass, lengths in any unit) on rank 0 and distributes the
mesh; :func:`build` picks the builder of a spec. Specs only: `fibrotaxis.problem.mesh` turns a scene
into one. No scene and no physics here.
"""

from __future__ import annotations

from dataclasses import dataclass

from fibrotaxis.meshes import layer, tags, tube, turek_hron
from fibrotaxis.meshes.layer import LayerSpec
from fibrotaxis.meshes.tube import TubeSpec
from fibrotaxis.meshes.turek_hron import ChannelSpec

__all__ = ["MeshData", "build", "tags", "LayerSpec", "TubeSpec", "ChannelSpec"]


@dataclass
class MeshData:
    mesh: object
    cell_tags: object
    facet_tags: object
    spec: object
    #: this rank's part of the cell distribution (`build` with it rebuilds the same mesh)
    partition: tuple

    @property
    def dim(self) -> int:
        return self.mesh.topology.dim


_BUILDERS = {TubeSpec: tube.build, ChannelSpec: turek_hron.build, LayerSpec: layer.build}


def build(spec, comm, partition=None) -> MeshData:
    """The mesh of `spec` (built on rank 0 of `comm`, distributed) with its tags; with the
    `partition` of an earlier build of the same spec on as many ranks, the same mesh on every
    rank (gmsh is deterministic; the recorded partition makes a rebuild independent of the
    partitioner)."""
    mesh, cell_tags, facet_tags, partition = _BUILDERS[type(spec)](spec, comm, partition)
    return MeshData(mesh, cell_tags, facet_tags, spec, partition)
