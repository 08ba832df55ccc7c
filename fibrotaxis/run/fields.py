"""The fields files (docs/outputs.md, "The fields"): P1 copies of the accepted state's fields in
SI units at the physical time, one XDMF part per mesh, and one temporal collection across the
parts, `fields-all.xdmf`, the file a user opens once for the whole run. The solver's state is
never scaled: the copies are.

The parts are `fields.xdmf`, then `fields-k.xdmf` after the k-th remesh or restart: an XDMF
series holds one mesh, and a killed run's part may end mid-write. Each part is opened for one
output time and closed after it (HDF5 writes its index only on closing: a file held open is
unreadable after a kill). dolfinx writes one temporal series per field; the collection holds one
grid per output time with the mesh and every field, pointing into the parts' HDF5 files, and is
replaced atomically after every output time, so that it names only data that is complete.
Collective; rank 0 writes the collection.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from contextlib import contextmanager
from pathlib import Path

from dolfinx import fem
from dolfinx.io import XDMFFile

from fibrotaxis import compat
from fibrotaxis.run.output import replace_file

__all__ = ["COLLECTION", "FieldSeries", "si_scales", "part_grid"]

#: the file that lists every output time of every part
COLLECTION = "fields-all.xdmf"
#: the fields whose SI values are the model's times a scale; the rest (c, μ) are dimensionless
QUANTITY = {"u": "length", "v": "velocity", "p": "stress"}
#: length units per geometry kind (m to µm; the channel, posed in metres, keeps them)
LENGTH_UNIT = {"turek_hron": 1.0}
MICROMETRE = 1e6


def si_scales(problem) -> dict[str, float]:
    """Model unit → output unit: lengths and displacements in µm (the channel's in m), velocities
    in µm/s (m/s), pressure in Pa, time in s."""
    d = problem.dimless
    unit = LENGTH_UNIT.get(problem.scene["geometry"]["kind"], MICROMETRE)
    return {"length": d.length * unit, "velocity": d.velocity * unit, "stress": d.stress,
            "time": d.time}


@contextmanager
def _geometry_scaled(mesh, factor: float):
    """The mesh's node coordinates × `factor` while XDMF writes them (it writes the geometry the
    mesh holds), then restored bit for bit: the solver's mesh is the one written."""
    x = mesh.geometry.x
    kept = x.copy()
    x *= factor
    try:
        yield
    finally:
        x[:] = kept


class _Part:
    """One XDMF file: the mesh (lengths in the output unit), then the fields at each time."""

    def __init__(self, problem, path: Path, scales: dict[str, float]):
        self.problem, self.path, self.scales = problem, path, scales
        mesh = problem.mesh
        self.P1v = compat.function_space(mesh, "Lagrange", 1, (mesh.geometry.dim,))
        self.P1 = compat.function_space(mesh, "Lagrange", 1)
        with XDMFFile(mesh.comm, str(path), "w") as xdmf, \
                _geometry_scaled(mesh, scales["length"]):
            xdmf.write_mesh(mesh)

    def write(self, t_s: float) -> None:
        with XDMFFile(self.problem.mesh.comm, str(self.path), "a") as xdmf:
            for name in self.problem.fields.names:
                xdmf.write_function(self.field(name), t_s)

    def field(self, name: str) -> fem.Function:
        """A P1 copy of a field of the accepted state (higher degrees interpolated), in SI units."""
        f = self.problem.field(name)
        if compat.element_degree(f.function_space) > 1:
            g = fem.Function(self.P1v if f.ufl_shape else self.P1, name=name)
            g.interpolate(f)
            f = g
        if name in QUANTITY:
            f.x.array[:] *= self.scales[QUANTITY[name]]
        return f


def part_grid(path: Path) -> str:
    """The collection's grid of the output time last written to the part `path`: the part's mesh
    and the last grid of each field's series, as XML."""
    domain = ET.parse(path).getroot().find("Domain")
    mesh = domain.find("Grid[@GridType='Uniform']")
    last = [series.findall("Grid")[-1]
            for series in domain.findall("Grid[@CollectionType='Temporal']")]
    grid = ET.Element("Grid", Name="fields", GridType="Uniform")
    grid.extend(mesh.findall("Topology") + mesh.findall("Geometry") + [last[0].find("Time")]
                + [a for g in last for a in g.findall("Attribute")])
    ET.indent(grid, space="  ", level=3)
    return "      " + ET.tostring(grid, encoding="unicode") + "\n"


class FieldSeries:
    """The parts and the collection of one run. `state`: a restart's (`state()` of the run it
    continues): the collection goes on from the times it lists, the fields in a new part."""

    def __init__(self, problem, out: Path, state: dict | None = None):
        self.out, self.rank0 = out, problem.mesh.comm.rank == 0
        self.segments, self.grids = 0, []
        self.written_at = None      # the model time of the last fields written
        if state is not None:       # (a checkpoint older than the collection starts one)
            self.segments, self.grids = state["segments"] + 1, list(state.get("collection", []))
        self._open(problem)
        if state is not None:       # without the times a killed run wrote past its checkpoint
            self._write_collection()

    def _open(self, problem) -> None:
        name = f"fields-{self.segments}.xdmf" if self.segments else "fields.xdmf"
        self.problem, self.scales = problem, si_scales(problem)
        self.part = _Part(problem, self.out / name, self.scales)

    def rebind(self, problem) -> None:
        """Go on with a rebuilt problem, in a new part."""
        self.segments += 1
        self._open(problem)

    def write(self, t: float) -> None:
        """The fields at model time `t` (the accepted state's), and the collection with them."""
        self.part.write(t * self.scales["time"])
        self.written_at = t
        if self.rank0:
            self.grids.append(part_grid(self.part.path))
            self._write_collection()

    def _write_collection(self) -> None:
        text = ('<?xml version="1.0"?>\n<Xdmf Version="3.0">\n  <Domain>\n    <Grid Name="fields" '
                'GridType="Collection" CollectionType="Temporal">\n' + "".join(self.grids)
                + "    </Grid>\n  </Domain>\n</Xdmf>\n")
        if self.rank0:
            replace_file(self.out / COLLECTION, lambda f: f.write(text.encode()))

    def state(self) -> dict:
        """The part count and the collection's grids (rank 0's), for a checkpoint."""
        return {"segments": self.segments, "collection": list(self.grids)}
