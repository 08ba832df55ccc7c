"""The fields files (fibrotaxis.run.fields): SI copies of the state on its mesh in µm at the
physical time, the solver's state and mesh untouched, and one collection across the parts that
VTK's XDMF reader (ParaView's) opens, across remeshes and a restart."""

import csv

import numpy as np
import pytest
import vtkmodules.all as vtk
from mpi4py import MPI
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline

from fibrotaxis import problem as P, scene
from fibrotaxis.run import fields
from fibrotaxis.run.driver import resume, run_scene
from meshtools import COARSE

#: coarse Fig. 3 at eps = 80 um (7k dofs)
TINY = {**COARSE, "numerics.eps": 80e-6, "outputs.pictures": False}
#: a constant pressure and linear fields (exact in P1 and P2): u = K X, v = K (y, 0)
PRESSURE, K = 2.0, 0.01


def _reader(path):
    """VTK's XDMF reader on `path`, and the times it offers."""
    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    times = reader.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    return reader, list(times or ())


def _read(path):
    """The collection at `path` through VTK's XDMF reader: {time: (points, arrays by name)}."""
    reader, times = _reader(path)
    out = {}
    for t in times:
        reader.UpdateTimeStep(t)
        grid = reader.GetOutputDataObject(0)
        data = grid.GetPointData()
        out[t] = (vtk_to_numpy(grid.GetPoints().GetData()).astype(float),
                  {data.GetArrayName(i): vtk_to_numpy(data.GetArray(i)).astype(float)
                   for i in range(data.GetNumberOfArrays())})
    return out


def _problem():
    problem = P.build(scene.load("fig3", TINY), MPI.COMM_SELF)
    P.set_initial_state(problem)
    y = problem.ga.y_n.x.array
    for name in ("u", "v", "p"):
        V, dofs = problem.fields.collapsed(name)
        x = V.tabulate_dof_coordinates()[:, :2]
        value = {"u": K * x, "v": K * np.column_stack([x[:, 1], 0 * x[:, 1]]),
                 "p": np.full((len(x), 1), PRESSURE)}[name]
        y[dofs] = value.ravel()
    return problem


def test_the_fields_are_si_copies_and_the_state_is_untouched(tmp_path):
    """Coordinates and u in µm, v in µm/s, p in Pa, at t in s; the mesh and the state the
    solver holds are bit for bit those before the write."""
    problem = _problem()
    x0, y0 = problem.mesh.geometry.x.copy(), problem.ga.y_n.x.array.copy()
    series = fields.FieldSeries(problem, tmp_path)
    series.write(0.5)
    assert np.array_equal(problem.mesh.geometry.x, x0)
    assert np.array_equal(problem.ga.y_n.x.array, y0)
    d = problem.dimless
    L_um, U_um = d.length * 1e6, d.velocity * 1e6
    (t, (points, got)), = _read(tmp_path / fields.COLLECTION).items()
    assert t == pytest.approx(0.5 * d.time, rel=1e-15)
    assert points[:, :2].max(axis=0) == pytest.approx(np.array(problem.meshdata.spec.box) * L_um,
                                                      rel=1e-6)
    # the reader hands float32: 1e-6 relative
    assert got["u"][:, :2] == pytest.approx(K * points[:, :2], rel=1e-6, abs=1e-6 * L_um)
    assert got["v"][:, 0] == pytest.approx(K * points[:, 1] / L_um * U_um, rel=1e-6,
                                           abs=1e-6 * U_um)
    assert got["p"] == pytest.approx(PRESSURE * d.stress, rel=1e-6)
    assert set(got) == set(problem.fields.names)
    assert _reader(tmp_path / "fields.xdmf")[1] == [t], "the part opens on its own"


def test_the_collection_goes_on_across_parts_and_a_restart(tmp_path):
    """A remesh (here: the same problem again) starts a part the collection goes on into; a
    restart from a state taken before the last time drops that time and goes on in a new part."""
    problem = _problem()
    series = fields.FieldSeries(problem, tmp_path)
    series.write(1.0)
    saved = series.state()
    series.rebind(problem)
    series.write(2.0)
    assert saved["segments"] == 0 and series.state()["segments"] == 1
    assert list(_read(tmp_path / fields.COLLECTION)) == pytest.approx(
        [1.0 * problem.dimless.time, 2.0 * problem.dimless.time])
    again = fields.FieldSeries(problem, tmp_path, saved)
    assert list(_read(tmp_path / fields.COLLECTION)) == pytest.approx([problem.dimless.time])
    again.write(1.5)
    assert again.part.path.name == "fields-1.xdmf"
    assert list(_read(tmp_path / fields.COLLECTION)) == pytest.approx(
        [1.0 * problem.dimless.time, 1.5 * problem.dimless.time])


def test_a_remeshing_run_and_its_restart_write_one_collection(tmp_path):
    """Coarse Fig. 3 remeshing after nearly every step (margin 0.005 eps), fields every 2
    steps, to 2 ms, then restarted to 4 ms: the collection lists every output time once, in
    order, the physical times of the time series' rows, each on its own part's mesh, in µm."""
    s = scene.load("fig3", {**TINY, "numerics.dt": 5e-3, "numerics.time_stepping": "fixed",
                            "numerics.follow_interface": True, "numerics.remesh_margin": 0.005,
                            "outputs.every": 2})
    first = run_scene(s, tmp_path, t_end_s=0.002, progress=False)
    more = resume(tmp_path, t_end_s=0.004, progress=False)
    assert len(first["remeshes"]) >= 3 and len(more["remeshes"]) > len(first["remeshes"])
    with open(tmp_path / "timeseries.csv") as f:
        t_s = [float(row["t_s"]) for row in csv.DictReader(f)]
    got = _read(tmp_path / fields.COLLECTION)
    written = t_s[1::2] + ([t_s[-1]] if len(t_s) % 2 else [])
    assert list(got) == pytest.approx(written, rel=1e-9)
    box_um = np.array(s["geometry"]["box"]) * 1e6
    for points, arrays in got.values():
        assert points[:, :2].max(axis=0) == pytest.approx(box_um, rel=1e-6)
        assert len(arrays["c"]) == len(points)
    assert len({len(points) for points, _ in got.values()}) > 1, "the meshes differ"
