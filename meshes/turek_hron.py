"""The Turek–Hron channel: a rigid cylinder with an elastic flag attached behind it.

Geometry (any length unit): the channel [0, L] × [0, H]; the cylinder of radius r at c; the
flag of length ℓ and thickness t along y = c_y from the cylinder's rightmost point, so its
free end is at x = c_x + r + ℓ. The flag is meshed as two halves (below and above y = c_y):
the tip point A = (c_x + r + ℓ, c_y) is then a mesh vertex, and both halves conform to the
fluid at the interface. Without a solid (the rigid-flag CFD case) the same geometry is meshed
and the flag's cells are left out, so the fluid mesh is the FSI one.

Size fields: h_near within `band` of the cylinder and the flag, growing to h_far over
`transition`.
"""

from __future__ import annotations

from dataclasses import dataclass

import gmsh
import numpy as np

from fibrotaxis.meshes import _gmsh
from fibrotaxis.meshes import tags as T


@dataclass(frozen=True)
class ChannelSpec:
    length: float
    height: float
    centre: tuple[float, float]
    radius: float
    flag_length: float
    flag_thickness: float
    h_near: float
    h_far: float
    band: float
    transition: float
    solid: bool = True

    dim = 2

    @property
    def tip(self) -> tuple[float, float]:
        """Point A, the middle of the flag's free end."""
        return (self.centre[0] + self.radius + self.flag_length, self.centre[1])


def build(spec: ChannelSpec, comm, partition=None):
    with _gmsh.session("turek_hron", comm) as root:
        if root:
            curves = _geometry(spec)
            _gmsh.background([_gmsh.distance_threshold(1, curves, spec.h_near, spec.h_far,
                                                       spec.band, spec.transition)])
            _gmsh.mesh_options(2)
            gmsh.model.mesh.generate(2)
        return _gmsh.to_dolfinx(comm, 2, partition)


def _on_circle(curve, centre, radius, tol) -> bool:
    """Every sampled point of the curve at distance `radius` from `centre`."""
    lo, hi = gmsh.model.getParametrizationBounds(1, curve)
    params = np.linspace(lo[0], hi[0], 5)
    xyz = np.array(gmsh.model.getValue(1, curve, list(params))).reshape(-1, 3)
    return bool(np.all(np.abs(np.hypot(xyz[:, 0] - centre[0], xyz[:, 1] - centre[1]) - radius) < tol))


def _geometry(spec: ChannelSpec) -> list[int]:
    """Tag the cells and facets; return the curves of the cylinder and the flag."""
    occ = gmsh.model.occ
    (cx, cy), r, t = spec.centre, spec.radius, spec.flag_thickness
    x_tip = spec.tip[0]
    channel = occ.addRectangle(0, 0, 0, spec.length, spec.height)
    disk = occ.addDisk(cx, cy, 0, r, r)
    halves = [occ.addRectangle(cx, cy - t / 2, 0, x_tip - cx, t / 2),
              occ.addRectangle(cx, cy, 0, x_tip - cx, t / 2)]
    fluid, _ = occ.cut([(2, channel)], [(2, disk)], removeTool=False)
    flag, _ = occ.cut([(2, h) for h in halves], [(2, disk)])
    occ.fragment(fluid, flag)
    occ.synchronize()

    tol = 1e-6 * spec.length
    in_flag = lambda x, y: (cx < x < x_tip + tol) and abs(y - cy) < t / 2 + tol  # noqa: E731
    cells = {T.FLUID: [], T.SOLID: []}
    for _, s in gmsh.model.getEntities(2):
        x, y, _ = occ.getCenterOfMass(2, s)
        cells[T.SOLID if in_flag(x, y) else T.FLUID].append(s)
    if not spec.solid:
        cells[T.SOLID] = []      # the rigid flag: a hole in the fluid, meshed as for FSI
    _gmsh.add_groups(2, cells)

    facets = {k: [] for k in (T.INLET, T.OUTLET, T.WALLS, T.CYLINDER, T.FLAG, T.FLAG_ROOT)}
    for e in gmsh.model.getEntities(1):
        lo, hi = _gmsh.bbox(e)
        mid = (lo + hi) / 2
        if _gmsh.on_plane(e, 0, 0.0, tol):
            facets[T.INLET].append(e[1])
        elif _gmsh.on_plane(e, 0, spec.length, tol):
            facets[T.OUTLET].append(e[1])
        elif _gmsh.on_plane(e, 1, 0.0, tol) or _gmsh.on_plane(e, 1, spec.height, tol):
            facets[T.WALLS].append(e[1])
        elif _on_circle(e[1], spec.centre, r, tol):
            root = mid[0] > cx and abs(mid[1] - cy) < t / 2
            facets[T.FLAG_ROOT if root else T.CYLINDER].append(e[1])
        elif _gmsh.on_plane(e, 1, cy, tol):
            continue  # the line between the flag's halves: inside the solid
        elif in_flag(*mid[:2]):
            facets[T.FLAG].append(e[1])
    body = facets[T.CYLINDER] + facets[T.FLAG] + facets[T.FLAG_ROOT]
    if not spec.solid:
        facets[T.FLAG_ROOT] = []
    _gmsh.add_groups(1, facets)
    return body

