"""Guards on an attempted step (fibrotaxis.time.guards): a phase field out of range and a turned-over
cell are named, with where; a run whose attempts a guard rejects stops with that reason and
the last good state kept (time series, summary and checkpoint), never with a NaN."""

import csv
import json

import numpy as np
import pytest

from fibrotaxis import problem as P, scene
from fibrotaxis.run import checkpoint
from fibrotaxis.time.guards import StateGuard
from fibrotaxis.run.driver import run_scene
from meshtools import COARSE, COARSE_SETS

CHEAP = {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3, "numerics.time_stepping": "fixed",
         "outputs.pictures": False}


@pytest.fixture(scope="module")
def fig3():
    problem = P.build(scene.load("fig3", CHEAP))
    P.set_initial_state(problem)
    return problem, StateGuard(problem)


def test_the_initial_state_passes(fig3):
    problem, guard = fig3
    problem.ga.restore()
    assert guard() is None


def test_a_phase_field_out_of_range_is_named(fig3):
    problem, guard = fig3
    problem.ga.restore()
    _, dofs = problem.fields.collapsed("c")
    problem.ga.y.x.array[dofs[7]] = 1.4
    assert "c from 0 to 1.4" in guard()
    problem.ga.restore()


def test_a_turned_over_cell_is_named_with_where(fig3):
    """u_x = -2 (X - a) in a disc of radius 20 um around a point of the air: det F = -1 there
    (1 elsewhere): a fluid cell, within the disc."""
    problem, guard = fig3
    problem.ga.restore()
    L = problem.dimless.length * 1e6                     # um per model length
    a, b, r = 800.0 / L, 400.0 / L, 20.0 / L
    Vu, dofs = problem.fields.collapsed("u")
    from dolfinx import fem
    u = fem.Function(Vu)
    inside = lambda x: (x[0] - a) ** 2 + (x[1] - b) ** 2 < r**2    # noqa: E731
    u.interpolate(lambda x: np.vstack([-2.0 * (x[0] - a) * inside(x), 0.0 * x[0]]))
    problem.ga.y.x.array[dofs] = u.x.array
    message = guard()
    problem.ga.restore()
    assert message.startswith("a fluid cell turned over")
    assert "mesh_jacobian_stiffening = 1" in message  # the remedy, where it is not in use
    x, y = (float(v) for v in message.split("at (")[1].split(")")[0].split(","))
    assert np.hypot(x - 800.0, y - 400.0) < 20.0 + 2 * problem.scene.mesh_sizes()["h_far"] * 1e6


def test_a_run_stops_where_a_guard_rejects_and_keeps_the_last_good_state(tmp_path, monkeypatch):
    """Every attempt after the third step rejected (a stand-in guard): the run stops at
    dt_min naming the guard's reason, and counts the attempts by it; three rows, a summary with that status and a checkpoint of
    step 3 remain, with finite numbers."""
    def rejecting(self):    # the ramp's steps end at 50, 150, 350 us
        return "a test guard" if self.problem.ga.t > 0.3e-3 / self.problem.dimless.time else None
    monkeypatch.setattr(StateGuard, "__call__", rejecting)
    summary = run_scene(scene.load("fig3", CHEAP), tmp_path, t_end_s=0.02, progress=False)
    assert summary["status"].startswith("stopped at") and "a test guard" in summary["status"]
    # every redone attempt is counted, the failing step's too (its step never accepted)
    assert list(summary["rejections_by_reason"]) == ["a test guard"]
    assert summary["rejections_by_reason"]["a test guard"] > summary["rejected_steps"]
    with open(tmp_path / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == summary["steps"] == 3
    assert all(np.isfinite(float(v)) for row in rows for k, v in row.items()
               if k not in ("alpha_L_deg", "alpha_R_deg", "err_est"))
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == summary["status"]
    assert checkpoint.read(tmp_path).state["recorder"]["steps"] == summary["steps"]


def test_a_full_disk_stops_the_run_naming_its_last_checkpoint(tmp_path, monkeypatch, capsys):
    """The time series' fourth row fails with ENOSPC (a full disk): `fibrotaxis run` exits with
    status 3 naming the file and the last complete checkpoint (step 2), which is readable and
    no summary is written."""
    import errno
    from fibrotaxis import cli
    from fibrotaxis.run import output
    write, rows = output.TimeSeriesWriter.write, []

    def filling(self, row):
        if len(rows) == 3:
            raise OSError(errno.ENOSPC, "No space left on device", self.file.name)
        rows.append(row)
        write(self, row)
    monkeypatch.setattr(output.TimeSeriesWriter, "write", filling)
    out = tmp_path / "run"
    sets = [*COARSE_SETS, "numerics.eps=40e-6", "numerics.dt=5e-3", "numerics.time_stepping=fixed",
            "outputs.pictures=false", "outputs.fields=false"]
    args = ["run", "fig3", *sum((["--set", s] for s in sets), []), "--checkpoint-every", "2",
            "--t-end", "0.02", "--out", str(out)]
    assert cli.main(args) == 3
    err = capsys.readouterr().err
    assert "No space left on device" in err and "timeseries.csv" in err
    assert "checkpoint is of step 2" in err and not (out / "summary.json").exists()
    assert checkpoint.read(out).state["recorder"]["steps"] == 2
