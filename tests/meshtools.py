"""Helpers shared by the serial and the 2-rank mesh tests."""

import json

import numpy as np
from scipy.spatial import cKDTree
import ufl
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import compat, meshes, scene
from fibrotaxis.meshes import tags as T
from fibrotaxis.problem.mesh import build_mesh
from fibrotaxis.parameters import dimensionless

#: the mesh the tests' references were measured on, the scenes' default before 2026-12-23: the
#: coarse preset (h = eps/2) over the droplet's path. The figure scenes' defaults now resolve
#: the contact lines (fine, following the droplet), at a cost fit for runs, not for CI
COARSE = {"numerics.resolution": "coarse", "numerics.follow_interface": False}
#: the same as `--set` arguments (a JSON string or boolean reads as TOML)
COARSE_SETS = [f"{key}={json.dumps(value)}" for key, value in COARSE.items()]

#: cheap variants of the built-in scenes, for CI (eps widened so the mesh stays small)
CHEAP = {
    "fig3": COARSE,
    "tube": {},
    "rigid": {},
    "symmetric": {},
    "fig2_3d": {"numerics.eps": 80e-6, "numerics.h_far": 200e-6},
}

#: Fig. 2's physics at the tiniest 3D setting that keeps the droplet (R = 60 µm on a 30 µm layer
#: in a 260 × 180 × 120 µm box, ε = 50 µm, h = ε/2; 51k dofs, 28k on the half domain)
TINY_3D = {"geometry.box": [260e-6, 180e-6, 120e-6], "geometry.solid_thickness": 30e-6,
           "droplet.R": 60e-6, "droplet.x0": 130e-6, "droplet.path": [100e-6, 160e-6],
           "numerics.eps": 50e-6, "numerics.resolution": "coarse",
           "numerics.time_stepping": "fixed", "numerics.dt": 1e-3, "outputs.every": 2}


def load(kind: str):
    if kind == "tube":
        return scene.load("capillary_tube")
    if kind == "rigid":  # a droplet on a rigid wall: no solid block, no solid cells
        data = scene.apply_overrides(scene.read_raw("fig3")[0], COARSE)
        data["scene"]["physics"] = ["navier_stokes", "cahn_hilliard", "wetting"]
        for section in ("solid", "fibers"):
            data.pop(section)
        data["geometry"].pop("solid_thickness")
        return scene.Scene(scene.validate(data), "rigid")
    if kind == "symmetric":
        return scene.load("fig6a", COARSE)
    return scene.load(kind, CHEAP[kind])


def build(kind: str, comm=MPI.COMM_WORLD):
    s = load(kind)
    return s, build_mesh(s, dimensionless(s).length, comm)


def edges(points):
    """Edge lengths of simplices given by their vertex coordinates (cells × vertices × 3)."""
    n = points.shape[1]
    return np.array([np.linalg.norm(points[:, i] - points[:, j], axis=1)
                     for i in range(n) for j in range(i + 1, n)])


def edges_along(md, cap):
    """Edge lengths / h of the cells within half a band of a circle (a Cap), above the surface
    band."""
    m, spec = md.mesh, md.spec
    tdim = m.topology.dim
    pts = compat.entity_coordinates(m, tdim, np.arange(m.topology.index_map(tdim).size_local,
                                                       dtype=np.int32))
    centroid = pts.mean(axis=1)
    r = np.linalg.norm(centroid[:, :tdim] - np.array(cap.centre), axis=1)
    near = (np.abs(r - cap.radius) < spec.band / 2) & (centroid[:, 1] > spec.solid_thickness + spec.band)
    assert near.sum() > 50
    return edges(pts[near]) / spec.h_interface


def measure(md, what: str, tag: int) -> float:
    """Global area/length (volume/area) of a cell tag or a facet tag (exterior or interior)."""
    mesh = md.mesh
    one = fem.Constant(mesh, np.float64(1.0))
    if what == "cell":
        form = one * ufl.Measure("dx", domain=mesh, subdomain_data=md.cell_tags)(tag)
    else:
        ds = ufl.Measure("ds", domain=mesh, subdomain_data=md.facet_tags)
        dS = ufl.Measure("dS", domain=mesh, subdomain_data=md.facet_tags)
        form = one * ds(tag) + ufl.avg(one) * dS(tag)
    return mesh.comm.allreduce(fem.assemble_scalar(fem.form(form)), op=MPI.SUM)


def expected_measures(md) -> dict:
    """Exact areas (2D) / volumes (3D) of every tag, from the spec alone."""
    spec = md.spec
    if isinstance(spec, meshes.TubeSpec):
        L, R = spec.length, spec.radius
        return {("cell", T.FLUID): L * R, ("facet", T.SURFACE): L, ("facet", T.AXIS): L,
                ("facet", T.INLET): R, ("facet", T.OUTLET): R}
    box, t = spec.box, spec.solid_thickness
    Lx, Ly = box[0], box[1]
    Lz = box[2] if len(box) == 3 else 1.0
    out = {("cell", T.FLUID): Lx * (Ly - t) * Lz, ("facet", T.SURFACE): Lx * Lz,
           ("facet", T.FLUID_LEFT): (Ly - t) * Lz, ("facet", T.FLUID_RIGHT): (Ly - t) * Lz,
           ("facet", T.FLUID_TOP): Lx * Lz}
    if t > 0:
        out.update({("cell", T.SOLID): Lx * t * Lz, ("facet", T.SOLID_LEFT): t * Lz,
                    ("facet", T.SOLID_RIGHT): t * Lz, ("facet", T.SOLID_BOTTOM): Lx * Lz})
    if len(box) == 3:
        out.update({("facet", T.FLUID_FRONT): Lx * (Ly - t), ("facet", T.FLUID_BACK): Lx * (Ly - t),
                    ("facet", T.SOLID_FRONT): Lx * t, ("facet", T.SOLID_BACK): Lx * t})
    return out


def is_mirror_image(mesh, axis: int, width: float, tol: float = 1e-10) -> bool:
    """Whether a (serial) mesh is its own mirror image about x[axis] = width / 2, vertex for
    vertex and cell for cell (each cell's centroid and sorted vertex coordinates)."""
    def mirrored(points):
        out = points.copy()
        out[..., axis] = width - out[..., axis]
        return out

    def same(a, b):
        return len(a) == len(b) and cKDTree(a).query(b)[0].max() < tol

    tdim, gdim = mesh.topology.dim, mesh.geometry.dim
    x = mesh.geometry.x[:, :gdim]
    cells = compat.entity_coordinates(mesh, tdim, np.arange(
        mesh.topology.index_map(tdim).size_local, dtype=np.int32))[:, :, :gdim]

    def signature(c):
        return np.hstack([c.mean(axis=1), np.sort(c[:, :, axis], axis=1)])

    return same(x, mirrored(x)) and same(signature(cells), signature(mirrored(cells)))
