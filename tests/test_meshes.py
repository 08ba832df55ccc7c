"""gmsh meshes: exact tagged measures, the requested size at the interfaces, mirror symmetry,
stable cell counts, tags written to XDMF."""

import dataclasses

import numpy as np
import pytest
from dolfinx.io import XDMFFile
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.run import output
from fibrotaxis.meshes import tags as T
from fibrotaxis.parameters import dimensionless
from fibrotaxis.problem.mesh import mesh_spec
from meshtools import build, edges, edges_along, expected_measures, is_mirror_image, measure

KINDS = ["fig3", "tube", "rigid", "symmetric", "fig2_3d"]

#: global cell counts of the CI meshes, per gmsh (major, minor): a change of the builders or of
#: the size fields shows here. Other gmsh releases are held to 5 % of the nearest known one.
CELLS = {
    (4, 8): {"fig3": 7048, "tube": 2710, "rigid": 6089, "symmetric": 4832, "fig2_3d": 33936},
    (4, 13): {"fig3": 7048, "tube": 2684, "rigid": 6089, "symmetric": 4832, "fig2_3d": 34008},
}


@pytest.fixture(scope="module", params=KINDS)
def built(request):
    return request.param, *build(request.param, MPI.COMM_SELF)


def test_tagged_measures_are_exact(built):
    kind, scene, md = built
    expected = expected_measures(md)
    for (what, tag), value in expected.items():
        assert measure(md, what, tag) == pytest.approx(value, rel=1e-12, abs=1e-12), (kind, what, tag)
    present = {("facet", int(t)) for t in np.unique(md.facet_tags.values)}
    present |= {("cell", int(t)) for t in np.unique(md.cell_tags.values)}
    assert present == set(expected), kind  # no tag missing, none extra


def test_no_solid_cells_without_a_solid(built):
    kind, scene, md = built
    has_solid = T.SOLID in md.cell_tags.values
    assert has_solid == scene.uses("solid")


def test_size_field_gives_h_at_the_solid_surface(built):
    kind, scene, md = built
    if kind == "tube":
        pytest.skip("the tube wall is checked in test_tube_is_fine_where_the_interface_travels")
    m, h = md.mesh, md.spec.h_interface
    facets = md.facet_tags.indices[md.facet_tags.values == T.SURFACE]
    lengths = edges(compat.entity_coordinates(m, m.topology.dim - 1, facets)).mean(axis=0) / h
    if m.topology.dim == 2:  # gmsh spaces curve nodes at the field's size
        assert np.abs(lengths - 1).max() < 0.02
    else:
        assert 0.7 < lengths.mean() < 1.05 and lengths.max() < 1.3  # finer: see TET_EDGE_FACTOR


def test_the_contact_line_strip_has_its_own_size():
    """numerics.h_contact_line: the surface facets over the droplet's path (widened by the
    band) are h_contact_line long (2D: gmsh spaces curve nodes at the field's size), those
    beyond it h_interface."""
    from fibrotaxis.meshes.layer import build as build_layer
    from meshtools import load
    s = load("fig3")
    h = s.mesh_sizes()["h_interface"]
    R = dimensionless(s).length
    spec = mesh_spec(s.with_overrides({"numerics.h_contact_line": h / 2,
                                       "droplet.path": [100e-6, 600e-6]}), R)
    (lo, hi, size), = spec.sized_regions
    assert size == pytest.approx(h / 2 / R)
    md = build_layer(spec, MPI.COMM_WORLD)
    m = md[0]
    facets = md[2].indices[md[2].values == T.SURFACE]
    points = compat.entity_coordinates(m, 1, facets)
    length, x = edges(points).mean(axis=0), points[:, :, 0].mean(axis=1)
    inside = (x > lo[0] + size) & (x < hi[0] - size)
    outside = (x < lo[0] - spec.transition) | (x > hi[0] + spec.transition)
    assert np.abs(length[inside] / size - 1).max() < 0.02
    assert np.abs(length[outside] / spec.h_interface - 1).max() < 0.02 and outside.any()


def test_size_field_gives_h_along_the_droplet(built):
    """Cells within half a band of the initial cap, above the surface band, have edges ~ h."""
    kind, scene, md = built
    if not md.spec.__class__.__name__ == "LayerSpec" or not md.spec.caps:
        pytest.skip("no droplet")
    edges = edges_along(md, md.spec.caps[0])
    assert 0.85 < edges.mean() < 1.2, edges.mean()
    assert np.percentile(edges.max(axis=0), 95) < (1.3 if md.dim == 2 else 2.0)


@pytest.mark.parametrize("theta", [45.0, 135.0])
def test_a_relaxing_droplet_is_refined_along_its_way(theta):
    """Started at 90°: the swept caps keep the initial area, are each within a band of the
    previous one, end at θ; the mesh is h-fine along the equilibrium cap, where without them
    it grades towards h_far (edges up to 2.6 h): the interface, relaxing across that mesh,
    pinned 4.6° short of 60° at h = ε/2 (1.9° with them; tests/test_fluid.py)."""
    from fibrotaxis import meshes, scene as sc
    from fibrotaxis.problem.mesh import build_mesh
    from fibrotaxis.parameters import dimensionless
    s = sc.load("rigid_droplet", {"wetting.theta_deg": theta, "droplet.theta0_deg": 90.0})
    md = build_mesh(s, dimensionless(s).length, MPI.COMM_SELF)
    spec = md.spec
    (start,), swept = spec.caps, spec.swept
    area = lambda c, phi: c.radius**2 * (phi - np.sin(phi) * np.cos(phi))  # noqa: E731
    final = swept[-1]
    phi = np.arccos(-final.centre[1] / final.radius)
    assert np.degrees(phi) == pytest.approx(theta, abs=1e-9)
    assert area(final, phi) == pytest.approx(area(start, np.pi / 2), rel=1e-12)
    chain = (start,) + swept
    gaps = [np.hypot(*np.subtract(a.centre, b.centre)) + abs(a.radius - b.radius)
            for a, b in zip(chain, chain[1:])]
    assert max(gaps) <= spec.band
    assert np.percentile(edges_along(md, final).max(axis=0), 95) < 1.2      # measured 1.07, 1.09
    bare = meshes.build(dataclasses.replace(spec, swept=()), MPI.COMM_SELF)
    assert np.percentile(edges_along(bare, final).max(axis=0), 95) > 1.4    # measured 1.78, 1.62


def test_tube_is_fine_where_the_interface_travels():
    md = build("tube", MPI.COMM_SELF)[-1]
    m, spec = md.mesh, md.spec
    facets = md.facet_tags.indices[md.facet_tags.values == T.SURFACE]
    pts = compat.entity_coordinates(m, 1, facets)
    ahead = pts[:, :, 0].min(axis=1) > spec.x_from + spec.transition
    lengths = edges(pts[ahead])[0] / spec.h_interface
    assert np.abs(lengths - 1).max() < 0.02


def test_symmetric_mesh_is_its_own_mirror_image():
    scene, md = build("symmetric", MPI.COMM_SELF)
    m, width = md.mesh, md.spec.box[0]
    assert is_mirror_image(m, 0, width)


def test_mesh_not_symmetric_unless_asked():
    """The check above can fail: the same scene without the mirror copy is not symmetric."""
    from fibrotaxis import scene as sc
    from fibrotaxis.problem.mesh import build_mesh
    from fibrotaxis.parameters import dimensionless
    s = sc.load("fig6a", {"geometry.symmetric_mesh": False})
    md = build_mesh(s, dimensionless(s).length, MPI.COMM_SELF)
    assert not is_mirror_image(md.mesh, 0, md.spec.box[0])


def test_cell_counts_are_stable(built):
    kind, scene, md = built
    n = md.mesh.topology.index_map(md.dim).size_global
    version = compat.gmsh_version()
    known = {v: c for v, c in CELLS.items() if kind in c}
    if version in known:
        assert n == known[version][kind]
    else:
        nearest = min(known, key=lambda v: abs(v[1] - version[1]))
        assert n == pytest.approx(known[nearest][kind], rel=0.05)


def test_tags_roundtrip_through_xdmf(tmp_path):
    scene, md = build("fig3", MPI.COMM_SELF)
    path = output.write_mesh(md, tmp_path / "mesh.xdmf")
    with XDMFFile(MPI.COMM_SELF, str(path), "r") as xdmf:
        mesh = xdmf.read_mesh(name="mesh")
        mesh.topology.create_connectivity(1, 2)
        cells = xdmf.read_meshtags(mesh, name="cell_tags")
        facets = xdmf.read_meshtags(mesh, name="facet_tags")
    assert np.bincount(cells.values).tolist() == np.bincount(md.cell_tags.values).tolist()
    assert np.bincount(facets.values).tolist() == np.bincount(md.facet_tags.values).tolist()
