"""Sweeps (fibrotaxis.studies.sweep, scripts/workflow/Snakefile): the plan of a scene's grid, one
folder per point, wrong input refused before any run, the commands a point runs (fresh, or
resumed from its checkpoint), the gathering, and Snakemake's view of it (dry runs, locally and
with the SLURM profile). A real 2-point sweep runs in tests/test_scripts.py (fig6a --quick)."""

import fcntl
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import tomli_w

from fibrotaxis import scene as sc
from fibrotaxis.scene import SceneError
from fibrotaxis.studies.sweep import (SNAKEFILE, SWEEP_LOCK, Plan, SweepBusy, gather, holds_scene,
                              point_name, run_point, snakemake)
from meshtools import COARSE_SETS

WORKFLOW = SNAKEFILE.parent
QUICK = [*COARSE_SETS, "numerics.eps=40e-6", "numerics.time_stepping=fixed", "numerics.dt=5e-3",
         "outputs.every=1", "outputs.pictures=false", "outputs.checkpoint_every=1"]


def test_point_names():
    assert point_name({}) == "base"
    assert point_name({"wetting.theta_deg": 120.0, "fibers.beta_deg": 60.0}) == "theta_deg-120_beta_deg-60"
    assert point_name({"solid.E": 3.76e3}) == "E-3760"
    assert point_name({"solid.material": "neo_hookean"}) == "material-neo_hookean"
    # a list (a scene's physics) is a safe path and shell word: no brackets, quotes or spaces
    assert point_name({"scene.physics": ["solid", "surface_stress"], "fibers.direction": [1.0, 0.0]}) \
        == "physics-solid+surface_stress_direction-1+0"


def test_the_plan_of_fig6a_is_its_77_point_grid(tmp_path):
    plan = Plan("fig6a", tmp_path)
    assert len(plan.points) == 77 == len(set(plan.points))
    scene = plan.scenes["theta_deg-45_beta_deg-162"]
    assert scene["wetting"]["theta_deg"] == 45.0 and scene["fibers"]["beta_deg"] == 162.0
    assert Plan("fig3", tmp_path).points == {"base": {}}          # no grid: the scene alone
    two = Plan("fig6a", tmp_path, grid={"fibers.beta_deg": [60.0, 120.0]})
    assert list(two.points) == ["beta_deg-60", "beta_deg-120"]
    # what a run writes and how often it checkpoints do not make it another run; its physics does
    quiet = Plan("fig6a", tmp_path, set=["outputs.every=100", "outputs.checkpoint_every=5"],
                 grid={"fibers.beta_deg": [60.0, 120.0]})
    assert quiet.scene_text("beta_deg-60") == two.scene_text("beta_deg-60")
    assert two.scene_text("beta_deg-60") != two.scene_text("beta_deg-120")


def test_a_folder_holds_its_scene_whatever_it_writes(tmp_path):
    """What a reused or resumed run folder is checked against: the scene, [outputs] aside."""
    ran = sc.load("fig3", {"numerics.eps": 40e-6})
    (tmp_path / "scene.toml").write_text(tomli_w.dumps(ran.as_toml_dict()))
    assert holds_scene(tmp_path, sc.load("fig3", {"numerics.eps": 40e-6, "outputs.every": 7}))
    assert not holds_scene(tmp_path, sc.load("fig3", {"numerics.eps": 30e-6}))
    assert not holds_scene(tmp_path, sc.load("fig3", {"numerics.eps": 40e-6}, remove=["fibers"]))
    assert not holds_scene(tmp_path / "nothing", ran)
    # a key the scene gained since, at its default, does not make the folder another run
    old = ran.as_toml_dict()
    del old["numerics"]["mesh_jacobian_stiffening"]
    (tmp_path / "scene.toml").write_text(tomli_w.dumps(old))
    assert holds_scene(tmp_path, sc.load("fig3", {"numerics.eps": 40e-6}))


@pytest.mark.parametrize("kwargs, message", [
    ({"set": ["numerics.epss=1e-5"]}, "numerics.eps"),
    ({"set": ["fluid.eta1=-1"]}, "fluid.eta1"),
    ({"grid": {"wetting.theta_deg": [200.0]}}, "theta_deg"),
    ({"grid": {"wetting.thetaa": [90.0]}}, "wetting.theta"),
])
def test_wrong_input_is_refused_before_any_run(tmp_path, kwargs, message):
    with pytest.raises(SceneError, match=message.replace(".", r"\.")):
        Plan("fig6a", tmp_path / "x", **kwargs)
    assert not (tmp_path / "x").exists()
    with pytest.raises(SceneError, match="unknown key"):
        Plan.from_config({"scene": "fig6a", "out": str(tmp_path), "ranks_": 2})
    for bad in ({"ranks": 0}, {"t_end": -1.0}, {"max_wall_s": 0.0}):
        with pytest.raises(SceneError, match=list(bad)[0]):
            Plan("fig6a", tmp_path, **bad)


def test_commands_fresh_resumed_and_on_several_ranks(tmp_path):
    plan = Plan("fig6b", tmp_path, set=["numerics.eps=40e-6"], t_end=0.1, ranks=2,
                launcher="srun -n {n}")
    fresh = plan.command("k1-1000", restart=False)
    assert fresh[:3] == ["srun", "-n", "2"] and fresh[-2:] == ["--t-end", "0.1"]
    assert ["--set", "numerics.eps=40e-6"] == fresh[fresh.index("--set"):][:2]
    assert "fibers.k1=1000.0" in fresh and str(plan.folder("k1-1000")) in fresh
    resumed = plan.command("k1-1000", restart=True)
    assert resumed[resumed.index("run"):] == ["run", "--restart", str(plan.folder("k1-1000")),
                                              "--t-end", "0.1"]
    limited = Plan.from_config(dict(plan.config(), max_wall_s=60.0))
    assert limited.command("k1-1000", restart=True)[-4:] == ["--t-end", "0.1", "--max-wall", "60.0"]
    # without the plan's end time, the scene's: a restart would go to its checkpoint's
    default = Plan("fig6b", tmp_path, set=["numerics.t_end=0.25"])
    assert default.command("k1-1000", restart=True)[-2:] == ["--t-end", "0.25"]
    assert "--t-end" not in Plan("turek_hron_cfd1", tmp_path).command("base", restart=True)


def test_a_sweep_with_a_block_added_runs_it_in_every_point(tmp_path):
    """`--with surface_stress` of the figure scripts: each point's scene has the block, and its
    command adds it as `fibrotaxis run --with` does; a block the scene lacks is refused."""
    plan = Plan("fig6b", tmp_path, set=["surface_stress.gamma_sv=0.023"], add=["surface_stress"])
    assert all(s.uses("surface_stress") for s in plan.scenes.values())
    fresh = plan.command("k1-1000", restart=False)
    assert fresh[fresh.index("--with"):][:2] == ["--with", "surface_stress"]
    again = Plan.from_config(plan.config())
    assert again.scene_text("k1-1000") == plan.scene_text("k1-1000")
    without = Plan("fig3", tmp_path, remove=["fibers"], grid={"wetting.theta_deg": [120.0]})
    assert not without.scenes["theta_deg-120"].uses("fibers")
    with pytest.raises(SceneError, match="--without surface_stress"):
        Plan("fig6b", tmp_path, remove=["surface_stress"])
    # the block's required key may be the grid's: each point is checked with its own value
    swept = Plan("fig6b", tmp_path, add=["surface_stress"],
                 grid={"surface_stress.gamma_sv": [0.02, 0.08]})
    assert [s["surface_stress"]["gamma_sv"] for s in swept.scenes.values()] == [0.02, 0.08]
    with pytest.raises(SceneError, match=r"sweep point .*surface_stress\.gamma_sv"):
        Plan("fig6b", tmp_path, add=["surface_stress"], grid={"fibers.k1": [1e3]})


def test_a_figure_of_another_model_has_its_own_default_folder():
    from fibrotaxis.studies import reproduce as R
    parse = R.parser("fig6b", "").parse_args
    assert R.output_folder(parse([])) == Path("results/fig6b")
    assert R.output_folder(parse(["--with", "surface_stress", "--without", "fibers"])) \
        == Path("results/fig6b+surface_stress-fibers")
    assert R.output_folder(parse(["--with", "surface_stress", "--out", "x"])) == Path("x")


def _stub_run(folder: Path, status: str, velocity: float, steady: dict | None = None):
    folder.mkdir(parents=True)
    (folder / "scene.toml").write_text('[scene]\nname = "fig6b"\nphysics = []\n')
    (folder / "timeseries.csv").write_text("t_s,uy_L_um,uy_R_um,alpha_L_deg,alpha_R_deg\n"
                                           "0.1,1,2,3,4\n0.2,5,6,7,8\n")
    summary = {"status": status, "velocity_um_per_s": velocity, "travel_um": 1.0, "steps": 2,
               "rejected_steps": 0, "newton_iterations": 8, "wall_s": 1.0, "dofs": 10,
               "t_end_s": 0.2, "dimensionless": {"zeta": 0.05}, "steady_motion": steady}
    (folder / "summary.json").write_text(json.dumps(summary))


def test_gather_one_row_per_point(tmp_path):
    plan = Plan("fig6b", tmp_path, grid={"fibers.k1": [1e3, 6e3, 50e3]})
    _stub_run(plan.folder("k1-1000"), "completed", 100.0,
              {"state": "steady", "velocity_um_per_s": 99.0, "error_um_per_s": 2.0})
    _stub_run(plan.folder("k1-6000"), "stopped at t = 0.1: Newton", 50.0)
    rows = gather(plan)
    assert (rows[0]["steady_state"], rows[0]["v_steady_um_per_s"],
            rows[0]["v_steady_error_um_per_s"]) == ("steady", 99.0, 2.0)
    assert rows[1]["steady_state"] == "" and math.isnan(rows[1]["v_steady_um_per_s"])
    assert [r["point"] for r in rows] == ["k1-1000", "k1-6000", "k1-50000"]
    assert rows[0]["fibers.k1"] == 1e3 and rows[0]["velocity_um_per_s"] == 100.0
    assert rows[0]["uy_L_um"] == 5 and rows[0]["alpha_R_deg"] == 8 and rows[0]["zeta"] == 0.05
    assert rows[1]["status"].startswith("stopped") and rows[2]["status"] == "not run"
    assert (tmp_path / "sweep.csv").read_text().count("\n") == 4


def _snakemake(*args, cwd):
    return subprocess.run([sys.executable, "-m", "snakemake", "--snakefile", str(SNAKEFILE), *args],
                          capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.parametrize("profile", [None, "local", "slurm"])
def test_snakemake_plans_every_point(tmp_path, profile):
    extra = ["--profile", str(WORKFLOW / "profiles" / profile)] if profile else ["--cores", "2"]
    done = _snakemake("-n", "--directory", str(tmp_path), *extra, "--config", "scene=fig6a",
                      "ranks=2", "launcher=srun -n {n}", cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    out = done.stdout + done.stderr
    assert "run          77" in out and "gather        1" in out, out[-2000:]


def test_a_point_without_its_summary_runs_though_the_sweep_was_gathered(tmp_path):
    """What a figure script leaves when its run died: sweep.csv gathered with the point not
    run. The next Snakemake plans that point and the gathering again."""
    plan = Plan("fig6b", tmp_path, grid={"fibers.k1": [1e3, 6e3]})
    _stub_run(plan.folder("k1-1000"), "completed", 100.0)
    gather(plan)
    config = plan.write()
    done = _snakemake("-n", "--directory", str(tmp_path), "--cores", "2", "--configfile",
                      str(config), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    out = done.stdout + done.stderr
    assert "run           1" in out and "gather        1" in out, out[-2000:]


def _finished_sweep_with_a_stale_lock(tmp_path):
    """Two finished points, and the lock Snakemake leaves when it is killed while gathering
    (its files, as it writes them)."""
    plan = Plan("fig6b", tmp_path, grid={"fibers.k1": [1e3, 6e3]})
    _stub_run(plan.folder("k1-1000"), "completed", 100.0)
    _stub_run(plan.folder("k1-6000"), "completed", 150.0)
    locks = tmp_path / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.input.lock").write_text("runs/k1-1000/summary.json\nruns/k1-6000/summary.json\n")
    (locks / "0.output.lock").write_text("sweep.csv\n")
    return plan


def test_a_killed_sweeps_lock_does_not_stop_the_next(tmp_path):
    """Rerunning a figure script after a kill: Snakemake alone refuses the folder ("cannot be
    locked"); through `snakemake` the stale lock is removed and the sweep gathers."""
    plan = _finished_sweep_with_a_stale_lock(tmp_path)
    refused = _snakemake("--directory", str(tmp_path), "--cores", "1", "--configfile",
                         str(plan.write()), cwd=tmp_path)
    assert refused.returncode != 0 and "cannot be locked" in refused.stderr + refused.stdout
    assert snakemake(plan, jobs=1) == 0
    assert (tmp_path / "sweep.csv").read_text().count("\n") == 3


def test_a_second_sweep_in_a_running_sweeps_folder_is_refused(tmp_path):
    """While a sweep holds its folder, another is refused by name and its lock left alone."""
    plan = _finished_sweep_with_a_stale_lock(tmp_path)
    with open(tmp_path / SWEEP_LOCK, "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        with pytest.raises(SweepBusy, match="another sweep is running in"):
            snakemake(plan, jobs=1)
    assert (tmp_path / ".snakemake" / "locks" / "0.output.lock").exists()
    assert not (tmp_path / "sweep.csv").exists()


def test_a_two_rank_point_runs_under_a_process_that_initialised_mpi(tmp_path):
    """As `fig2.py --run --ranks 2` starts it: MPI initialised in the process that starts
    Snakemake (this one, as a figure script that built its problem). Its mpirun, inheriting
    the variables MPI's initialisation sets, exited 1 at once and the point was "not run".
    (Under pytest -n 2 this worker inherits them from its controller at its start.)"""
    from mpi4py import MPI
    assert MPI.Is_initialized()
    plan = Plan("fig3", tmp_path, set=QUICK, t_end=0.005, ranks=2)
    assert snakemake(plan, jobs=2) == 0
    assert "[exit status 0]" in (tmp_path / "logs" / "base.log").read_text()
    summary = json.loads((plan.folder("base") / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["t_end_s"] == pytest.approx(0.005)


#: docs/figures.md's Fig. 2 on a SLURM cluster
FIG2_SET = ["geometry.half_domain=true", "numerics.resolution=medium"]
FIG2_CONFIG = ["scene=fig2_3d", f"set={json.dumps(FIG2_SET)}", "ranks=160", "launcher=srun -n {n}",
               "max_wall_s=82800"]


def test_the_fig2_cluster_command_plans_the_run_fig2_py_draws(tmp_path):
    """One job of 160 tasks with the resources the scaling study predicts, the run stopped
    cleanly before the job's limit; its folder is the one `fig2.py --run --resolution medium`
    reuses (the same scene as it will run)."""
    done = _snakemake("-n", "--directory", str(tmp_path), "--profile",
                      str(WORKFLOW / "profiles" / "slurm"), "--config", *FIG2_CONFIG,
                      "--set-resources", "run:runtime=1440", "run:mem_mb_per_cpu=4000",
                      cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    out = done.stdout + done.stderr
    assert "run           1" in out and "gather        1" in out, out[-2000:]
    cluster = Plan.from_config({"scene": "fig2_3d", "out": str(tmp_path), "set": FIG2_SET,
                                "ranks": 160, "launcher": "srun -n {n}", "max_wall_s": 82800})
    command = cluster.command("base", restart=False)
    assert command[:3] == ["srun", "-n", "160"] and command[-2] == "--max-wall"
    from fibrotaxis.studies import reproduce as R
    args = R.parser("fig2", "", follow=False).parse_args(
        ["--resolution", "medium", "--out", str(tmp_path), "--set", "geometry.half_domain=true"])
    assert R.plan(args, "fig2_3d").scene_text("base") == cluster.scene_text("base")


def test_a_killed_point_resumes_and_a_changed_scene_starts_again(tmp_path):
    """A point's folder with a checkpoint of the same scene goes on from it; one of another
    scene is emptied and run from the start."""
    short = QUICK + ["numerics.t_end=0.02"]
    plan = Plan("fig3", tmp_path, set=short, t_end=0.01)
    log = tmp_path / "log"
    assert run_point(plan, "base", log) == 0
    (plan.folder("base") / "summary.json").unlink()                  # as a kill leaves it
    longer = Plan("fig3", tmp_path, set=short, t_end=0.015)
    assert run_point(longer, "base", log) == 0
    text = log.read_text()
    assert "--restart" in text and "restarted from step" in text
    summary = lambda: json.loads((plan.folder("base") / "summary.json").read_text())  # noqa: E731
    assert summary()["t_end_s"] == pytest.approx(0.015)
    # a finished run asked for the scene's own end time goes on to it (from its checkpoint)
    assert run_point(Plan("fig3", tmp_path, set=short), "base", log) == 0
    assert log.read_text().count("restarted from step") == 2
    assert summary()["t_end_s"] == pytest.approx(0.02)
    other = Plan("fig3", tmp_path, set=QUICK + ["solid.E=6e3"], t_end=0.005)
    (plan.folder("base") / "stale.txt").write_text("from the other scene")
    assert run_point(other, "base", log) == 0
    assert not (plan.folder("base") / "stale.txt").exists()
    assert "E = 6000" in (plan.folder("base") / "scene.toml").read_text()
