"""Scene validation: every class of bad input gives one clear line before any compute."""

import subprocess
import sys
from pathlib import Path

import pytest
import tomli_w

from fibrotaxis import cli, scene
from fibrotaxis.scene import SceneError


def test_every_builtin_scene_loads():
    names = scene.builtin_names()
    assert set(names) == {"fig2_3d", "fig3", "fig4_durotaxis", "fig5", "fig6a", "fig6b", "fig6c",
                          "static_wetting", "capillary_tube", "rigid_droplet", "turek_hron_cfd1",
                          "turek_hron_cfd3", "turek_hron_csm1", "turek_hron_csm3", "turek_hron_fsi1",
                          "turek_hron_fsi2", "turek_hron_fsi3"}
    for name in names:
        s = scene.load(name)
        assert s.name == name


def test_fig6a_grid_is_77_points_with_mirror_pairs():
    s = scene.load("fig6a")
    points = s.sweep_points()
    assert len(points) == 77
    betas = set(s["sweep"]["grid"]["fibers.beta_deg"])
    assert all(180.0 - b in betas for b in betas)


def test_physics_left_out():
    tube = scene.load("capillary_tube")
    assert not tube.uses("solid") and "solid" not in tube and "boundary" not in tube
    duro = scene.load("fig4_durotaxis")
    assert duro.uses("solid") and not duro.uses("fibers") and duro.fiber_families == []


SURFACE_STRESS = ["navier_stokes", "cahn_hilliard", "wetting", "solid", "fibers", "mesh_motion",
                  "surface_stress"]

# (overrides, words the one-line message must contain)
BAD = {
    "unknown key": ({"solid.Ee": 5e3}, ["solid.Ee", "closest valid: 'solid.E'"]),
    "unknown section": ({"solids.E": 5e3}, ["[solids]", "solid"]),
    "wrong type": ({"solid.E": "soft"}, ["solid.E", "expected"]),
    "bool for number": ({"solid.E": True}, ["solid.E", "type bool"]),
    "negative viscosity": ({"fluid.eta1": -1.0}, ["fluid.eta1", "> 0"]),
    "zero air viscosity": ({"fluid.eta2": 0.0}, ["fluid.eta2", "> 0"]),
    "non-positive density": ({"fluid.rho": 0.0}, ["fluid.rho", "> 0"]),
    "non-positive solid density": ({"solid.rho_s": -1.0}, ["solid.rho_s", "> 0"]),
    "non-positive modulus": ({"solid.E": 0.0}, ["solid.E", "> 0"]),
    "non-positive surface tension": ({"fluid.gamma": -0.046}, ["fluid.gamma", "> 0"]),
    "non-positive mobility": ({"numerics.M": 0.0}, ["numerics.M", "> 0"]),
    "non-positive eps": ({"numerics.eps": 0.0}, ["numerics.eps", "> 0"]),
    "nu too large": ({"solid.nu": 0.5}, ["solid.nu", "(-1, 0.5)"]),
    "nu too small": ({"solid.nu": -1.0}, ["solid.nu", "(-1, 0.5)"]),
    "theta zero": ({"wetting.theta_deg": 0.0}, ["wetting.theta_deg", "(0, 180)"]),
    "theta 180": ({"wetting.theta_deg": 180.0}, ["wetting.theta_deg", "(0, 180)"]),
    "initial angle": ({"droplet.theta0_deg": 190.0}, ["droplet.theta0_deg", "(0, 180)"]),
    "fiber angle": ({"fibers.beta_deg": 200.0}, ["fibers.beta_deg", "[0, 180]"]),
    "negative k1": ({"fibers.k1": -1.0}, ["fibers.k1", ">= 0"]),
    "droplet off the box side": ({"droplet.x0": 100e-6}, ["droplet", "box[0]"]),
    "droplet through the top": ({"droplet.R": 400e-6, "droplet.x0": 500e-6}, ["droplet", "box[1]"]),
    "solid thicker than the box": ({"geometry.solid_thickness": 600e-6}, ["solid_thickness", "box height"]),
    "interface not resolved": ({"numerics.h_interface": 15e-6}, ["h_interface", "eps", "eps/2"]),
    "contact lines coarser than the interfaces": ({"numerics.h_contact_line": 20e-6},
                                                  ["h_contact_line", "<=", "h_interface"]),
    "negative contact line size": ({"numerics.h_contact_line": -1e-6}, ["h_contact_line", "> 0"]),
    "plane strain in 3D": ({"solid.material": "neo_hookean_plane_strain",
                            "geometry.box": [1e-3, 5e-4, 5e-4]}, ["neo_hookean_plane_strain", "2D"]),
    "unknown fiber energy": ({"fibers.energy": "hgo2"}, ["fibers.energy", "printed", "hgo"]),
    "a bulk modulus for St. Venant-Kirchhoff": ({"solid.material": "saint_venant_kirchhoff",
                                                 "solid.bulk_modulus": "printed_stress"},
                                                ["solid.bulk_modulus", "saint_venant_kirchhoff"]),
    "zero time step": ({"numerics.dt": 0.0}, ["numerics.dt", "> 0"]),
    "negative time step": ({"numerics.dt": -1e-6}, ["numerics.dt", "> 0"]),
    "rho_inf": ({"numerics.rho_inf": 1.5}, ["numerics.rho_inf", "[0, 1]"]),
    "time tolerance": ({"numerics.time_tolerance": 1.0}, ["numerics.time_tolerance", "(0, 1)"]),
    "time stepping": ({"numerics.time_stepping": "variable"}, ["numerics.time_stepping", "adaptive"]),
    "dt_min above dt": ({"numerics.dt_min": 1e-3}, ["numerics.dt_min", "numerics.dt"]),
    "dt_max below dt": ({"numerics.dt_max": 1e-6}, ["numerics.dt_max", "numerics.dt"]),
    "unknown block": ({"scene.physics": ["navier_stokes", "solidd"]}, ["solidd", "closest valid: 'solid'"]),
    "block needs another": ({"scene.physics": ["navier_stokes", "cahn_hilliard", "wetting", "fibers"]},
                            ["fibers", "needs 'solid'"]),
    "section not used": ({"scene.physics": ["navier_stokes", "cahn_hilliard", "wetting"]},
                         ["[solid]", "does not use it"]),
    "both E and a profile": ({"solid.E_left": 1e3, "solid.E_right": 2e3}, ["E_left", "E_right"]),
    "beta and direction": ({"fibers.direction": [1.0, 0.0]}, ["beta_deg", "direction"]),
    "not a unit vector": ({"fibers.direction": [1.0, 1.0], "fibers.beta_deg": None}, ["direction", "unit"]),
    "symmetric off centre": ({"geometry.symmetric_mesh": True, "numerics.follow_interface": False},
                             ["symmetric_mesh", "centred"]),
    "bad choice": ({"boundary.top": "sticky"}, ["boundary.top", "'no_slip'"]),
    "remeshing a mirrored mesh": ({"numerics.follow_interface": True, "droplet.x0": 500e-6,
                                   "droplet.path": [0.0, 1000e-6], "geometry.symmetric_mesh": True},
                                  ["follow_interface", "symmetric_mesh"]),
    "negative margin": ({"numerics.remesh_margin": -1.0}, ["numerics.remesh_margin", "> 0"]),
    "far size below the interface's": ({"numerics.far_size_ratio": 0.5},
                                       ["numerics.far_size_ratio", "[1, 100]"]),
    "relaxes out of the box": ({"droplet.theta0_deg": 90.0, "wetting.theta_deg": 10.0},
                               ["droplet.theta0_deg", "wetting.theta_deg", "relaxed"]),
    "cap thinner than eps": ({"wetting.theta_deg": 20.0, "droplet.theta0_deg": 20.0},
                             ["droplet.theta0_deg", "numerics.eps", "dissolve"]),
    "negative wetted surface energy": ({"scene.physics": SURFACE_STRESS, "wetting.theta_deg": 60.0,
                                        "droplet.theta0_deg": 60.0, "surface_stress.gamma_sv": 0.01},
                                       ["surface_stress.gamma_sv", "negative", ">= 0.023"]),
    "surface stress without gamma_sv": ({"scene.physics": SURFACE_STRESS},
                                        ["surface_stress.gamma_sv"]),
    "bad sweep point": ({"sweep.grid": {"solid.nu": [0.25, 0.7]}}, ["sweep point", "solid.nu"]),
    "bad sweep key": ({"sweep.grid": {"solid.G": [1.0]}}, ["sweep.grid", "solid.G"]),
}


def _without_none(overrides):
    return {k: v for k, v in overrides.items() if v is not None}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_clear_line(case, capsys, tmp_path):
    overrides, words = BAD[case]
    data = scene.apply_overrides(scene.read_raw("fig3")[0], _without_none(overrides))
    for k, v in overrides.items():  # None: remove the key
        if v is None:
            section, key = k.split(".")
            data[section].pop(key)
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    assert cli.main(["params", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("fibrotaxis: error: "), err
    for word in words:
        assert word in err, (word, err)


def test_exit_status_2_and_no_traceback_from_the_command():
    run = subprocess.run([sys.executable, "-m", "fibrotaxis.cli", "params", "fig3",
                          "--set", "solid.nu=0.7"], capture_output=True, text=True)
    assert run.returncode == 2
    assert "Traceback" not in run.stderr and run.stderr.count("\n") == 1
    assert "'solid.nu' = 0.7" in run.stderr


def test_unknown_scene_and_missing_file():
    with pytest.raises(SceneError, match="closest: 'fig3'"):
        scene.load("fig33")
    with pytest.raises(SceneError, match="does not exist"):
        scene.load("nowhere/scene.toml")


def test_missing_required_key(tmp_path):
    data = scene.read_raw("fig3")[0]
    del data["fluid"]["gamma"]
    with pytest.raises(SceneError, match="missing key 'fluid.gamma'"):
        scene.validate(data)


def test_set_values_are_parsed_as_toml_or_bare_strings():
    assert scene.parse_override("numerics.resolution=fine") == ("numerics.resolution", "fine")
    assert scene.parse_override("solid.E = 10e3") == ("solid.E", 10e3)
    assert scene.parse_override("geometry.box=[1e-3, 5e-4]") == ("geometry.box", [1e-3, 5e-4])
    assert scene.parse_override("geometry.symmetric_mesh=true")[1] is True
    with pytest.raises(SceneError, match="section.key=value"):
        scene.parse_override("solid.E")
    s = scene.load("fig3", ["solid.E=10e3", "numerics.resolution=fine"])
    assert s["solid"]["E"] == 10e3 and s["numerics"]["resolution"] == "fine"


def test_a_path_works_where_a_name_does(tmp_path):
    """The scene as run, written out, loads back to the same scene."""
    s = scene.load("fig3", {"solid.E": 7e3})
    path = tmp_path / "mine.toml"
    path.write_text(tomli_w.dumps(s.as_toml_dict()))
    again = scene.load(path)
    assert again.data == s.data
    assert cli.main(["params", str(path), "--json"]) == 0


def test_resolution_presets_set_h_at_the_interface():
    h = {r: scene.load("fig3", {"numerics.resolution": r}).mesh_sizes()["h_interface"]
         for r in scene.RESOLUTIONS}
    assert h["coarse"] == pytest.approx(10e-6) and h["medium"] == pytest.approx(20e-6 / 3)
    assert h["coarse"] / h["medium"] == pytest.approx(1.5) == h["medium"] / h["fine"]
    assert h["fine"] / h["finest"] == pytest.approx(4 / 3)


def test_the_far_size_follows_the_preset_unless_given():
    def sizes(**over):
        return scene.load("turek_hron_fsi1", {"numerics.resolution": "coarse", **over}).mesh_sizes()
    assert sizes()["h_far"] == pytest.approx(8 * 0.01)                   # flag thickness / 2 * 8
    assert sizes(**{"numerics.far_size_ratio": 2.0})["h_far"] == pytest.approx(0.02)
    assert sizes(**{"numerics.far_size_ratio": 2.0, "numerics.h_far": 0.05})["h_far"] == 0.05
    assert sizes(**{"numerics.far_size_ratio": 100.0})["h_far"] == pytest.approx(2.5 / 8)  # the box


def test_the_scene_docs_are_current():
    """docs/scenes.md is generated from the schema: regenerate it when a key changes."""
    script = Path(__file__).resolve().parents[1] / "scripts" / "scene_docs.py"
    run = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_an_empty_droplet_path_refines_the_cap_alone():
    """`droplet.path = []` takes back a scene's path (as the default does): no refined box of
    the path, the cap's band only; a path of one number is refused."""
    from fibrotaxis.problem.mesh import mesh_spec
    R = 1e-4
    on_path = {"numerics.follow_interface": False}     # the default band follows the droplet
    assert len(mesh_spec(scene.load("fig3", on_path), R).regions) == 1
    spec = mesh_spec(scene.load("fig3", {**on_path, "droplet.path": []}), R)
    assert spec.regions == () and len(spec.caps) == 1
    with pytest.raises(SceneError, match="droplet.path.*a list of 0 or 2 numbers"):
        scene.load("fig3", {"droplet.path": [1e-4]})


def test_the_contact_line_size_needs_a_droplet_on_a_solid():
    with pytest.raises(SceneError, match="h_contact_line.*this scene has none"):
        scene.load("capillary_tube", {"numerics.h_contact_line": 1e-6})
    assert scene.load("fig6b", {"numerics.h_contact_line": 3e-6}).mesh_sizes()["h_contact_line"] == 3e-6
