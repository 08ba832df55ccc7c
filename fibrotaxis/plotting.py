"""Pictures (pyvista, off-screen). Reads the state, never changes it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import compat  # first: loads VTK before dolfinx (see compat)
from fibrotaxis.meshes import tags as T

__all__ = ["mesh_picture"]

_COLORS = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3",
           "#8c8c8c", "#ccb974", "#64b5cd", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]


def _grid(mesh, dim=None, entities=None):
    import pyvista
    return pyvista.UnstructuredGrid(*compat.vtk_mesh(mesh, dim, entities))


def mesh_picture(meshdata, path: str | Path, title: str = "") -> Path:
    """The mesh with its cell tags (fill) and facet tags (coloured edges, 2D; surfaces, 3D).

    Each rank draws the cells it owns: call it in serial for the whole mesh."""
    import pyvista
    mesh, ct, ft = meshdata.mesh, meshdata.cell_tags, meshdata.facet_tags
    tdim = mesh.topology.dim
    mesh.topology.create_connectivity(tdim - 1, tdim)
    cells = _grid(mesh)
    marker = np.zeros(cells.n_cells, dtype=np.int32)
    drawn = ct.indices < cells.n_cells
    marker[ct.indices[drawn]] = ct.values[drawn]
    lo, hi = mesh.geometry.x.min(axis=0), mesh.geometry.x.max(axis=0)
    aspect = (hi[1] - lo[1]) / (hi[0] - lo[0]) if tdim == 2 else 0.6
    # the mesh on the left, its legend in a narrow panel on the right
    plotter = pyvista.Plotter(off_screen=True, shape=(1, 2), col_weights=[4, 1], border=False,
                              window_size=(1800, int(1440 * aspect) + 100))
    legend = []
    cell_colors = {T.FLUID: "#9ecae1", T.SOLID: "#fdae6b"}
    for tag, name in T.CELL_NAMES.items():
        part = cells.extract_cells(np.flatnonzero(marker == tag))
        if part.n_cells:
            plotter.add_mesh(part, color=cell_colors[tag], show_edges=True, edge_color="#9a9a9a",
                             line_width=0.3, opacity=1.0 if tdim == 2 else 0.25)
            legend.append([f"{name} cells ({part.n_cells})", cell_colors[tag]])
    for i, tag in enumerate(np.unique(ft.values)):
        color = _COLORS[i % len(_COLORS)]
        plotter.add_mesh(_grid(mesh, tdim - 1, ft.indices[ft.values == tag]), color=color,
                         line_width=4)
        legend.append([f"{T.FACET_NAMES.get(int(tag), tag)} ({int(tag)})", color])
    if tdim == 2:
        plotter.view_xy()
    else:
        plotter.view_isometric()
    plotter.camera.tight(padding=0.03)
    if title:
        plotter.add_text(title, font_size=10, position="upper_edge")
    plotter.subplot(0, 1)
    plotter.add_legend(legend, bcolor="white", face="rectangle", size=(0.95, 0.9), loc="center")
    path = Path(path)
    plotter.screenshot(str(path))
    plotter.close()
    return path
