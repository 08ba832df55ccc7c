"""The recorders (fibrotaxis.run.record) on their own: the mean velocity, the rows' common
columns and counters, their state for a checkpoint, the time-error block per step policy, the
channel's summary, and a droplet's measures on a state whose answers are known (the initial
cap). Through whole runs: test_coupled, test_turek_hron, test_checkpoint."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from mpi4py import MPI

from fibrotaxis import problem as P, scene
from fibrotaxis.analysis import observables as O
from fibrotaxis.run import record
from fibrotaxis.time.stepping import Adaptive, FixedSteps, Step
from meshtools import COARSE

#: an accepted step's Newton result and step, as `march` hands them
RESULT, STEP = SimpleNamespace(iterations=3), Step(0.5, 0.2, 1, rejected_iterations=4)


def _problem_face(kind="layer", steady=False):
    """What the common recorder asks of a problem: its units, scene kind, steadiness."""
    return SimpleNamespace(dimless=SimpleNamespace(time=2.0, length=1e-4), steady=steady,
                           scene={"geometry": {"kind": kind}})


def test_the_mean_velocity_is_the_last_half_displacement_wherever_the_steps_fall():
    t = np.array([0.0, 0.3, 1.1, 1.7, 2.0, 3.4, 4.0])
    assert record.mean_velocity(t, 3 * t + 1) == pytest.approx(3.0, rel=1e-14)
    assert record.mean_velocity([0, 1, 2], [0, 1, 4]) == pytest.approx(3.0)   # (4 - 1) / 1
    # x linear between the steps: x(2) = 5, not 4
    assert record.mean_velocity([0, 1, 3, 4], [0, 1, 9, 16]) == pytest.approx(5.5)


def test_a_row_adds_the_step_and_the_state_goes_on_where_it_was():
    r = record.ChannelRecorder(_problem_face("turek_hron"))
    row = r._append({"t_s": 1.0}, RESULT, STEP)
    assert row == {"t_s": 1.0, "dt_s": 1.0, "newton_its": 3, "wall_s": row["wall_s"],
                   "err_est": 0.2, "rejected": 1, "newton_its_rejected": 4}
    assert (r.steps, r.newton_iterations, r.rejected, r.newton_iterations_rejected) == (1, 3, 1, 4)
    state = r.state()
    assert not {"problem", "d", "t0_wall"} & set(state) and state["wall_elapsed"] > 0
    r.rows[0]["t_s"] = 99.0                    # a copy: the checkpoint keeps what was
    again = record.ChannelRecorder(_problem_face("turek_hron"))
    again.set_state(state)
    assert again.rows == [dict(row, t_s=1.0)] and again.time_errors == [0.2]
    assert again.wall() >= state["wall_elapsed"] and again.steps == 1


def test_attempts_redone_are_counted_by_the_kind_of_their_reason():
    r = record.ChannelRecorder(_problem_face("turek_hron"))
    for why in ("error estimate 1.3 x tol", "error estimate 2.5e-01 x tol", "DIVERGED_MAX_IT",
                "a fluid cell turned over: det F = -0.02 <= 0.001 at (802.1, 400.3) um"):
        r.redone(why)
    assert r.rejections_by_reason == {
        "error estimate # x tol": 2, "DIVERGED_MAX_IT": 1,
        "a fluid cell turned over: det F = # <= # at (#, #) um": 1}
    again = record.ChannelRecorder(_problem_face("turek_hron"))
    again.set_state(r.state())       # a restart goes on counting
    assert again.rejections_by_reason == r.rejections_by_reason


def test_the_time_error_block_says_how_the_steps_were_chosen():
    r = record.ChannelRecorder(_problem_face())
    r.time_errors = [0.5, math.nan, 0.25]
    assert r.error(None) == {"time_stepping": "steady", "time_tolerance": None,
                             "time_error_estimate": None}
    assert r.error(FixedSteps(1.0))["time_stepping"] == "fixed"
    adaptive = r.error(Adaptive(1.0, tol=1e-2))
    assert adaptive["time_stepping"] == "adaptive" and adaptive["time_tolerance"] == 1e-2
    assert adaptive["time_error_estimate"] == pytest.approx(0.75e-2, rel=1e-15)


def test_the_channel_summary_is_its_last_row_and_the_last_half_s_ranges():
    r = record.ChannelRecorder(_problem_face("turek_hron"))
    assert r.summary() == {}
    r.rows = [{"t_s": t, "ux_A_m": math.nan, "uy_A_m": math.nan, "drag_N_per_m": 10 + t,
               "lift_N_per_m": math.sin(t)} for t in (0.0, 1.0, 2.0, 3.0, 4.0)]
    out = r.summary()
    assert out["ux_A_m"] is None and out["drag_N_per_m"] == 14.0 and "reaction" in out["force_method"]
    assert out["drag_N_per_m_range_last_half"] == [12.0, 14.0]
    assert out["lift_N_per_m_range_last_half"] == [math.sin(4.0), math.sin(2.0)]
    r.problem.steady = True
    assert not any(key.endswith("_last_half") for key in r.summary())


@pytest.fixture(scope="module")
def cap():
    """Coarse Fig. 3 at eps = 80 um in its initial state: the cap at 105°, x0 = 300 um, on
    the flat solid."""
    problem = P.build(scene.load("fig3", {**COARSE, "numerics.eps": 80e-6}), MPI.COMM_SELF)
    P.set_initial_state(problem)
    return problem


def test_a_droplet_s_first_row_measures_the_initial_cap(cap):
    r = record.recorder_for(cap)
    assert isinstance(r, record.DropletRecorder)
    row = r(RESULT, STEP)
    assert list(row) == record.DROPLET_COLUMNS
    assert row["x_c_um"] == pytest.approx(300.0, abs=0.1) and row["v_um_per_s"] == 0.0
    assert row["x_c_um"] == O.centroid(cap)[0] * 160.0
    assert row["liquid_volume_rel"] == 1.0 and row["uy_L_um"] == row["uy_R_um"] == 0.0
    assert row["alpha_L_deg"] == pytest.approx(105.0, abs=1.0) == row["alpha_R_deg"]
    assert row["energy"] == r.energy0 and row["dt_s"] == 0.5 * r.d.time
    surface = r.surface()
    assert np.array_equal(surface[:, 0], surface[:, 1])             # at rest: x = X, y flat
    assert surface[:, 2] == pytest.approx(np.full(len(surface), cap.meshdata.spec.solid_thickness),
                                          rel=1e-12)
    side, gap = r.wall_gap()
    assert side == "left" and gap == pytest.approx(r.contact_x[0] / r.d.Cn)
    summary = r.summary()
    assert summary["travel_um"] == 0.0 and summary["mass_drift_rel"] == 0.0
    assert math.isnan(summary["velocity_um_per_s"])                   # one row: no velocity


def test_a_droplet_recorder_books_a_remesh_s_energy_apart_and_restarts(cap):
    r = record.recorder_for(cap)
    r(RESULT, STEP)
    r.rebind(cap, r.energy_prev - 2.0)       # as if the interpolation had added 2
    assert r.energy_remeshed == pytest.approx(2.0) and r.energy_prev == r.energy0
    state = r.state()
    older = {k: v for k, v in state.items() if k != "volume0"}        # before the volume column
    again = record.recorder_for(cap)
    again.set_state(older)
    assert again.steps == 1 and again.energy_remeshed == r.energy_remeshed
    t = cap.ga.t
    cap.ga.t = t + 1.0                       # the next step's row
    try:
        assert math.isnan(again(RESULT, STEP)["liquid_volume_rel"])
    finally:
        cap.ga.t = t
