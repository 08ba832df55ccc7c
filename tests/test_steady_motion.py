"""The steady-motion stop (fibrotaxis.run.steady_motion, `droplet.steady_*`): the verdict on
series whose answers are known, wherever the steps fall; and a droplet at rest ending its run,
completed, with the verdict in summary.json and a restart staying there."""

import numpy as np
import pytest

from fibrotaxis import scene
from fibrotaxis.run.driver import resume, run_scene
from fibrotaxis.run.steady_motion import SteadyMotion
from fibrotaxis.scene import SceneError
from meshtools import load

RULE = SteadyMotion(window=0.02, windows=3, rtol=0.03, rest=1e-6, after=0.01)
#: uneven steps, as the controller places them
T = np.cumsum(np.r_[0.0, np.random.default_rng(1).uniform(1e-3, 6e-3, 40)])


def test_a_uniform_motion_is_steady_with_a_zero_error_bar_wherever_the_steps_fall():
    verdict = RULE.assess(T, 300.0 * T + 5.0)
    assert verdict["state"] == "steady" and RULE.done(verdict)
    assert verdict["velocity_um_per_s"] == pytest.approx(300.0, rel=1e-12)
    assert verdict["error_um_per_s"] == pytest.approx(0.0, abs=1e-9)


def test_a_swing_beyond_the_tolerance_is_unsteady_and_its_spread_is_the_error_bar():
    """x = 300 t + a sin(2π t / τ): the windows' velocities differ by about 2πa/τ (a = 0.3 µm,
    τ = 0.05 s: ±38 µm/s, 13 %), more than 3 %."""
    x = 300.0 * T + 0.3 * np.sin(2 * np.pi * T / 0.05)
    verdict = RULE.assess(T, x)
    assert verdict["state"] == "unsteady" and not RULE.done(verdict)
    v = verdict["windows_um_per_s"]
    assert verdict["error_um_per_s"] == pytest.approx((max(v) - min(v)) / 2)
    assert 5.0 < verdict["error_um_per_s"] < 40.0
    # a swing within the tolerance is steady: 0.01 µm gives at most 1.3 µm/s
    assert RULE.assess(T, 300.0 * T + 0.01 * np.sin(2 * np.pi * T / 0.05))["state"] == "steady"


def test_a_droplet_below_the_floor_is_at_rest_and_a_short_series_is_not_judged():
    assert RULE.assess(T, 0.2 - 0.3 * T)["state"] == "at rest"     # -0.3 um/s
    short = T[T < 0.065]              # 3 windows of 0.02 s after 0.01 s need t >= 0.07 s
    assert RULE.assess(short, 300.0 * short)["state"] == "too short"
    assert RULE.assess([], [])["state"] == "too short"
    # steps longer than the windows: one straight line per step would look steady
    coarse = np.arange(0.0, 0.2, 0.015)
    assert RULE.assess(coarse, 300.0 * coarse)["state"] == "too few steps"


RESTING = {"numerics.eps": 40e-6, "droplet.steady_window": 1e-3, "numerics.dt_max": 4e-4,
           "geometry.symmetric_mesh": True, "droplet.path": [], "outputs.pictures": False,
           "outputs.fields": False}


def test_a_droplet_at_rest_ends_its_run_completed_with_the_verdict(tmp_path):
    """A cap at its equilibrium angle in the middle of a rigid wall, on a mirrored mesh, ends
    after three windows of 1 ms; the restart to a later end stays there."""
    data = load("rigid").as_toml_dict()
    data = scene.apply_overrides(data, {**RESTING, "droplet.x0": data["geometry"]["box"][0] / 2})
    s = scene.Scene(scene.validate(data), "resting")
    summary = run_scene(s, tmp_path, 0.05, progress=False)
    assert summary["status"] == "completed" and summary["ended"].startswith("the droplet is at rest")
    verdict = summary["steady_motion"]
    assert verdict["state"] == "at rest" and 3e-3 <= summary["t_end_s"] < 5e-3
    assert all(abs(v) < 1.0 for v in verdict["windows_um_per_s"])
    again = resume(tmp_path, 0.1, progress=False)
    assert again["steps"] == summary["steps"] and again["ended"] == summary["ended"]


def test_the_figure_scenes_run_to_t_end_unless_asked():
    assert SteadyMotion.from_scene(load("rigid")) is None
    assert SteadyMotion.from_scene(scene.load("fig6b")) is None


@pytest.mark.parametrize("key, value", [("droplet.steady_window", -1.0),
                                        ("droplet.steady_windows", 1),
                                        ("droplet.steady_rtol", 0.0)])
def test_a_rule_out_of_range_is_refused_naming_the_key(key, value):
    with pytest.raises(SceneError, match=key.replace(".", r"\.")):
        scene.load("fig6b", {key: value})
