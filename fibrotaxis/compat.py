"""Every difference between the dolfinx releases we support, in one place.

Debian 12 ships dolfinx 0.5.2 (ufl 2022.2), Debian 13 dolfinx 0.9.0 (ufl 2024.2). The rest of
the code calls these functions and never tests the version itself.
"""

from __future__ import annotations

import functools
import importlib.util
import sys

# dolfinx 0.5.2 switches the interpreter to RTLD_GLOBAL; VTK (pyvista) loaded after it binds its
# C++ symbols into dolfinx's libraries and aborts when rendering. Loading VTK first avoids it
# (importing pyvista is not enough: it loads VTK lazily). Harmless on 0.9.
if "dolfinx" not in sys.modules and importlib.util.find_spec("vtkmodules") is not None:
    import vtkmodules.all  # noqa: F401

import numpy as np  # noqa: E402
import dolfinx  # noqa: E402
import dolfinx.fem.petsc  # noqa: E402,F401  (makes dolfinx.fem.petsc available on 0.5.2)
import dolfinx.io  # noqa: E402
import dolfinx.plot  # noqa: E402

__all__ = ["DOLFINX_VERSION", "model_to_mesh", "write_meshtags", "vtk_mesh", "jit_kwargs", "entity_coordinates",
           "function_space", "mixed_space", "quadrature_space", "interpolate_quadrature",
           "petsc_vec", "eval_at_points", "geometry_cells", "banded_partition", "expression"]

DOLFINX_VERSION: tuple[int, int] = tuple(int(x) for x in dolfinx.__version__.split(".")[:2])
_OLD = DOLFINX_VERSION < (0, 7)

from dolfinx.io import gmshio as _gmshio  # noqa: E402  (0.5.2 needs the explicit import)

if _OLD:
    import ufl
else:
    import basix.ufl


def model_to_mesh(model, comm, rank: int, gdim: int, partition=None):
    """gmsh model (built on `rank`) → (mesh, cell_tags, facet_tags, partition), distributed
    over `comm`.

    Cells sharing a facet across ranks are ghosted (shared_facet), so that interior-facet
    integrals over the fluid–solid interface see both sides on every rank. `partition`: this
    rank's part of the cell partition (the graph partitioner's destinations, (offsets, data)),
    as returned by an earlier call for the same model: replayed, it gives the same mesh on every
    rank; `banded_partition` otherwise, which gives it too (and which `partition` records, so
    that a restart does not depend on it staying the same)."""
    recorded = {}

    def graph_partitioner(comm_, nparts, graph, ghosting):
        if partition is not None:
            return dolfinx.cpp.graph.AdjacencyList_int32(partition[1], partition[0])
        destinations = banded_partition(graph, nparts, ghosting)
        recorded["partition"] = (destinations.offsets.copy(), destinations.array.copy())
        return destinations

    if _OLD:  # 0.5.2 ghosts shared facets by default, and its model_to_mesh takes no partitioner
        partitioner = dolfinx.cpp.mesh.create_cell_partitioner(graph_partitioner)
        create = _gmshio.create_mesh
        _gmshio.create_mesh = functools.partial(create, partitioner=partitioner)
        try:
            out = _gmshio.model_to_mesh(model, comm, rank, gdim=gdim)[:3]
        finally:
            _gmshio.create_mesh = create
    else:
        partitioner = dolfinx.cpp.mesh.create_cell_partitioner(
            graph_partitioner, dolfinx.mesh.GhostMode.shared_facet)
        out = _gmshio.model_to_mesh(model, comm, rank, gdim=gdim, partitioner=partitioner)[:3]
    return (*out, partition if partition is not None else recorded["partition"])


def banded_partition(graph, nparts: int, ghosting: bool):
    """A partition of a dual graph held whole by one rank (the others' empty) into `nparts`
    parts that does not vary from run to run, unlike the graph partitioners here (SCOTCH's
    result changes from one call to the next even with a fixed seed): the Gibbs–Poole–Stockmeyer
    ordering cut into equal bands. Destinations per node: its owner, then (`ghosting`) the
    owners of its neighbours, which ghost it."""
    n, offsets, adj = graph.num_nodes, graph.offsets, graph.array
    if n == 0:
        return dolfinx.cpp.graph.AdjacencyList_int32(np.zeros(0, np.int32), np.zeros(1, np.int32))
    if adj.size and adj.max() >= n:
        raise RuntimeError("banded_partition needs the whole graph on one rank")
    order = np.asarray(dolfinx.cpp.graph.reorder_gps(dolfinx.cpp.graph.AdjacencyList_int32(
        adj.astype(np.int32), offsets.astype(np.int32))), dtype=np.int64)
    owner = (order * nparts // n).astype(np.int32)
    if not ghosting:
        return dolfinx.cpp.graph.AdjacencyList_int32(owner, np.arange(n + 1, dtype=np.int32))
    node = np.repeat(np.arange(n), np.diff(offsets))
    other = owner[adj]
    ghosts = np.unique(np.column_stack([node, other])[other != owner[node]], axis=0)
    count = 1 + np.bincount(ghosts[:, 0], minlength=n)
    out_offsets = np.concatenate([[0], np.cumsum(count)]).astype(np.int32)
    data = np.empty(out_offsets[-1], dtype=np.int32)
    data[out_offsets[:-1]] = owner
    first = np.searchsorted(ghosts[:, 0], ghosts[:, 0])       # each node's first ghost row
    data[out_offsets[ghosts[:, 0]] + 1 + np.arange(len(ghosts)) - first] = ghosts[:, 1]
    return dolfinx.cpp.graph.AdjacencyList_int32(data, out_offsets)


def write_meshtags(xdmf: dolfinx.io.XDMFFile, tags, mesh) -> None:
    if _OLD:
        xdmf.write_meshtags(tags)
    else:
        xdmf.write_meshtags(tags, mesh.geometry)


def vtk_mesh(mesh, dim: int | None = None, entities=None):
    """(topology, cell types, geometry) arrays for pyvista.UnstructuredGrid."""
    make = dolfinx.plot.create_vtk_mesh if _OLD else dolfinx.plot.vtk_mesh
    if dim is None:
        return make(mesh)
    return make(mesh, dim, entities)


def jit_kwargs(form_compiler: dict | None = None, jit: dict | None = None) -> dict:
    """Keyword arguments of fem.form / NonlinearProblem for form-compiler and JIT options."""
    names = ("form_compiler_params", "jit_params") if _OLD else ("form_compiler_options", "jit_options")
    return {names[0]: form_compiler or {}, names[1]: jit or {}}


def _element(mesh, family: str, degree: int, shape: tuple[int, ...] = ()):
    if _OLD:
        if shape:
            return ufl.VectorElement(family, mesh.ufl_cell(), degree, dim=shape[0])
        return ufl.FiniteElement(family, mesh.ufl_cell(), degree)
    return basix.ufl.element(family, mesh.topology.cell_name(), degree, shape=shape or None)


def function_space(mesh, family: str, degree: int, shape: tuple[int, ...] = ()):
    """Scalar (shape ()) or vector (shape (n,)) Lagrange-type space."""
    if _OLD:
        return dolfinx.fem.FunctionSpace(mesh, _element(mesh, family, degree, shape))
    return dolfinx.fem.functionspace(mesh, _element(mesh, family, degree, shape))


def own_space(V):
    """A space on V's mesh with V's element and a dofmap of its own (for a collapsed sub-space:
    `fibrotaxis.problem.spaces.collapse`)."""
    if _OLD:
        return dolfinx.fem.FunctionSpace(V.mesh, V.ufl_element())
    return dolfinx.fem.functionspace(V.mesh, V.ufl_element())


def quadrature_space(mesh, degree: int):
    """Scalar values at the points of the default quadrature rule of `degree` (integrals of its
    functions with that rule are exact sums over the points)."""
    if _OLD:
        element = ufl.FiniteElement("Quadrature", mesh.ufl_cell(), degree, quad_scheme="default")
        return dolfinx.fem.FunctionSpace(mesh, element)
    return dolfinx.fem.functionspace(mesh, basix.ufl.quadrature_element(
        mesh.topology.cell_name(), value_shape=(), degree=degree))


def mixed_space(mesh, components: list[tuple]):
    """Mixed space from [(family, degree, shape), ...]."""
    elements = [_element(mesh, *c) for c in components]
    if _OLD:
        return dolfinx.fem.FunctionSpace(mesh, ufl.MixedElement(elements))
    return dolfinx.fem.functionspace(mesh, basix.ufl.mixed_element(elements))


def petsc_vec(u):
    """The PETSc vector behind a dolfinx Function."""
    return u.vector if _OLD else u.x.petsc_vec


def gmsh_version() -> tuple[int, int]:
    """gmsh's API version (major, minor); readable before gmsh.initialize()."""
    import gmsh
    return gmsh.GMSH_API_VERSION_MAJOR, gmsh.GMSH_API_VERSION_MINOR


def gmsh_distance_sampling_option() -> str:
    """Name of the Distance field's per-curve sampling option (renamed in gmsh 4.11)."""
    return "NumPointsPerCurve" if gmsh_version() < (4, 11) else "Sampling"


def entity_coordinates(mesh, dim: int, entities):
    """Coordinates of the vertices of mesh entities, shape (n_entities, n_vertices, 3)."""
    if _OLD:
        geo = dolfinx.cpp.mesh.entities_to_geometry(mesh._mesh, dim, entities, False)
    else:
        geo = dolfinx.mesh.entities_to_geometry(mesh, dim, entities, False)
    return mesh.geometry.x[geo]


def element_degree(V) -> int:
    """Polynomial degree of a (Lagrange-type) function space."""
    e = V.ufl_element()
    return e.degree() if _OLD else e.embedded_superdegree


def expression(expr, V):
    """The UFL expression `expr` compiled at the interpolation points of V (for repeated
    `Function.interpolate` without compiling again)."""
    points = V.element.interpolation_points
    return dolfinx.fem.Expression(expr, points() if callable(points) else points)


def interpolate_expression(f, expr) -> None:
    """f ← interpolant of the UFL expression `expr` at f's interpolation points."""
    f.interpolate(expression(expr, f.function_space))


def interpolate_quadrature(q, expr) -> None:
    """q (on a quadrature_space) ← `expr` at its quadrature points. dolfinx 0.5's quadrature
    element has no interpolation points: evaluate at the rule's points (basix's default rule,
    the one FFCx integrates with) cell by cell and place by the cell dofs."""
    if not _OLD:
        interpolate_expression(q, expr)
        return
    import basix
    V = q.function_space
    mesh = V.mesh
    degree = V.ufl_element().degree()
    cell = basix.cell.string_to_type(mesh.topology.cell_name())
    points, _ = basix.make_quadrature(cell, degree)
    n_cells = mesh.topology.index_map(mesh.topology.dim).size_local \
        + mesh.topology.index_map(mesh.topology.dim).num_ghosts
    values = dolfinx.fem.Expression(expr, points).eval(np.arange(n_cells, dtype=np.int32))
    q.x.array[cell_dofs(V, n_cells)] = values.reshape(n_cells, -1)


def cell_dofs(V, n_cells: int):
    """(n_cells, dofs per cell) array of a scalar space's cell dofs."""
    dm = V.dofmap
    if _OLD:
        return dm.list.array.reshape(-1, dm.dof_layout.num_dofs)[:n_cells]
    return dm.list[:n_cells]


def geometry_cells(mesh) -> np.ndarray:
    """The mesh geometry's cell-to-node array (flat on 0.5.2, 2D on 0.9)."""
    dm = mesh.geometry.dofmap
    return dm.array if _OLD else dm


def eval_at_points(f, points):
    """f at `points` (shape (n, 3)) that lie in this rank's owned cells: (values (n, value
    size), found (n,) bool); rows not found are 0."""
    import dolfinx.geometry as G
    mesh = f.function_space.mesh
    tdim = mesh.topology.dim
    owned = np.arange(mesh.topology.index_map(tdim).size_local, dtype=np.int32)
    if _OLD:
        tree = G.BoundingBoxTree(mesh, tdim, owned)
        colliding = G.compute_colliding_cells(mesh, G.compute_collisions(tree, points), points)
    else:
        tree = G.bb_tree(mesh, tdim, entities=owned)
        colliding = G.compute_colliding_cells(mesh, G.compute_collisions_points(tree, points),
                                              points)
    size = f.function_space.dofmap.index_map_bs
    values = np.zeros((len(points), size))
    found = np.array([len(colliding.links(i)) > 0 for i in range(len(points))], dtype=bool)
    if found.any():
        cells = np.array([colliding.links(i)[0] for i in np.flatnonzero(found)], dtype=np.int32)
        values[found] = f.eval(points[found], cells).reshape(len(cells), size)
    return values, found
