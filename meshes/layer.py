"""The box of fluid over a solid layer (2D rectangle, 3D prism), conforming at the interface.

Geometry, in any length unit: the box [0, Lx] × [0, Ly] (× [0, Lz]); the solid is the layer
0 ≤ y ≤ t (t = 0: no solid, the bottom is a rigid wetted wall). Size fields make the mesh
h_interface fine within `band` of the solid surface and within `droplet_band` of the droplet's
initial circle (and of the circles it relaxes through, when it starts away from its contact
angle) or of the points of its present interface (a remesh), and over the boxes of `regions`
(the droplet's path), and to their own sizes over `sized_regions` (the contact lines' strip);
they grow to h_far over `transition`. With `symmetric`, the right half is
the mirror image of the left one (gmsh periodic copy), node for node. In 3D the half z ≤ Lz/2
is meshed and its mirror image about the droplet's mid-plane z = Lz/2 added node for node, so
that a symmetric scene has a symmetric discrete solution and its section can be sampled on
nodes; with `half`, only z ≤ Lz/2 is kept and the mid-plane is its boundary (tag MIDPLANE).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gmsh

from fibrotaxis.geometry import Cap

from fibrotaxis.meshes import _gmsh
from fibrotaxis.meshes import tags as T


@dataclass(frozen=True)
class LayerSpec:
    box: tuple[float, ...]
    solid_thickness: float
    h_interface: float
    h_far: float
    band: float
    transition: float
    #: the h_interface band around the droplet's caps and interface points (default: band)
    droplet_band: float | None = None
    caps: tuple[Cap, ...] = ()
    #: further circles refined like the caps: the shapes a droplet relaxes through
    swept: tuple[Cap, ...] = ()
    #: boxes (lo, hi) refined to h_interface, e.g. the region a droplet travels through
    regions: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = field(default=())
    #: boxes (lo, hi, h) refined to their own size h: the strip of the contact lines and the
    #: ridge tips along the solid surface
    sized_regions: tuple[tuple[tuple[float, ...], tuple[float, ...], float], ...] = field(default=())
    #: points of the droplet's interface and inside (a remesh that follows it), refined like
    #: the caps
    interface: tuple[tuple[float, ...], ...] = ()
    #: refine the caps' insides too (discs, not circles): the liquid's flow, when no path box
    #: covers it
    filled: bool = False
    symmetric: bool = False
    #: 3D: mesh only z <= box[2]/2 (box is the whole box)
    half: bool = False

    @property
    def dim(self) -> int:
        return len(self.box)


def build(spec: LayerSpec, comm, partition=None):
    """Mesh the layer box on rank 0 and distribute it: (mesh, cell_tags, facet_tags,
    partition)."""
    if spec.symmetric and spec.dim != 2:
        raise ValueError("a mirror-symmetric mesh is available in 2D only")
    if spec.half and spec.dim != 3:
        raise ValueError("the half domain is a 3D option")
    with _gmsh.session("layer", comm) as root:
        if root:
            _geometry(spec)
            _sizes(spec)
            _gmsh.mesh_options(spec.dim)
            gmsh.model.mesh.generate(spec.dim)
            if spec.dim == 3 and not spec.half:
                _gmsh.mirror(3, 2, spec.box[2] / 2, {T.FLUID_FRONT: T.FLUID_BACK,
                                                     T.SOLID_FRONT: T.SOLID_BACK}, (T.MIDPLANE,))
        return _gmsh.to_dolfinx(comm, spec.dim, partition)


def _geometry(spec: LayerSpec) -> None:
    occ = gmsh.model.occ
    dim, box, t = spec.dim, spec.box, spec.solid_thickness

    def block(x0, x1, y0, y1, z0, z1):
        if dim == 2:
            return occ.addRectangle(x0, y0, 0, x1 - x0, y1 - y0)
        return occ.addBox(x0, y0, z0, x1 - x0, y1 - y0, z1 - z0)  # the near half (mirrored later)

    cuts = [0.0, box[0] / 2, box[0]] if spec.symmetric else [0.0, box[0]]
    levels = [0.0, t, box[1]] if t > 0 else [0.0, box[1]]
    mid = box[2] / 2 if dim == 3 else None
    blocks = [block(a, b, lo, hi, 0.0, mid) for a, b in zip(cuts, cuts[1:])
              for lo, hi in zip(levels, levels[1:])]
    if len(blocks) > 1:
        occ.fragment([(dim, b) for b in blocks], [])
    occ.synchronize()

    tol = 1e-5 * max(box)  # OCC pads bounding boxes by ~1e-7
    cells = {T.FLUID: [], T.SOLID: []}
    for e in gmsh.model.getEntities(dim):
        y = gmsh.model.occ.getCenterOfMass(*e)[1]
        cells[T.SOLID if y < t else T.FLUID].append(e[1])
    _gmsh.add_groups(dim, cells)

    facets = {k: [] for k in (T.SURFACE, T.FLUID_LEFT, T.FLUID_RIGHT, T.FLUID_TOP, T.SOLID_LEFT,
                              T.SOLID_RIGHT, T.SOLID_BOTTOM, T.FLUID_FRONT, T.FLUID_BACK,
                              T.SOLID_FRONT, T.SOLID_BACK, T.MIDPLANE)}
    for e in gmsh.model.getEntities(dim - 1):
        lo, hi = _gmsh.bbox(e)
        in_solid = hi[1] < t + tol and t > 0
        if _gmsh.on_plane(e, 1, t if t > 0 else 0.0, tol):
            facets[T.SURFACE].append(e[1])
        elif _gmsh.on_plane(e, 1, 0.0, tol):
            facets[T.SOLID_BOTTOM].append(e[1])
        elif _gmsh.on_plane(e, 1, box[1], tol):
            facets[T.FLUID_TOP].append(e[1])
        elif _gmsh.on_plane(e, 0, 0.0, tol):
            facets[T.SOLID_LEFT if in_solid else T.FLUID_LEFT].append(e[1])
        elif _gmsh.on_plane(e, 0, box[0], tol):
            facets[T.SOLID_RIGHT if in_solid else T.FLUID_RIGHT].append(e[1])
        elif dim == 3 and _gmsh.on_plane(e, 2, 0.0, tol):
            facets[T.SOLID_FRONT if in_solid else T.FLUID_FRONT].append(e[1])
        elif dim == 3 and _gmsh.on_plane(e, 2, mid, tol):
            facets[T.MIDPLANE].append(e[1])
        # else: an inner facet of the symmetric split (x = box[0]/2): untagged
    _gmsh.add_groups(dim - 1, facets)

    if spec.symmetric:
        # the right half's mesh is the mirror copy x -> box[0] - x of the left half's
        halves = gmsh.model.getEntities(dim)
        left = sorted((e for e in halves if occ.getCenterOfMass(*e)[0] < box[0] / 2),
                      key=lambda e: occ.getCenterOfMass(*e)[1])
        right = sorted((e for e in halves if occ.getCenterOfMass(*e)[0] > box[0] / 2),
                       key=lambda e: occ.getCenterOfMass(*e)[1])
        mirror = [-1, 0, 0, box[0], 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        gmsh.model.mesh.setPeriodic(dim, [e[1] for e in right], [e[1] for e in left], mirror)


#: gmsh's 3D Delaunay leaves tetrahedra larger than the requested size by about this factor
#: (docs/numerics.md); in 3D we ask for h/1.3 so that the volume edges, not only the surface
#: ones, meet h_interface.
TET_EDGE_FACTOR = 1.3


def _sizes(spec: LayerSpec) -> None:
    scale = 1.0 if spec.dim == 2 else 1.0 / TET_EDGE_FACTOR
    h, H = spec.h_interface * scale, spec.h_far * scale
    surface = [int(e) for e in gmsh.model.getEntitiesForPhysicalGroup(spec.dim - 1, T.SURFACE)]
    fields = [_gmsh.distance_threshold(spec.dim - 1, surface, h, H, spec.band, spec.transition)]
    band = spec.band if spec.droplet_band is None else spec.droplet_band
    for cap in spec.caps + spec.swept:
        r2 = "+".join(f"({v}-({c!r}))^2" for v, c in zip("xyz", cap.centre))
        gap = f"Sqrt({r2})-({cap.radius!r})"
        fields.append(_gmsh.expression_threshold(f"Max({gap},0)" if spec.filled else f"Fabs({gap})",
                                                 h, H, band, spec.transition))
    if spec.interface:
        fields.append(_gmsh.points_threshold(spec.interface, h, H, band, spec.transition))
    for lo, hi in spec.regions:
        fields.append(_gmsh.box_field(lo, hi, h, H, spec.transition))
    for lo, hi, size in spec.sized_regions:
        fields.append(_gmsh.box_field(lo, hi, size * scale, H, spec.transition))
    _gmsh.background(fields)
