"""Writing meshes and fields (XDMF, readable by ParaView on both dolfinx releases)."""

from __future__ import annotations

from pathlib import Path

from dolfinx.io import XDMFFile

from . import compat


def write_mesh(meshdata, path: str | Path) -> Path:
    """The mesh with its cell and facet tags, in one XDMF file (collective)."""
    mesh = meshdata.mesh
    tdim = mesh.topology.dim
    mesh.topology.create_connectivity(tdim - 1, tdim)
    path = Path(path)
    with XDMFFile(mesh.comm, str(path), "w") as xdmf:
        xdmf.write_mesh(mesh)
        compat.write_meshtags(xdmf, meshdata.cell_tags, mesh)
        compat.write_meshtags(xdmf, meshdata.facet_tags, mesh)
    return path
