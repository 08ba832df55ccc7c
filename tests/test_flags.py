"""Every command-line flag is checked before any compute (fibrotaxis.flags), and a folder that
holds a run is never written over unless asked (fibrotaxis.run.folder): each malformed invocation
is one line on stderr, exit status 2, no traceback, no folder written."""

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fibrotaxis.flags import number, positive, positive_int
from fibrotaxis.run.folder import held_run, move_aside

ROOT = Path(__file__).resolve().parents[1]
HELD = Path(__file__).parent / "data" / "runs" / "side_wall"     # a finished run's files


def invoke(*argv):
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
    command = [sys.executable, *argv] if argv[0].endswith(".py") else \
        [sys.executable, "-m", "fibrotaxis.cli", *argv]
    return subprocess.run(command, capture_output=True, text=True, env=env, timeout=300, cwd=ROOT)


@pytest.fixture
def held(tmp_path) -> Path:
    folder = tmp_path / "held"
    shutil.copytree(HELD, folder)
    return folder


FIG = "scripts/fig6b.py"
#: (arguments, a fragment of the one-line message); OUT is replaced by a fresh folder
MALFORMED = [
    (("run", "fig3", "--t-end", "-1"), "--t-end: -1 is outside the allowed range: a finite number > 0"),
    (("run", "fig3", "--t-end", "inf"), "--t-end: inf is outside the allowed range"),
    (("run", "fig3", "--t-end", "nan"), "--t-end: nan is outside the allowed range"),
    (("run", "fig3", "--t-end", "0"), "--t-end: 0 is outside the allowed range"),
    (("run", "fig3", "--t-end", "soon"), "--t-end: 'soon' is not a finite number > 0"),
    (("run", "fig3", "--checkpoint-every", "0"), "an integer >= 1 (accepted steps)"),
    (("run", "fig3", "--checkpoint-every", "2.5"), "'2.5' is not an integer >= 1"),
    (("run", "fig3", "--max-wall=-inf"), "--max-wall: -inf is outside the allowed range"),
    (("run", "fig3", "--resolution", "ultra"), "invalid choice: 'ultra'"),
    (("run", "fig3", "--set", "numerics.eps=nan"), "'numerics.eps' = nan is outside the allowed range"),
    (("run", "nosuchscene"), "nosuchscene"),
    (("run",), "give a scene, or --restart DIR"),
    (("run", "--restart", "HELD", "--overwrite"), "--overwrite cannot be given with it"),
    (("run", "fig3", "--out", "HELD"), "holds a run (scene rigid_droplet, completed, t = 0.1 s"),
    (("mesh", "fig3", "--out", "HELD"), "--overwrite replaces it"),
    (("mesh", "fig3"), "the following arguments are required: --out"),
    (("params", "fig3", "--set", "fibers.k1=-1"), "'fibers.k1' = -1 is outside the allowed range"),
    (("params", "fig3", "--set", "solid.E=inf"), "'solid.E' = inf is outside the allowed range: "
     "must be a finite number > 0"),
    (("params", "fig3", "--set", "droplet.x0=-inf"), "'droplet.x0' = -inf is outside the allowed"),
    (("params", "fig3", "--set", "geometry.box=[1e-3, inf]"), "a list of finite numbers"),
    (("plot", "OUT"), "OUT"),
    ((FIG, "--jobs", "0"), "--jobs: 0 is outside the allowed range: an integer >= 1 (cores)"),
    ((FIG, "--ranks", "-2"), "--ranks: -2 is outside the allowed range"),
    ((FIG, "--eps", "nan"), "--eps: nan is outside the allowed range"),
    ((FIG, "--t-end", "inf"), "--t-end: inf is outside the allowed range"),
    ((FIG, "--resolution", "ultra"), "invalid choice: 'ultra'"),
    ((FIG, "--grid", "fibers.k1"), "--grid 'fibers.k1': expected KEY=V1,V2,..."),
    ((FIG, "--grid", "fibers.k1=1e3,,6e3"), "expected KEY=V1,V2,..."),
    ((FIG, "--grid", "fibers.kk=1,2"), "unknown key 'fibers.kk'"),
    ((FIG, "--grid", "fibers.k1=-1,2"), "'fibers.k1' = -1 is outside the allowed range"),
]


@pytest.mark.parametrize("argv, message", MALFORMED, ids=[" ".join(a) for a, _ in MALFORMED])
def test_a_malformed_invocation_stops_before_compute(argv, message, tmp_path, held):
    out = tmp_path / "out"
    names = {"OUT": str(out), "HELD": str(held)}
    argv = [names.get(a, a) for a in argv]
    if argv[0] == FIG or argv[0] == "run" and not {"--out", "--restart"} & set(argv):
        argv += ["--out", str(out)]
    before = sorted(p.name for p in held.iterdir())
    result = invoke(*argv)
    message = message.replace("OUT", str(out)).replace("HELD", str(held))
    assert result.returncode == 2, result.stdout + result.stderr
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "Traceback" not in result.stdout + result.stderr and "Warning" not in result.stderr
    assert not out.exists(), "a refused invocation wrote a folder"
    assert sorted(p.name for p in held.iterdir()) == before, "the held run was touched"


def test_overwrite_moves_the_held_run_aside_whole(held):
    result = invoke("mesh", "capillary_tube", "--resolution", "coarse", "--out", str(held),
                    "--overwrite", "--set", "outputs.pictures=false")
    assert result.returncode == 0, result.stderr
    aside = held.with_name("held.previous")
    assert f"moved to {aside}" in result.stdout
    assert json.loads((aside / "summary.json").read_text()) == \
        json.loads((HELD / "summary.json").read_text())
    assert (held / "mesh.xdmf").is_file() and not (held / "summary.json").exists()


def test_a_folder_holds_a_run_by_any_of_its_files(tmp_path, held):
    assert held_run(tmp_path / "nothing") is None and held_run(tmp_path) is None
    (tmp_path / "notes.txt").write_text("not a run")
    assert held_run(tmp_path) is None
    killed = tmp_path / "killed"
    (killed / "checkpoint-12").mkdir(parents=True)
    assert held_run(killed) == "scene unknown, no summary: killed, or still running"
    assert held_run(held) == "scene rigid_droplet, completed, t = 0.1 s reached"
    aside = move_aside(held)
    assert aside.name == "held.previous" and not held.exists()
    assert held_run(aside) == "scene rigid_droplet, completed, t = 0.1 s reached"


@pytest.mark.parametrize("text, parse, value", [
    ("2.5", positive(), 2.5), ("1e-300", positive(), 1e-300), ("1", positive_int(), 1),
    ("0.5", number(float, 0.0, 1.0, closed=True), 0.5), ("1", number(float, 0.0, 1.0, closed=True), 1.0)])
def test_a_flag_in_range_is_its_number(text, parse, value):
    assert parse(text) == value and type(parse(text)) is type(value)


@pytest.mark.parametrize("text, parse", [
    ("0", positive()), ("-1e-300", positive()), ("nan", positive()), ("inf", positive()),
    ("-inf", number(float)), ("0", positive_int()), ("1.0", positive_int()),
    ("1", number(float, 0.0, 1.0)), ("1.0000001", number(float, 0.0, 1.0, closed=True))])
def test_a_flag_out_of_range_is_refused(text, parse):
    with pytest.raises(argparse.ArgumentTypeError):
        parse(text)
