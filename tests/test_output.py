"""The writers of a run's folder (fibrotaxis.run.output) on their own: the time series' columns
and formats, the profiles in µm, files replaced whole, the summary's JSON, the folder's records,
and the run's writers fed step by step (fields every `every` steps and at the end, their state
for a restart). Through whole runs: test_checkpoint, test_guards (a full disk)."""

import csv
import json
import tomllib
from types import SimpleNamespace

import numpy as np
import pytest
from mpi4py import MPI

from fibrotaxis import scene
from fibrotaxis.parameters import dimensionless
from fibrotaxis.run import output

SELF = MPI.COMM_SELF


def _csv(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def test_the_time_series_keeps_its_columns_and_is_readable_as_it_goes(tmp_path):
    """A restart's rows first; ten digits; NaN for a column a row lacks (a checkpoint older than
    it); flushed after every row."""
    path = tmp_path / "timeseries.csv"
    series = output.TimeSeriesWriter(path, ["t_s", "x", "y"], SELF,
                                     rows=[{"y": 2.0, "t_s": 0.1, "x": 1 / 3}])
    series.write({"t_s": 0.2, "x": 2.0})
    assert _csv(path) == [["t_s", "x", "y"], ["0.1", "0.3333333333", "2"], ["0.2", "2", "nan"]]
    series.close()


def test_the_profiles_are_in_micrometres_at_their_times(tmp_path):
    profiles = output.ProfileWriter(tmp_path / "interface.csv", ["X", "uy"], 160.0, SELF)
    profiles.add(0.5, np.array([[1.0, 0.5], [2.0, -0.25]]))
    profiles.add(1.5, np.array([[3.0, 0.0]]))
    assert not (tmp_path / "interface.csv").exists(), "written at the end"
    profiles.close()
    assert _csv(tmp_path / "interface.csv") == [["t_s", "X_um", "uy_um"], ["0.5", "160", "80"],
                                                ["0.5", "320", "-40"], ["1.5", "480", "0"]]


def test_a_file_is_replaced_whole_or_not_at_all(tmp_path):
    path = tmp_path / "summary.json"
    path.write_text("old")

    def failing(f):
        f.write(b"half")
        raise OSError("No space left on device")
    with pytest.raises(OSError):
        output.replace_file(path, failing)
    assert path.read_text() == "old"
    output.replace_file(path, lambda f: f.write(b"new"))
    assert path.read_text() == "new" and not (tmp_path / "summary.json.tmp").exists()


def test_the_summary_takes_numpy_numbers_and_tuples(tmp_path):
    output.write_summary(tmp_path, {"a": np.float64(0.5), "n": np.int64(3), "b": (1, 2)}, SELF)
    assert json.loads((tmp_path / "summary.json").read_text()) == {"a": 0.5, "n": 3, "b": [1, 2]}


def test_the_folder_records_the_scene_its_numbers_and_its_restarts(tmp_path):
    s = scene.load("fig3")
    d = dimensionless(s)
    out = output.prepare(tmp_path / "run", s, d, SELF)
    assert tomllib.loads((out / "scene.toml").read_text()) == s.as_toml_dict()
    record = json.loads((out / "run.json").read_text())
    assert record["scene"] == "fig3" and record["dimensionless"] == json.loads(
        json.dumps(d.as_dict()))
    assert {"fibrotaxis", "git_revision", "dolfinx", "mpi_ranks", "blas"} <= set(record["versions"])
    output.record_restart(out, 7, 0.25, SELF)
    output.record_restart(out, 9, 0.5, SELF)
    restarts = json.loads((out / "run.json").read_text())["restarts"]
    assert [(r["step"], r["t_s"]) for r in restarts] == [(7, 0.25), (9, 0.5)]
    (tmp_path / "a file").write_text("")
    with pytest.raises(output.OutputError, match="cannot write the output folder"):
        output.prepare(tmp_path / "a file" / "run", s, d, SELF)


class _Fields:
    """What RunOutputs asks of a FieldSeries."""

    def __init__(self, state=None):
        self.times, self.written_at = [], None
        self.segments = state["segments"] + 1 if state else 0

    def write(self, t):
        self.times.append(t)
        self.written_at = t

    def rebind(self, problem):
        self.segments += 1

    def state(self):
        return {"segments": self.segments}


class _Recorder:
    """A droplet recorder's face: the problem it measures, units, rows, the point sets."""

    columns = ["t_s"]

    def __init__(self, rows=()):
        self.problem = SimpleNamespace(mesh=SimpleNamespace(comm=SELF), ga=SimpleNamespace(t=0.0))
        self.d = SimpleNamespace(length=1e-4, time=2.0)
        self.rows = list(rows)

    def surface(self):
        return np.array([[self.problem.ga.t, 0.0, 0.0, 0.0]])

    def outline(self):
        return np.array([[self.problem.ga.t, 1.0]])

    def step(self, outputs, t):
        self.problem.ga.t = t
        self.rows.append({"t_s": t * self.d.time})
        outputs(self.rows[-1])


def test_the_run_writes_fields_every_few_steps_and_at_the_end_and_goes_on_after_a_restart(
        tmp_path):
    recorder, fields = _Recorder(), _Fields()
    outputs = output.RunOutputs(recorder, tmp_path, 2, fields)
    for t in (1.0, 2.0, 3.0):
        recorder.step(outputs, t)
    saved = outputs.state()
    assert fields.times == [2.0] and saved["steps"] == 3 and saved["segments"] == 0
    assert [t_s for t_s, _ in saved["profiles"]] == [4.0]
    outputs.rebind(None)                      # a remesh: the fields go on in a new part
    recorder.step(outputs, 4.0)
    outputs.close()
    outputs.close()                           # the end's fields once: written at step 4 already
    assert fields.times == [2.0, 4.0] and fields.segments == 1
    assert _csv(tmp_path / "interface.csv")[1:] == [["4", "200", "0", "0", "0"],
                                                    ["8", "400", "0", "0", "0"]]
    # restarted from the state after step 3: its rows and profiles, the count going on
    again, more = _Recorder(recorder.rows[:3]), _Fields(saved)
    outputs = output.RunOutputs(again, tmp_path, 2, more, saved)
    again.problem.ga.t = 3.0
    again.step(outputs, 4.5)
    again.step(outputs, 5.0)
    outputs.close()
    assert more.times == [4.5, 5.0] and more.segments == 1
    assert [row[0] for row in _csv(tmp_path / "timeseries.csv")] == ["t_s", "2", "4", "6", "9",
                                                                      "10"]
    assert [row[0] for row in _csv(tmp_path / "droplet.csv")] == ["t_s", "4", "9", "10"]


def test_without_fields_only_the_series_is_written(tmp_path):
    recorder = _Recorder()
    outputs = output.RunOutputs(recorder, tmp_path, 0)
    recorder.step(outputs, 1.0)
    outputs.close()
    assert outputs.state() == {"steps": 1, "profiles": [], "outlines": []}
    assert _csv(tmp_path / "interface.csv") == [["t_s", "X_um", "x_um", "y_um", "uy_um"]]
