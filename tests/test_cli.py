"""The command line: `fibrotaxis params` and `fibrotaxis mesh` and what they write."""

import json
import os
import subprocess
import sys
import tomllib

import pytest

from fibrotaxis import scene


def run(*args):
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
    return subprocess.run([sys.executable, "-m", "fibrotaxis.cli", *args], capture_output=True,
                          text=True, env=env, timeout=300)


def test_params_json_has_the_eight_numbers():
    out = run("params", "fig3", "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    for key in ("Oh", "eta_hat", "Cn", "Pe", "zeta", "Upsilon", "nu", "k2"):
        assert key in d
    assert d["Oh"] == pytest.approx(14.67, abs=0.015) and d["Upsilon"] == pytest.approx(4.71e4, rel=1e-3)


def test_params_set_changes_the_numbers():
    d = json.loads(run("params", "fig3", "--json", "--set", "solid.E=10e3").stdout)
    assert d["zeta"] == pytest.approx(0.02875)


def test_blocks_added_and_removed_from_the_command_line():
    """--with puts a block in the registry's order (its required key then asked for by name),
    --without takes a block out with its sections (the solid with the layer's thickness: the
    droplet on a rigid floor); a block the scene lacks is named."""
    s = scene.load("fig3", ["surface_stress.gamma_sv=0.023"], add=["surface_stress"])
    assert s.physics[-1] == "surface_stress" and s["surface_stress"]["gamma_sv"] == 0.023
    iso = scene.load("fig3", remove=["fibers"])
    assert "fibers" not in iso.physics and "fibers" not in iso
    rigid = scene.load("fig3", remove=["solid", "fibers", "mesh_motion"])
    assert rigid.physics == ("navier_stokes", "cahn_hilliard", "wetting")
    assert rigid["geometry"]["solid_thickness"] is None and "solid" not in rigid
    out = run("params", "fig3", "--with", "surface_stress")
    assert out.returncode == 2 and "missing key 'surface_stress.gamma_sv'" in out.stderr
    out = run("params", "fig3", "--without", "surface_stress")
    assert out.returncode == 2 and "has no block 'surface_stress'" in out.stderr


def test_mesh_command_writes_mesh_picture_and_provenance(tmp_path):
    out = run("mesh", "capillary_tube", "--out", str(tmp_path), "--resolution", "coarse")
    assert out.returncode == 0, out.stderr
    for name in ("mesh.xdmf", "mesh.h5", "mesh.png", "scene.toml", "run.json"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert (tmp_path / "mesh.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    record = json.loads((tmp_path / "run.json").read_text())
    for key in ("dolfinx", "petsc4py", "gmsh", "git_revision", "fibrotaxis"):
        assert record["versions"][key]
    assert record["dimensionless"]["Oh"] == pytest.approx(7.9886, rel=1e-4)
    # the scene as run loads back, unchanged
    again = scene.load(tmp_path / "scene.toml")
    assert again.data == scene.load("capillary_tube").data
    assert tomllib.loads((tmp_path / "scene.toml").read_text())["inflow"]["Ca"] == 6e-3


def test_bad_scene_stops_before_any_output(tmp_path):
    out = run("mesh", "fig3", "--out", str(tmp_path / "never"), "--set", "numerics.eps=-1")
    assert out.returncode == 2 and not (tmp_path / "never").exists()
    assert out.stderr.strip() == ("fibrotaxis: error: 'numerics.eps' = -1 is outside the allowed "
                                  "range: must be > 0")


def test_an_unwritable_output_folder_stops_before_any_compute(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = run("run", "fig3", "--out", str(blocker / "run"), "--t-end", "1e-3")
    assert out.returncode == 2 and "mesh:" not in out.stdout
    assert out.stderr.strip().startswith(f"fibrotaxis: error: cannot write the output folder {blocker}")


def test_a_run_on_a_mesh_where_the_contact_lines_pin_says_so_up_front():
    """The warning's bound is min(eps/4.5, 1.3 sqrt(M eta1)): at the paper's eps = 20 um the
    fine preset (4.4 um) is converged, at eps = 40 um only finest (6.7 um; sqrt(M eta1) =
    5.3 um) is."""
    from fibrotaxis import cli
    at = lambda **k: cli.contact_line_warning(scene.load("fig3", k))           # noqa: E731
    assert "contact lines pin" in at(**{"numerics.resolution": "coarse"})       # h = eps/2
    assert "-32 %" in at(**{"numerics.resolution": "medium"})                   # eps/3
    assert at(**{"numerics.resolution": "fine"}) is None                        # 4.4 um
    eps40 = {"numerics.eps": 40e-6}
    assert "converges only for h <= eps/4.5 and <= 1.3 sqrt(M eta1), here 6.91 um" in \
        at(**eps40, **{"numerics.resolution": "fine"})                          # 8.9 um
    assert at(**eps40, **{"numerics.resolution": "finest"}) is None             # 6.7 um
    # the bound is on the contact lines: their strip fine enough, the rest at eps/4.5
    assert at(**eps40, **{"numerics.resolution": "fine", "numerics.h_contact_line": 6.9e-6}) is None
    assert cli.contact_line_warning(scene.load("rigid_droplet")) is None            # rigid wall


@pytest.mark.parametrize("name", ["fig3", "fig4_durotaxis", "fig5", "fig6a", "fig6b", "fig6c"])
def test_a_figure_scene_run_with_no_flags_resolves_its_contact_lines_or_says_not(name):
    """`fibrotaxis run fig3` as it stands: the fine preset at the paper's eps, where Fig. 3's
    velocity converges (no warning). The fine band follows the droplet in Figs. 3-5 and covers
    its path in Fig. 6 (6A's centre start needs the mirrored mesh; 6B and 6C ran on the path
    band, docs/studies/figure-runs.md), as the figure scripts run them. Fig. 6's velocities
    have no converged value there, and its scenes say so before any compute."""
    from fibrotaxis import cli
    s = scene.load(name)
    assert s["numerics"]["resolution"] == "fine" and cli.contact_line_warning(s) is None
    assert s["numerics"]["follow_interface"] == (name in ("fig3", "fig4_durotaxis", "fig5"))
    assert ("no converged value" in s["scene"]["unresolved"]) == name.startswith("fig6")


def test_fibers_too_stiff_for_the_sharp_switch_are_said_up_front():
    """k1/E = 1000 with the sharp switch stalled the catalogue's run; 100 ran (the bound 300 is
    between); a smoothed switch or no fibers: no warning."""
    from fibrotaxis import cli
    at = lambda **k: cli.stiff_fiber_warning(scene.load("fig3", k))            # noqa: E731
    assert "k1 / solid.E = 1e+03" in at(**{"fibers.k1": 5e6})
    assert at(**{"fibers.k1": 5e5}) is None and at() is None
    assert at(**{"fibers.k1": 5e6, "fibers.switch_delta": 1e-2}) is None
    assert cli.stiff_fiber_warning(scene.load("rigid_droplet")) is None
    graded = {"scene.physics": ["navier_stokes", "cahn_hilliard", "wetting", "solid", "fibers",
                                "mesh_motion"], "fibers.k1": 2e6, "fibers.k2": 7.0,
              "fibers.beta_deg": 60.0}                  # E from 5 to 50 kPa: k1/E up to 400
    assert "= 400 with" in cli.stiff_fiber_warning(scene.load("fig4_durotaxis", graded))
