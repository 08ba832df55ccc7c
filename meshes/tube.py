"""Axisymmetric capillary tube (r–z half plane): x along the axis, y the radius.

[0, L] × [0, Rc]: the axis y = 0, the wetted wall y = Rc, the inlet x = 0 and the outlet x = L.
The mesh is h_interface fine over the region the interface sweeps (x ≥ x_from) and coarser
behind it, where only air flows.
"""

from __future__ import annotations

from dataclasses import dataclass

import gmsh

from fibrotaxis.meshes import _gmsh
from fibrotaxis.meshes import tags as T


@dataclass(frozen=True)
class TubeSpec:
    length: float
    radius: float
    h_interface: float
    h_far: float
    x_from: float
    transition: float

    dim = 2


def build(spec: TubeSpec, comm, partition=None):
    with _gmsh.session("tube", comm) as root:
        if root:
            gmsh.model.occ.addRectangle(0, 0, 0, spec.length, spec.radius)
            gmsh.model.occ.synchronize()
            tol = 1e-5 * spec.length
            facets = {T.AXIS: [], T.SURFACE: [], T.INLET: [], T.OUTLET: []}
            for e in gmsh.model.getEntities(1):
                for tag, axis, value in ((T.AXIS, 1, 0.0), (T.SURFACE, 1, spec.radius),
                                         (T.INLET, 0, 0.0), (T.OUTLET, 0, spec.length)):
                    if _gmsh.on_plane(e, axis, value, tol):
                        facets[tag].append(e[1])
            _gmsh.add_groups(2, {T.FLUID: [e[1] for e in gmsh.model.getEntities(2)]})
            _gmsh.add_groups(1, facets)
            _gmsh.background([_gmsh.box_field((spec.x_from, -1.0), (2 * spec.length, 2 * spec.radius),
                                              spec.h_interface, spec.h_far, spec.transition)])
            _gmsh.mesh_options(2)
            gmsh.model.mesh.generate(2)
        return _gmsh.to_dolfinx(comm, 2, partition)
