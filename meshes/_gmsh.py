"""gmsh plumbing shared by the builders: a session on every rank, the model built on rank 0,
boundary classification by position, size fields, conversion to dolfinx."""

from __future__ import annotations

import contextlib

import gmsh
import numpy as np

from fibrotaxis import compat

ROOT = 0


@contextlib.contextmanager
def session(name: str, comm):
    """A gmsh session on every rank; the geometry is built and meshed on ROOT only."""
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)  # deterministic meshes
        gmsh.model.add(name)
        yield comm.rank == ROOT
    finally:
        gmsh.finalize()


def mesh_options(dim: int) -> None:
    """Sizes come from the background field only; Frontal-Delaunay (2D), Delaunay (3D)."""
    for key, value in {"Mesh.MeshSizeExtendFromBoundary": 0, "Mesh.MeshSizeFromPoints": 0,
                       "Mesh.MeshSizeFromCurvature": 0, "Mesh.Algorithm": 6,
                       "Mesh.Algorithm3D": 1, "Mesh.Optimize": 1}.items():
        gmsh.option.setNumber(key, value)


def bbox(entity) -> np.ndarray:
    return np.array(gmsh.model.getBoundingBox(*entity)).reshape(2, 3)


def on_plane(entity, axis: int, value: float, tol: float) -> bool:
    lo, hi = bbox(entity)
    return abs(lo[axis] - value) < tol and abs(hi[axis] - value) < tol


def add_groups(dim: int, groups: dict[int, list[int]]) -> None:
    for tag, entities in groups.items():
        if entities:
            gmsh.model.addPhysicalGroup(dim, sorted(entities), tag)


# --- size fields: each returns a field id; `background` takes their minimum ------------------

def distance_threshold(entities_dim: int, entities: list[int], h_in: float, h_out: float,
                       band: float, transition: float) -> int:
    f = gmsh.model.mesh.field
    dist = f.add("Distance")
    f.setNumbers(dist, "CurvesList" if entities_dim == 1 else "SurfacesList", entities)
    f.setNumber(dist, compat.gmsh_distance_sampling_option(), 200)
    return _threshold(dist, h_in, h_out, band, transition)


def expression_threshold(distance_expr: str, h_in: float, h_out: float, band: float,
                         transition: float) -> int:
    """Refine where a distance given as a gmsh MathEval expression of x, y, z is small."""
    f = gmsh.model.mesh.field
    dist = f.add("MathEval")
    f.setString(dist, "F", distance_expr)
    return _threshold(dist, h_in, h_out, band, transition)


def points_threshold(points, h_in: float, h_out: float, band: float, transition: float) -> int:
    """Refine near a cloud of points (e.g. a sampled interface). They are added as free model
    points: meshed as lone nodes that no cell uses, which dolfinx's mesh creation drops."""
    f = gmsh.model.mesh.field
    tags = [gmsh.model.occ.addPoint(*(tuple(p) + (0.0,) * (3 - len(p)))) for p in points]
    gmsh.model.occ.synchronize()
    dist = f.add("Distance")
    f.setNumbers(dist, "PointsList", tags)
    return _threshold(dist, h_in, h_out, band, transition)


def _threshold(field: int, h_in, h_out, band, transition) -> int:
    f = gmsh.model.mesh.field
    th = f.add("Threshold")
    f.setNumber(th, "InField", field)
    f.setNumber(th, "SizeMin", h_in)
    f.setNumber(th, "SizeMax", h_out)
    f.setNumber(th, "DistMin", band)
    f.setNumber(th, "DistMax", band + transition)
    return th


def box_field(lo, hi, h_in: float, h_out: float, transition: float) -> int:
    f = gmsh.model.mesh.field
    box = f.add("Box")
    for name, value in zip(("XMin", "YMin", "ZMin"), lo):
        f.setNumber(box, name, value)
    for name, value in zip(("XMax", "YMax", "ZMax"), hi):
        f.setNumber(box, name, value)
    f.setNumber(box, "VIn", h_in)
    f.setNumber(box, "VOut", h_out)
    f.setNumber(box, "Thickness", transition)
    return box


def background(fields: list[int]) -> None:
    f = gmsh.model.mesh.field
    lowest = f.add("Min")
    f.setNumbers(lowest, "FieldsList", fields)
    f.setAsBackgroundMesh(lowest)


def to_dolfinx(comm, gdim: int, partition=None):
    """The model meshed on ROOT → distributed (mesh, cell_tags, facet_tags, partition); the
    partition is this rank's part of the cell distribution (`compat.model_to_mesh`: given one
    of an earlier call, the same mesh results on every rank)."""
    mesh, cell_tags, facet_tags, partition = compat.model_to_mesh(gmsh.model, comm, ROOT, gdim,
                                                                  partition)
    cell_tags.name, facet_tags.name = "cell_tags", "facet_tags"
    return mesh, cell_tags, facet_tags, partition
