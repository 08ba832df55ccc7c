"""Pictures of a mesh and of a state (pyvista, off-screen). Reads the state, never changes it;
the figures drawn from a run's files are `figures`'."""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import numpy as np

from fibrotaxis import compat  # first: loads VTK before dolfinx (see compat)
from fibrotaxis.meshes import tags as T

__all__ = ["mesh_picture", "final_state_picture"]

# headless: render through EGL (Mesa), never an X server (see the README's set-up notes)
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")

#: the facet tags' colours, each dark enough for its legend entry (VTK writes the text in it)
_COLORS = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3",
           "#8c8c8c", "#a6761d", "#1b9e77", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]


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
    cell_colors = {T.FLUID: "#6baed6", T.SOLID: "#fd8d3c"}
    lit = tdim == 3         # 2D unlit: the fills are their legend's colours; 3D shaded surfaces
    for tag, name in T.CELL_NAMES.items():
        part = cells.extract_cells(np.flatnonzero(marker == tag))
        if part.n_cells:
            plotter.add_mesh(part, color=cell_colors[tag], show_edges=True, edge_color="#9a9a9a",
                             line_width=0.3, opacity=1.0 if tdim == 2 else 0.25, lighting=lit)
            legend.append([f"{name} cells ({part.n_cells})", cell_colors[tag]])
    for i, tag in enumerate(np.unique(ft.values)):
        color = _COLORS[i % len(_COLORS)]
        plotter.add_mesh(_grid(mesh, tdim - 1, ft.indices[ft.values == tag]), color=color,
                         line_width=4, lighting=lit)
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


def _state_grid(problem):
    """The last accepted state on P1, c and u (as point data "c", "u"; the cell tags as cell data
    "tag"), on the whole mesh: each rank's owned cells gathered on rank 0 into one grid whose
    points are the P1 dofs in their global numbering (None on the other ranks)."""
    import pyvista
    from dolfinx import fem

    mesh = problem.mesh
    d, tdim = mesh.geometry.dim, mesh.topology.dim
    P1 = compat.function_space(mesh, "Lagrange", 1)
    topology, types, x = compat.vtk_mesh(P1)        # points: the local P1 dofs
    imap = P1.dofmap.index_map
    glob = imap.local_to_global(np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32))
    owned = mesh.topology.index_map(tdim).size_local  # owned cells first, any ghosts after
    cells = topology.reshape(len(types), -1)[:owned].copy()
    cells[:, 1:] = glob[cells[:, 1:]]                 # (one cell type: n, its n points)
    c = fem.Function(P1)
    c.interpolate(problem.field("c"))
    u = np.zeros((len(glob), 3))
    if problem.scene.uses("solid"):
        uh = fem.Function(compat.function_space(mesh, "Lagrange", 1, (d,)))
        uh.interpolate(problem.field("u"))
        u[:, :d] = uh.x.array.reshape(-1, d)
    ct = problem.meshdata.cell_tags
    tag = np.zeros(owned, dtype=np.int32)
    mine = ct.indices < owned
    tag[ct.indices[mine]] = ct.values[mine]
    parts = mesh.comm.gather((glob, x, c.x.array.real.copy(), u, cells, types[:owned], tag), root=0)
    if parts is None:
        return None
    points, cvals, uvals = np.zeros((imap.size_global, 3)), np.zeros(imap.size_global), \
        np.zeros((imap.size_global, 3))
    for g, xs, cs, us, *_ in parts:          # a point shared by ranks has the same values
        points[g], cvals[g], uvals[g] = xs, cs, us
    grid = pyvista.UnstructuredGrid(np.concatenate([p[4] for p in parts]).ravel(),
                                    np.concatenate([p[5] for p in parts]), points)
    grid.point_data["c"], grid.point_data["u"] = cvals, uvals
    grid.cell_data["tag"] = np.concatenate([p[6] for p in parts])
    return grid


#: a horizontal colour bar, its tick labels above it: in 2D over the gas at the picture's top,
#: in 3D under the layer (seen from above, the droplet fills the top)
_BAR = dict(vertical=False, width=0.3, height=0.06, n_labels=5, fmt="%.3g", label_font_size=18,
            color="black")
_BAR_Y = {2: 0.8, 3: 0.04}


def _colour_bar(plotter, key: str, title: str) -> None:
    """The title of the bar `key` (the last mesh's) written left of the bar: VTK writes it
    among the tick labels."""
    bar = plotter.scalar_bars[key]
    bar.SetTitle("")
    x, y = bar.GetPositionCoordinate().GetValue()[:2]
    text = plotter.add_text(title, position=(x - 0.025, y + 0.3 * _BAR["height"]), viewport=True,
                            font_size=12, color="black")
    text.GetTextProperty().SetJustificationToRight()
    text.GetTextProperty().SetVerticalJustificationToCentered()


def final_state_picture(problem, path, magnify: float = 1.0, fibers=(),
                        status: str = "completed") -> Path | None:
    """The state of a run on its deformed mesh: displaced by `magnify` × u (default: true
    scale; magnifying the whole picture would make the c = 1/2 line overhang a high ridge: the
    ridges are drawn magnified in droplet.png's insets, solid only), the fluid coloured by c (2D),
    the solid by u_y, the c = 1/2 iso-line (3D: iso-surface, seen obliquely), the fiber
    directions as arrows, the run's `status` in the title unless "completed". The coloured
    meshes are unlit, so that each colour is its value's. Collective: every rank hands its cells to rank 0, which draws
    (the path there, None elsewhere)."""
    import pyvista

    grid = _state_grid(problem)
    if grid is None:
        return None
    d = problem.mesh.geometry.dim
    u = grid.point_data["u"]
    grid.point_data["u_y"] = u[:, 1] * problem.dimless.length * 1e6
    grid.points[:] = grid.points + magnify * u
    tag = grid.cell_data["tag"]
    plotter = pyvista.Plotter(off_screen=True, window_size=(1800, 900))
    fluid = grid.extract_cells(np.flatnonzero(tag == T.FLUID))
    bar = dict(_BAR, position_y=_BAR_Y[d])
    if d == 2:
        plotter.add_mesh(fluid, scalars="c", cmap="Blues", clim=[0, 1], lighting=False,
                         scalar_bar_args=dict(bar, title="c", position_x=0.1))
        _colour_bar(plotter, "c", "c")
    if problem.scene.uses("solid"):
        solid = grid.extract_cells(np.flatnonzero(tag == T.SOLID))
        top = float(np.abs(solid.point_data["u_y"]).max()) or 1.0   # white at u_y = 0
        plotter.add_mesh(solid, scalars="u_y", cmap="coolwarm", clim=[-top, top], lighting=False,
                         scalar_bar_args=dict(bar, title="u_y", position_x=0.62))
        _colour_bar(plotter, "u_y", "u_y [µm]" + (f" (drawn ×{magnify:g})" if magnify != 1 else ""))
        if d == 3:      # unlit, the layer's faces meet without a shade: draw its edges
            plotter.add_mesh(solid.extract_feature_edges(), color="#555555", line_width=1)
    # 3D: the droplet's c = 1/2 surface over the solid (a half domain shows its section)
    plotter.add_mesh(fluid.contour([0.5], scalars="c"), **(
        dict(color="black", line_width=3) if d == 2 else dict(color="#6baed6", opacity=0.85)))
    _fiber_arrows(plotter, problem.meshdata.spec, fibers, d)
    t_s = problem.ga.t * problem.dimless.time
    title = f"{problem.scene.name}: t = {t_s:.4g} s" + (
        "" if status == "completed" else f"; run {status}")
    text = plotter.add_text("\n".join(textwrap.wrap(title, 110)), position=(0.006, 0.985),
                            viewport=True, font_size=11, color="black")
    text.GetTextProperty().SetVerticalJustificationToTop()
    _camera(plotter, problem.meshdata.spec, d)
    path = Path(path)
    plotter.screenshot(str(path))
    plotter.close()
    return path


def _fiber_arrows(plotter, spec, fibers, d: int) -> None:
    """One arrow per fiber family, centred in the layer near its left end (3D: in the face
    toward the camera, the mid-plane of a half domain)."""
    import pyvista
    if not fibers:                     # a layer without fibers, or no layer at all
        return
    z = 0.0 if d == 2 else spec.box[2] * (0.5 if spec.half else 1.0)
    centre = np.array([0.05 * spec.box[0], 0.5 * spec.solid_thickness, z])
    for direction in fibers:
        vec = np.zeros(3)
        vec[:d] = direction[:d]
        length = 0.6 * spec.solid_thickness / max(abs(vec[1]), 0.3)
        plotter.add_mesh(pyvista.Arrow(start=centre - 0.5 * length * vec, direction=vec,
                                       scale=length), color="black", lighting=False)


def _camera(plotter, spec, d: int) -> None:
    """2D: the whole box, square on; 3D: from above the +z side, y up (a half domain shows its
    section by the mid-plane)."""
    if d == 2:
        plotter.view_xy()
        plotter.camera.tight(padding=0.02)
        return
    centre = np.array(spec.box) / 2
    centre[1] = spec.solid_thickness
    size = max(spec.box)
    plotter.camera_position = [tuple(centre + size * np.array([0.35, 0.7, 1.1])),
                               tuple(centre), (0.0, 1.0, 0.0)]
