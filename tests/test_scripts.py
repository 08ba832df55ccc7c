"""Every script of scripts/ runs to its end at a tiny setting (so none can rot): exit status 0,
and the files it writes hold the columns, keys and values they promise. The bounds are the
physics' at that setting (signs, orders of magnitude, what a start from rest can have reached)
or the references' (tabulated values, closed forms); the converged numbers are the tests of
each module. The checks of each script: tests/scriptchecks.py (the tools and the figures) and
tests/verificationchecks.py (the validations)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import scriptchecks
import verificationchecks

CHECKS = {**scriptchecks.CHECKS, **verificationchecks.CHECKS}

SCRIPTS = Path(__file__).parents[1] / "scripts"
#: a stored run folder (the side-wall droplet of tests/test_fluid.py, 0.1 s)
RUNS = Path(__file__).parent / "data" / "runs"

#: script → the arguments of a tiny run ({out}: a temporary folder)
TINY = {
    "benchmark.py": ["--scene", "rigid_droplet", "--time", "0.02", "--resolutions", "coarse",
                     "--out", "{out}"],
    # three steps: the fit over the second half needs two of them
    "capillary_tube.py": ["--Ca", "6e-3", "--t-end", "0.03", "--out", "{out}"],
    "compare_runs.py": ["{runs}", "{runs}", "--out", "{out}"],
    "contact_line_study.py": ["{runs}", "--out", "{out}/study.csv"],
    "convergence.py": ["time", "--scene", "rigid_droplet", "--t-end", "2e-4", "--fixed", "1e-4",
                       "--tolerances", "1e-1", "--out", "{out}"],
    "fig2.py": ["--quick", "--out", "{out}"],
    "fig3.py": ["--quick", "--out", "{out}"],
    "fig4.py": ["--quick", "--out", "{out}"],
    "fig5.py": ["--quick", "--out", "{out}"],
    # the real 2-point sweeps through Snakemake, side by side on 2 cores
    "fig6a.py": ["--quick", "--jobs", "2", "--out", "{out}"],
    "fig6b.py": ["--quick", "--jobs", "2", "--out", "{out}"],
    "fig6c.py": ["--quick", "--jobs", "2", "--out", "{out}"],
    "mesh_table.py": ["--scenes", "rigid_droplet", "--resolutions", "coarse", "--out", "{out}"],
    "paper_claims.py": ["{data}/claims"],
    "scene_docs.py": ["--out", "{out}"],
    # four cases: three complete, the thin cap is refused by a scene rule before any compute
    "stability.py": ["--quick", "--jobs", "2", "--out", "{out}"],
    "steady_replay.py": ["{runs}", "--window", "0.01", "--rtol", "0.2", "--after", "0"],
    "static_wetting.py": ["--eps", "24e-6", "--t-end", "2e-6", "--stiffer", "10", "--out",
                          "{out}"],
    "turek_hron.py": ["--cases", "cfd1", "--levels", "2", "--table-level", "2", "--out",
                      "{out}"],
    "turek_hron_periodic.py": ["--cases", "csm3", "--resolution", "coarse", "--dt", "0.02",
                               "--t-end", "2.0", "--periods", "1", "--out", "{out}"],
    "verify_fluid.py": ["--quick", "--t-end", "0.02", "--out", "{out}"],
    "verify_time_and_solid.py": ["--out", "{out}"],
    "wall_traction.py": ["--scene", "static_wetting", "--set", "numerics.eps=24e-6", "--set",
                         "numerics.resolution=coarse", "--set", "outputs.pictures=false",
                         "--t-end", "2e-5", "--x", "284e-6", "322e-6", "--out", "{out}"],
}


def run_script(script, args, cwd, timeout=900):
    env = dict(os.environ, MPLBACKEND="Agg", PYVISTA_OFF_SCREEN="true")
    return subprocess.run([sys.executable, str(SCRIPTS / script), *args], capture_output=True,
                          text=True, env=env, cwd=cwd, timeout=timeout)


def test_every_script_has_a_smoke_run_and_its_checks():
    assert sorted(p.name for p in SCRIPTS.glob("*.py")) == sorted(TINY) == sorted(CHECKS)


@pytest.mark.parametrize("script", sorted(TINY))
def test_script_runs_at_a_tiny_setting(script, tmp_path):
    out = tmp_path / "out"
    args = [a.replace("{out}", str(out)).replace("{runs}", str(RUNS))
            .replace("{data}", str(RUNS.parent)) for a in TINY[script]]
    done = run_script(script, args, tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    CHECKS[script](out, done.stdout)


def test_the_periodic_benchmark_refuses_a_folder_of_another_scene(tmp_path):
    """A rerun with other --set values must not resume (or reuse) the earlier run: the folder
    is named after the overrides, and one that holds another scene is refused before compute."""
    import tomli_w
    from fibrotaxis import scene as sc
    other = tmp_path / "csm3-coarse-dt0.02_rho_inf-0.5"
    other.mkdir()
    (other / "scene.toml").write_text(tomli_w.dumps(sc.load("turek_hron_csm3").as_toml_dict()))
    done = run_script("turek_hron_periodic.py", [
        "--cases", "csm3", "--resolution", "coarse", "--dt", "0.02", "--out", str(tmp_path),
        "--set", "numerics.rho_inf=0.5"], tmp_path, timeout=120)
    assert done.returncode != 0 and "holds a run of another scene" in done.stderr, done.stderr
    assert sorted(p.name for p in other.iterdir()) == ["scene.toml"]      # nothing written


def test_compare_runs_finds_a_changed_number(tmp_path):
    """One value of the stored time series changed by 1e-9 relative: reported, exit status 1,
    and differences.json holds that value alone, with both numbers."""
    import json
    import shutil
    changed = tmp_path / "after"
    shutil.copytree(RUNS, changed)
    series = changed / "side_wall" / "timeseries.csv"
    lines = series.read_text().splitlines()
    header, row = lines[0].split(","), lines[3].split(",")
    i = header.index("x_c_um")
    before = float(row[i])
    row[i] = repr(before * (1 + 1e-9))
    series.write_text("\n".join(lines[:3] + [",".join(row)] + lines[4:]) + "\n")
    done = run_script("compare_runs.py", [str(RUNS), str(changed), "--out", str(tmp_path)],
                      tmp_path, timeout=60)
    assert done.returncode == 1 and "row 2.x_c_um" in done.stdout, done.stdout
    report = json.loads((tmp_path / "differences.json").read_text())
    (run, key, a, b), = report["above"]
    assert (run, key, a) == ("side_wall/timeseries.csv", "row 2.x_c_um", before)
    assert b == pytest.approx(before * (1 + 1e-9), rel=1e-15)
    assert report["largest"] == pytest.approx(1e-9, rel=1e-3) and report["pairs"] == 2


def test_fig2s_2d_section_is_the_3d_scene_on_a_2d_layer():
    """`fig2.py --run` holds the 3D velocity against this 2D run: Fig. 2's physics (a user's
    --set included), its box's x-y section, ε, mesh and time stepping on Fig. 3's layer (the
    section of docs/results.md, "Fig. 2 on two ranks here")."""
    sys.path.insert(0, str(SCRIPTS))
    import fig2
    from fibrotaxis.studies import reproduce as R
    args = R.parser("fig2", "", follow=False).parse_args(
        ["--eps", "80e-6", "--resolution", "medium", "--set", "droplet.path=[]",
         "--set", "solid.E=7e3", "--out", "unused"])
    args.overrides = ["geometry.half_domain=true"] + args.overrides
    three = R.plan(args, "fig2_3d").scenes["base"]
    section = fig2.section_plan(args, three)
    two = section.scenes["base"]
    assert two["geometry"]["box"] == [1000e-6, 400e-6] and not two["geometry"]["half_domain"]
    for name in ("fluid", "solid", "fibers", "wetting", "droplet"):
        assert two[name] == three[name], name
    assert two["solid"]["E"] == 7e3 and two["wetting"]["theta_deg"] == 120.0
    assert two["fibers"]["k1"] == 40e3 and two["droplet"]["path"] == []
    for key in ("eps", "M", "resolution", "dt", "time_tolerance"):
        assert two["numerics"][key] == three["numerics"][key], key
    assert two["numerics"]["linear_solver"] == "lu" and section.t_end == 1.38
