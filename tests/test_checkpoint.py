"""Exact checkpoint and restart (fibrotaxis.run.checkpoint, `fibrotaxis run --restart`): a run
killed by SIGKILL half-way and continued from its last checkpoint ends with the uninterrupted
run's time series and summary, on 1 and on 2 MPI ranks; what a kill leaves is readable, a
half-written checkpoint leaves the previous one usable, and a restart on another number of
ranks is refused with a clear message.

Measured (coarse Fig. 3, eps = 40 um, 2026-12-15): on 1 rank the restarted run is bitwise
the uninterrupted one; on 2 ranks every printed digit of the time series agrees and the summary
to 1e-14 relative (the mass drift, a difference of masses, to 1e-14 of the mass): round-off of
the parallel sums. The tolerances below are 1e-10 relative on every value, the velocity's
relative to x_c / Δt, the scale of what it is computed from, and 1e-12 absolute on the
summary's relative quantities (drifts, budgets); on 2 ranks the apparent angles, a step
function of the state (ANGLES below), to 0.01 deg.
"""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from fibrotaxis.run import checkpoint
from meshtools import COARSE_SETS

#: coarse Fig. 3 (eps = 40 um, 21k dofs), two ways: from the paper's first step with error
#: control for 0.004 s (20 steps: the controller's state matters), and at fixed 5 ms with the
#: band following the droplet and a margin so small that it remeshes after every step (10)
EVERY = 4
BASE = [*sum((["--set", s] for s in COARSE_SETS), []),
        "--set", "numerics.eps=40e-6", "--set", f"outputs.every={EVERY}",
        "--set", "outputs.pictures=false"]
CASES = {
    "adaptive": (BASE + ["--set", "numerics.time_tolerance=1e-2", "--checkpoint-every", "3",
                         "--t-end", "0.004"], 9),
    "remeshing": (BASE + ["--set", "numerics.time_stepping=fixed", "--set", "numerics.dt=5e-3",
                          "--set", "numerics.follow_interface=true",
                          "--set", "numerics.remesh_margin=0.005", "--checkpoint-every", "1",
                          "--t-end", "0.02"], 5),
}
RTOL = 1e-10
#: summary values that are differences of O(1) numbers (drifts, budgets): round-off in absolute
ATOL_RELATIVE_QUANTITIES = 1e-12
#: the apparent angles fit a circle to the contour points above a height threshold
#: (diagnostics.apparent_angles), a step function of the state: a point that round-off moves
#: across it moves the angle by ~0.004 deg (measured once, 2 ranks, dolfinx 0.9)
ANGLES, ANGLE_ATOL_PARALLEL = ("alpha_L_deg", "alpha_R_deg"), 0.01
#: parts of the summary that are not results
NOT_RESULTS = {"wall_s", "versions"}


def _env():
    """The environment of a child run: MPI as root, nothing of this process's own MPI."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_btl_tcp_if_include="lo", OMPI_MCA_rmaps_base_oversubscribe="1")
    return env


def _command(ranks, *args):
    cli = [sys.executable, "-m", "fibrotaxis.cli", *args]
    return (["mpirun", "-n", str(ranks)] + cli) if ranks > 1 else cli


def _run(ranks, *args, check=True):
    result = subprocess.run(_command(ranks, *args), capture_output=True, text=True, env=_env(),
                            timeout=600)
    if check:
        assert result.returncode == 0, result.stderr[-3000:]
    return result


def _run_killed(ranks, settings, out, after_step):
    """The run, killed with SIGKILL (its whole process group) once a checkpoint of at least
    `after_step` is complete; the step of that checkpoint."""
    proc = subprocess.Popen(_command(ranks, "run", "fig3", *settings, "--out", str(out)),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=_env(),
                            start_new_session=True)
    pointer, deadline = out / checkpoint.POINTER, time.monotonic() + 600
    while True:
        try:
            if json.loads(pointer.read_text())["step"] >= after_step:
                break
        except (OSError, ValueError):
            pass
        assert proc.poll() is None, f"the run ended before its kill: {proc.stderr.read()[-2000:]}"
        assert time.monotonic() < deadline
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    return json.loads(pointer.read_text())["step"]


def _field_times(path):
    """How many output times an XDMF file's HDF5 data holds, per field (it must be readable)."""
    with h5py.File(path.with_suffix(".h5"), "r") as f:
        return {name: len(group) for name, group in f["Function"].items()}


def _rows(out):
    with open(out / "timeseries.csv") as f:
        return list(csv.DictReader(f))


def _assert_same_rows(ref, got, ranks):
    assert len(got) == len(ref)
    for a, b in zip(ref, got):
        for key in a:
            if key == "wall_s":
                continue
            x, y = float(a[key]), float(b[key])
            scale = abs(float(a["x_c_um"])) / float(a["dt_s"]) if key == "v_um_per_s" else abs(x)
            atol = ANGLE_ATOL_PARALLEL if key in ANGLES and ranks > 1 else 0.0
            assert (np.isnan(x) and np.isnan(y)) or abs(x - y) <= RTOL * scale + atol, (key, x, y)


def _assert_same_summary(ref, got, path=""):
    if isinstance(ref, dict):
        assert set(got) == set(ref), path
        for key in ref:
            if key not in NOT_RESULTS:
                _assert_same_summary(ref[key], got[key], f"{path}.{key}")
    elif isinstance(ref, list):
        assert len(got) == len(ref), path
        for k, (a, b) in enumerate(zip(ref, got)):
            _assert_same_summary(a, b, f"{path}[{k}]")
    elif isinstance(ref, float):
        assert ref == pytest.approx(got, rel=RTOL, abs=ATOL_RELATIVE_QUANTITIES, nan_ok=True), path
    else:
        assert got == ref, path


# remeshing on 2 ranks (3 min) is slow: the 2-rank restart of the default test is the adaptive one
@pytest.mark.parametrize("case, ranks", [("adaptive", 1), ("adaptive", 2), ("remeshing", 1),
                                         pytest.param("remeshing", 2, marks=pytest.mark.slow)])
def test_a_killed_run_restarts_exactly(tmp_path, case, ranks):
    """Killed half-way (after a complete checkpoint), restarted: the same time-series rows and
    summary as the uninterrupted run, fields written on in a new file, run.json recording the
    restart."""
    settings, kill_after = CASES[case]
    _run(ranks, "run", "fig3", *settings, "--out", str(tmp_path / "ref"))
    ref = json.loads((tmp_path / "ref" / "summary.json").read_text())
    killed = tmp_path / "killed"
    step = _run_killed(ranks, settings, killed, kill_after)
    # what the kill left is readable: the rows up to the checkpoint at least, no summary yet
    assert len(_rows(killed)) >= step and not (killed / "summary.json").exists()
    if case == "adaptive":
        # and its fields, every output time up to the checkpoint at least (the kill comes
        # within 0.05 s of the checkpoint, steps before the next output time)
        times = _field_times(killed / "fields.xdmf")
        assert times and min(times.values()) >= step // EVERY, times
    _run(ranks, "run", "--restart", str(killed))
    _assert_same_rows(_rows(tmp_path / "ref"), _rows(killed), ranks)
    _assert_same_summary(ref, json.loads((killed / "summary.json").read_text()))
    run_json = json.loads((killed / "run.json").read_text())
    assert [r["step"] for r in run_json["restarts"]] == [step]
    segments = len(ref["remeshes"]) + 1          # fields.xdmf, one file per remesh, the restart's
    assert (killed / f"fields-{segments}.xdmf").exists()
    if case == "remeshing":
        assert len(ref["remeshes"]) == ref["steps"]
    if ranks == 2:
        other = _run(1, "run", "--restart", str(killed), check=False)
        assert other.returncode == 2 and "mpirun -n 2" in other.stderr


def test_a_finished_run_goes_on_to_a_later_end(tmp_path):
    """The checkpoint written at the end of a run: `--restart DIR --t-end T` continues it."""
    out = tmp_path / "run"
    _run(1, "run", "fig3", *BASE, "--t-end", "0.0005", "--out", str(out))
    first = json.loads((out / "summary.json").read_text())
    _run(1, "run", "--restart", str(out), "--t-end", "0.001")
    more = json.loads((out / "summary.json").read_text())
    assert more["t_end_s"] == pytest.approx(1e-3, rel=1e-12) and more["steps"] > first["steps"]
    assert len(_rows(out)) == more["steps"]


def test_restart_refuses_a_changed_setup(tmp_path):
    bad = _run(1, "run", "--restart", str(tmp_path), "--set", "solid.E=1e4", check=False)
    assert bad.returncode == 2 and "--set" in bad.stderr
    missing = _run(1, "run", "--restart", str(tmp_path), check=False)
    assert missing.returncode == 2 and "no checkpoint" in missing.stderr


def test_a_half_written_checkpoint_leaves_the_last_complete_one(tmp_path):
    """A kill while writing step 7's checkpoint (its folder there, half full, the pointer not yet
    moved): step 5's is read; the next complete write removes the leftovers."""
    comm = MPI.COMM_SELF
    with pytest.raises(checkpoint.CheckpointError, match="no checkpoint"):
        checkpoint.read(tmp_path, comm)
    checkpoint.write(tmp_path, 5, {"t": 0.5}, {"y": np.arange(4.0)}, comm)
    half = tmp_path / "checkpoint-7"
    half.mkdir()
    (half / "rank-0.npz.tmp").write_bytes(b"\0" * 10)
    got = checkpoint.read(tmp_path, comm)
    assert got.state["t"] == 0.5 and np.array_equal(got.arrays["y"], np.arange(4.0))
    checkpoint.write(tmp_path, 8, {"t": 0.8}, {"y": np.ones(3)}, comm)
    assert sorted(p.name for p in tmp_path.glob("checkpoint-*")) == ["checkpoint-8"]
    assert checkpoint.read(tmp_path, comm).state["t"] == 0.8
    shutil.rmtree(tmp_path / "checkpoint-8")
    with pytest.raises(checkpoint.CheckpointError, match="unreadable"):
        checkpoint.read(tmp_path, comm)


def test_a_run_stopped_by_its_wall_limit_goes_on_exactly(tmp_path):
    """`--max-wall`: the run stops after the first step past the limit (here the first step),
    exit status 1, its summary saying so and its checkpoint written; `--restart` ends with the
    uninterrupted run's rows."""
    settings = BASE + ["--set", "numerics.time_tolerance=1e-2", "--t-end", "0.0005"]
    _run(1, "run", "fig3", *settings, "--out", str(tmp_path / "ref"))
    out = tmp_path / "limited"
    stopped = _run(1, "run", "fig3", *settings, "--max-wall", "1e-9", "--out", str(out),
                   check=False)
    assert stopped.returncode == 1, stopped.stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert "wall limit" in summary["status"] and summary["steps"] == 1
    assert json.loads((out / checkpoint.POINTER).read_text())["step"] == 1
    _run(1, "run", "--restart", str(out))
    _assert_same_rows(_rows(tmp_path / "ref"), _rows(out), 1)
    bad = _run(1, "run", "fig3", "--max-wall", "0", check=False)
    assert bad.returncode == 2 and "--max-wall" in bad.stderr
