"""The Turek–Hron benchmark scenes (CFD1, CSM1, FSI1, and the flag alone: CSM3): scaling, input
checks, mesh, material, the inflow ramp, the mesh extension around the flag's tip, the solid
alone and the outflow condition. Their numbers against the published references:
tests/test_benchmarks.py."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import cli, scene
from fibrotaxis import verification as V
from fibrotaxis.forms.solid import SaintVenantKirchhoff
from fibrotaxis.meshes import tags as T
from fibrotaxis.problem.mesh import build_mesh
from fibrotaxis.parameters import dimensionless
from fibrotaxis.run.driver import run_scene
from fibrotaxis.scene import SceneError
from fibrotaxis.time.steady import continuation
from fibrotaxis import problem as P
from fibrotaxis.analysis import observables as O
from fibrotaxis.time.stepping import step

QUIET = {"outputs.fields": False, "outputs.pictures": False}




def test_the_benchmark_numbers():
    """Re, Ae = E/(ρ_f Ū²), β as Turek & Hron tabulate them, and the forms' inputs from them."""
    fsi1 = dimensionless(scene.load("turek_hron_fsi1"))
    assert fsi1.numbers["Re"] == pytest.approx(20) and fsi1.numbers["Ae"] == pytest.approx(3.5e4)
    assert fsi1.numbers["beta"] == 1 and fsi1.fluid.viscosity == pytest.approx(1 / 20)
    assert fsi1.solid.mu == pytest.approx(3.5e4 / (2 * 1.4))            # Ae / (2 (1 + ν))
    assert fsi1.solid.lmbda == pytest.approx(3.5e4 * 0.4 / (1.4 * 0.2))  # Ae ν/((1+ν)(1−2ν))
    assert fsi1.length == pytest.approx(0.1) and fsi1.stress == pytest.approx(40.0)
    for name, Re, Ae, beta in (("turek_hron_fsi2", 100, 1.4e3, 10), ("turek_hron_fsi3", 200, 1.4e3, 1)):
        n = dimensionless(scene.load(name)).numbers
        assert (n["Re"], n["Ae"], n["beta"]) == pytest.approx((Re, Ae, beta))
    csm1 = dimensionless(scene.load("turek_hron_csm1"))   # no flow: the velocity is sqrt(g D)
    assert csm1.velocity == pytest.approx((2 * 0.1) ** 0.5)
    assert list(csm1.solid.gravity) == pytest.approx([0, -1])
    assert dimensionless(scene.load("turek_hron_cfd1")).nu is None          # no solid at all
    csm3 = dimensionless(scene.load("turek_hron_csm3"))   # no fluid: the stress unit ρ_s g D
    assert csm3.fluid is None and "Re" not in csm3.numbers and "beta" not in csm3.numbers
    assert csm3.stress == pytest.approx(1000 * 2 * 0.1) and csm3.solid.rho_s == 1


def test_params_command_prints_them(capsys):
    assert cli.main(["params", "turek_hron_fsi1"]) == 0
    out = capsys.readouterr().out
    assert "Re               20" in out and "Ae               35000" in out and "D = 0.1 m" in out


# (overrides of turek_hron_fsi1, words of the one-line message)
BAD = {
    "flag thicker than the cylinder": ({"geometry.flag_size": [0.35, 0.12]}, ["flag_size", "radius"]),
    "flag out of the channel": ({"geometry.flag_size": [2.5, 0.02]}, ["inside the channel"]),
    "cylinder through the wall": ({"geometry.cylinder_centre": [0.2, 0.03]}, ["inside the channel"]),
    "3D channel": ({"geometry.box": [2.5, 0.41, 0.4]}, ["2D"]),
    "negative inflow": ({"inflow.mean_velocity": -0.2}, ["inflow.mean_velocity", ">= 0"]),
    "tube key": ({"inflow.Ca": 0.01}, ["inflow.Ca", "turek_hron"]),
    "nothing loads it": ({"inflow.mean_velocity": 0.0}, ["nothing loads"]),
    "bad material": ({"solid.material": "hookean"}, ["solid.material", "'saint_venant_kirchhoff'"]),
    "3D gravity": ({"solid.gravity": [0.0, -2.0, 0.0]}, ["solid.gravity", "2 components"]),
    "gravity not numbers": ({"solid.gravity": ["down", 2.0]}, ["solid.gravity", "numbers"]),
    "phase field": ({"scene.physics": ["navier_stokes", "cahn_hilliard"]}, ["single phase"]),
    "unsteady without dt": ({"numerics.steady": False}, ["numerics.dt"]),
    "bad line search": ({"numerics.newton_linesearch": "cubic"}, ["newton_linesearch", "'basic'"]),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_channel_input_is_one_clear_line(case, capsys, tmp_path):
    import tomli_w
    overrides, words = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(scene.apply_overrides(scene.read_raw("turek_hron_fsi1")[0],
                                                        overrides)))
    assert cli.main(["params", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("fibrotaxis: error: "), err
    for word in words:
        assert word in err, (word, err)


def test_channel_keys_belong_to_the_channel():
    with pytest.raises(SceneError, match="'geometry.cylinder_radius' is given but geometry.kind"):
        scene.load("fig3", {"geometry.cylinder_radius": 0.05})


def _measure(md, what, tag):
    m = md.mesh
    one = fem.Constant(m, 1.0)
    sub = md.cell_tags if what == "dx" else md.facet_tags
    form = fem.form(one * ufl.Measure(what, m, subdomain_data=sub)(tag))
    return m.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)


def test_mesh_tags_and_the_tip_vertex():
    """Straight tagged boundaries exact to round-off (the arcs are polygons of the mesh); the
    flag conforms (its interface is an interior facet set); A is a vertex; a rigid flag leaves
    the same fluid mesh with the flag as a hole."""
    s = scene.load("turek_hron_fsi1")
    d = dimensionless(s)
    md = build_mesh(s, d.length)
    D, r, t = 0.1, 0.05, 0.02
    x_root = 0.2 + (r**2 - (t / 2) ** 2) ** 0.5
    flag = 2 * (0.6 - x_root) + t
    assert _measure(md, "dS", T.FLAG) * D == pytest.approx(flag, rel=1e-12)
    assert _measure(md, "ds", T.FLAG) == 0.0
    for tag, length in ((T.INLET, 0.41), (T.OUTLET, 0.41), (T.WALLS, 5.0)):
        assert _measure(md, "ds", tag) * D == pytest.approx(length, rel=1e-12)
    arcs = (_measure(md, "ds", T.CYLINDER) + _measure(md, "ds", T.FLAG_ROOT)) * D
    assert arcs == pytest.approx(2 * np.pi * r, rel=2e-3)        # a polygon of h = t/2 chords
    assert np.min(np.hypot(*(md.mesh.geometry.x[:, :2] - md.spec.tip).T)) < 1e-14
    rigid = build_mesh(scene.load("turek_hron_cfd1"), d.length)
    assert np.sum(rigid.cell_tags.values == T.FLUID) == np.sum(md.cell_tags.values == T.FLUID)
    assert _measure(rigid, "ds", T.FLAG) * D == pytest.approx(flag, rel=1e-12)
    assert not np.any(rigid.cell_tags.values == T.SOLID)


def test_svk_stress_is_F_times_S():
    """P = ∂W/∂F from UFL equals F S, S = λ tr(E) I + 2μ E, at random F (2D and 3D)."""
    rng = np.random.default_rng(7)
    lam, mu = 2.0, 0.7
    for d in (2, 3):
        F = np.eye(d) + 0.3 * rng.standard_normal((d, d))
        E = (F.T @ F - np.eye(d)) / 2
        P = F @ (lam * np.trace(E) * np.eye(d) + 2 * mu * E)
        P_ufl = V.ufl_P_at(F, lambda m: SaintVenantKirchhoff(lmbda=lam, mu=mu))
        assert np.abs(P_ufl - P).max() < 1e-12 * np.abs(P).max()


def test_time_stepping_sets_the_inflow_ramp_at_the_new_time():
    """CFD1 stepped in time: after each step the inlet velocity is the parabola times
    (1 − cos(π t/2))/2 at the step's end time (t in s), to round-off."""
    import math
    s = scene.load("turek_hron_cfd1", {"numerics.steady": False, "numerics.dt": 0.05,
                                       "numerics.t_end": 1.0})
    problem = P.build(s)
    P.set_initial_state(problem)
    solver = P.newton_solver(problem)
    d = problem.dimless
    inlet = problem.boundary_dofs("v", T.INLET)
    peak = problem.loads.profile.x.array.reshape(-1, 2)[inlet, 0]
    assert peak.max() == pytest.approx(1.5, rel=1e-2)                  # 1.5 Ubar at mid-height
    problem.ga.set_dt(0.05 / d.time)
    for _ in range(2):
        problem.set_time(problem.ga.t + float(problem.ga.dt.value))
        assert step(problem.ga, solver).converged
        t_s = problem.ga.t * d.time
        ramp = (1 - math.cos(math.pi * t_s / 2)) / 2
        v = problem.field("v").x.array.reshape(-1, 2)[inlet]
        assert np.abs(v[:, 0] - ramp * peak).max() < 1e-12 and np.abs(v[:, 1]).max() < 1e-12


@pytest.mark.parametrize("chi, xi, floor", [(0.0, 0.0, None), (1.0, 0.0, 0.3), (0.0, 2.0, 0.1)])
def test_stiffened_mesh_extension_keeps_the_fluid_cells_valid(chi, xi, floor):
    """CSM1's flag tip moves 0.66 D: the harmonic extension inverts fluid cells at the tip
    (min det F = −0.90 measured, coarse mesh); the inverse-area weighting (χ = 1) keeps
    det F ≥ 0.37, the Jacobian-based one (ξ = 2) ≥ 0.12 (ξ = 1: 0.026; both: 0.47); the
    solid's answer is the same (fluid at rest). `floor`: the bound asserted, None: inverted."""
    from fibrotaxis.analysis.diagnostics import solid_health
    s = scene.load("turek_hron_csm1", {"numerics.mesh_stiffening": chi,
                                       "numerics.mesh_jacobian_stiffening": xi})
    problem = P.build(s)
    P.set_initial_state(problem)
    continuation(problem.ga, P.newton_solver(problem), problem.set_load)
    min_J = solid_health(problem.field("u"), problem.material).min_J
    assert min_J < 0 if floor is None else min_J > floor, min_J
    tip = O.point_value(problem, "u", problem.meshdata.spec.tip) * problem.dimless.length
    assert tip == pytest.approx([-7.1354e-3, -65.825e-3], rel=1e-4)


def _solid_alone(tmp_path, name, overrides, drop=("fluid",)):
    """Scene `name` with the solid alone: its sections `drop` gone, physics = ["solid"]."""
    import tomli_w
    data = scene.apply_overrides(scene.read_raw(name)[0], dict(QUIET, **overrides))
    for section in drop:
        data.pop(section)
    data["scene"]["physics"] = ["solid"]
    path = tmp_path / "alone.toml"
    path.write_text(tomli_w.dumps(data))
    return scene.load(path)


def test_the_solid_alone_bends_as_in_the_fluid_at_rest(tmp_path):
    """CSM1 solved with the flag alone (u and v pinned in the fluid cells, no mesh motion) gives
    the coupled scene's tip (the fluid at rest exerts no traction): same mesh, to the Newton
    tolerance; the solid alone is refused off the channel and with a flow."""
    summary = run_scene(_solid_alone(tmp_path, "turek_hron_csm1", {}), tmp_path / "out",
                        progress=False)
    assert summary["status"] == "completed" and summary["drag_N_per_m"] is None
    assert [summary["ux_A_m"], summary["uy_A_m"]] == pytest.approx([-7.1354e-3, -65.825e-3],
                                                                    rel=1e-4)
    with pytest.raises(SceneError, match="nothing flows"):
        _solid_alone(tmp_path, "turek_hron_fsi1", {})
    with pytest.raises(SceneError, match="turek_hron channel only"):
        _solid_alone(tmp_path, "fig3", {"numerics.follow_interface": False},
                     drop=("fluid", "wetting", "fibers", "droplet"))


def test_the_gradient_outflow_leaves_the_outlet_parallel():
    """CFD1, coarse: with σn = 0 of the symmetric stress the outflow bends at the outlet (|v_y|
    up to 0.084 Ū, 5.6 % of the peak), with the benchmark's do-nothing (η∇v − pI)n = 0 it stays
    parallel (0.0017 Ū); the drag on the cylinder, 5.6 channel heights upstream, is the same to
    6 digits (14.25 N/m): in steady flow the outlet condition does not reach the body."""
    out = {}
    for outflow in ("symmetric", "gradient"):
        s = scene.load("turek_hron_cfd1", {"numerics.resolution": "coarse", "inflow.outflow": outflow})
        problem = P.build(s)
        P.set_initial_state(problem)
        continuation(problem.ga, P.newton_solver(problem), problem.set_load)
        v = problem.field("v").x.array.reshape(-1, 2)[problem.boundary_dofs("v", T.OUTLET)]
        out[outflow] = (np.abs(v[:, 1]).max(), O.reaction(problem, (T.CYLINDER, T.FLAG)))
    assert out["symmetric"][0] > 0.05 and out["gradient"][0] < 0.005
    assert out["gradient"][1] == pytest.approx(out["symmetric"][1], rel=1e-5)
    with pytest.raises(SceneError, match="inflow.outflow"):
        scene.load("capillary_tube", {"inflow.outflow": "gradient"})
