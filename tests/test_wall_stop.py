"""A run ends, completed, when the droplet reaches the end of its layer (`droplet.stop_at_wall`):
there the side wall draws the contact line in and the steps collapse (docs/studies/figure-runs.md#fig-3),
so the figure scenes stop where the paper's
droplet "reaches the right end".

The case: a cap started at 105° on a rigid wall that wets at 60° spreads, its left contact line
3.64 ε from the left wall at the start (x0 = 300 µm, R = 160 µm, ε = 40 µm); it reaches 3 ε
after 13 steps, 4.7 ms (measured 2026-12-23, 10 s).
"""

import re

import pytest

from fibrotaxis import scene
from fibrotaxis.run.driver import resume, run_scene
from fibrotaxis.scene import SceneError
from meshtools import load

STOP = 3.0
T_END = 0.05
SPREADING = {"numerics.eps": 40e-6, "wetting.theta_deg": 60.0, "droplet.theta0_deg": 105.0,
             "droplet.stop_at_wall": STOP, "outputs.pictures": False, "outputs.fields": False}


def _spreading(**more):
    data = scene.apply_overrides(load("rigid").as_toml_dict(), {**SPREADING, **more})
    return scene.Scene(scene.validate(data), "spreading")


def test_a_droplet_at_the_side_wall_ends_its_run_completed(tmp_path):
    """The run stops after the first step that brings a contact line within STOP ε of a wall,
    completed, saying which line and how near; its checkpoint is of that step, and a restart
    to a later end stays there."""
    summary = run_scene(_spreading(), tmp_path, T_END, progress=False)
    assert summary["status"] == "completed" and summary["t_end_s"] < T_END / 2
    found = re.match(r"the left contact line is ([0-9.]+) eps from its side wall",
                     summary["ended"])
    assert found, summary["ended"]
    # the spreading moves the line by less than 0.1 eps per step near there (13 steps from
    # 3.64 eps to 3): the first step past the stop, not a later one
    assert STOP - 0.1 < float(found.group(1)) <= STOP
    again = resume(tmp_path, 2 * T_END, progress=False)
    assert again["steps"] == summary["steps"] and again["ended"] == summary["ended"]
    assert again["t_end_s"] == summary["t_end_s"]


def test_without_the_stop_the_same_droplet_runs_to_its_end(tmp_path):
    summary = run_scene(_spreading(**{"droplet.stop_at_wall": 0.0}), tmp_path, 0.008,
                        progress=False)
    assert summary["status"] == "completed" and summary["ended"] is None
    assert summary["t_end_s"] == pytest.approx(0.008, rel=1e-12)


def test_a_cap_that_starts_at_the_stop_is_refused_before_compute():
    with pytest.raises(SceneError, match=r"'droplet.stop_at_wall' = 3.*3.64 eps from a side "
                                         r"wall.*'droplet.x0'"):
        _spreading(**{"droplet.stop_at_wall": 3.7})
