"""The fine band that follows the droplet (fibrotaxis.run.remesh): the distance that triggers a
remesh, the mesh refined around interface points, and a run that remeshes as it goes with the
phase field's mass kept and the motion the same as without the remeshes."""

import json

import numpy as np
import pytest
from mpi4py import MPI

from fibrotaxis import meshes, problem as P, scene
from fibrotaxis.problem import mesh as meshing
from fibrotaxis.geometry import Cap
from fibrotaxis.parameters import dimensionless
from fibrotaxis.run.remesh import InterfaceFollower, distance_to_refinement
from fibrotaxis.run.driver import run_scene
from fibrotaxis.time.stepping import attempt, march
from meshtools import COARSE, edges_along

#: coarse Fig. 3 (eps = 40 um, 14k dofs) at fixed 5 ms steps, the CI runs' settings
CHEAP = {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3, "numerics.time_stepping": "fixed",
         "outputs.pictures": False, "numerics.follow_interface": True}


def _circle(cap, n=400):
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cap.centre[0] + cap.radius * np.cos(phi),
                            cap.centre[1] + cap.radius * np.sin(phi)])


def test_distance_to_a_cap_and_to_points():
    """A circle of radius r + d around a cap's centre is d from the cap; a point set shifted by
    s along x is within s of itself shifted back (exactly s where the circle is vertical)."""
    cap = Cap((1.0, 0.5), 0.8)
    spec = meshes.LayerSpec(box=(4.0, 2.0), solid_thickness=0.2, h_interface=0.05, h_far=0.3,
                            band=0.1, transition=0.5, caps=(cap,))
    grown = _circle(Cap(cap.centre, cap.radius + 0.03))
    assert distance_to_refinement(spec, grown) == pytest.approx(np.full(len(grown), 0.03), abs=1e-12)
    points = _circle(cap, 2000)
    follow = meshes.LayerSpec(box=(4.0, 2.0), solid_thickness=0.2, h_interface=0.05, h_far=0.3,
                              band=0.1, transition=0.5, interface=tuple(map(tuple, points)))
    d = distance_to_refinement(follow, points + [0.07, 0.0])
    assert d.max() == pytest.approx(0.07, abs=1e-4) and d.min() < 0.01
    inside = np.array([cap.centre, (cap.centre[0] + 0.5, cap.centre[1])])
    assert np.allclose(distance_to_refinement(spec, inside), [0.8, 0.3])
    filled = meshes.LayerSpec(**{**spec.__dict__, "filled": True})
    assert np.array_equal(distance_to_refinement(filled, inside), [0.0, 0.0])


def test_interface_points_refine_the_mesh_and_add_no_nodes():
    """The coarse Fig. 3 remeshed around its cap moved by 2 eps: the cells along the moved
    circle have edges ~ h (as along the initial cap, test_meshes), and every node of the mesh
    is a cell's (the points handed to gmsh leave no lone nodes)."""
    s = scene.load("fig3", CHEAP)
    d = dimensionless(s)
    cap = meshing.mesh_spec(s, d.length).caps[0]
    moved = Cap((cap.centre[0] + 2 * d.Cn, cap.centre[1]), cap.radius)
    points = _circle(moved)
    spec = meshing.follow_spec(s, d.length, points[points[:, 1] >= 0.0])
    md = meshes.build(spec, MPI.COMM_SELF)
    assert spec.caps == () and spec.droplet_band == pytest.approx(3.0 * d.Cn)
    along = edges_along(md, moved)
    assert 0.85 < along.mean() < 1.2 and np.percentile(along.max(axis=0), 95) < 1.3
    used = np.unique(md.mesh.geometry.dofmap if hasattr(md.mesh.geometry.dofmap, "ravel")
                     else md.mesh.geometry.dofmap.array)
    assert len(used) == md.mesh.geometry.x.shape[0]


def test_a_run_that_remeshes_keeps_mass_and_motion(tmp_path, monkeypatch):
    """Coarse Fig. 3 for 0.05 s with a margin of 0.005 eps: a stress test that remeshes after
    every step (16 times). The phase field's mass holds to 7e-9 (9e-12 without remeshes; each
    remesh restores it, the step after it drifts ~5e-10), the interpolations changed the
    energy by 1.2e-3 of it in all, and the droplet's start-up travel (the left-then-right
    transient of the first 0.05 s, on a mesh that pins at h = eps/2) is 3.1 um to -x against
    4.6 without remeshes: the bound is that remeshing after every step does not reverse or
    double it. The motion over seconds is compared in docs/studies/remeshing.md."""
    s = scene.load("fig3", dict(CHEAP, **{"numerics.remesh_margin": 0.005}))
    remeshed = run_scene(s, tmp_path / "remeshed", t_end_s=0.05, progress=False)
    monkeypatch.setattr(InterfaceFollower, "due", lambda self, problem: False)
    fixed = run_scene(s, tmp_path / "fixed", t_end_s=0.05, progress=False)
    assert fixed["remeshes"] == [] and len(remeshed["remeshes"]) >= 10
    assert remeshed["mass_drift_rel"] < 2e-8
    assert 0.5 < remeshed["travel_um"] / fixed["travel_um"] < 1.5
    assert 0 < abs(remeshed["energy_remeshed_rel"]) < 3e-3
    assert json.loads((tmp_path / "remeshed" / "summary.json").read_text())["remeshes"]
    assert (tmp_path / "remeshed" / "fields-1.xdmf").exists()


@pytest.mark.slow  # 4 min; the fixed-step remesh test above keeps remeshing in the default run
def test_error_controlled_steps_go_on_after_a_remesh(tmp_path):
    """Adaptive steps (tolerance 1e-2) through remeshes: the carried state holds its Dirichlet
    conditions (c = 0 inside the solid), so the step after a remesh changes it by O(Δt) and the
    controller goes on. With the interpolated c there, every attempt after a remesh had an
    error estimate of ~5 tol whatever Δt, and the run stopped at dt_min."""
    s = scene.load("fig3", dict(CHEAP, **{"numerics.time_stepping": "adaptive",
                                          "numerics.time_tolerance": 1e-2,
                                          "numerics.dt": 25e-6, "numerics.remesh_margin": 0.005}))
    summary = run_scene(s, tmp_path, t_end_s=0.01, progress=False)
    assert summary["status"] == "completed" and len(summary["remeshes"]) >= 3
    assert summary["mass_drift_rel"] < 2e-8


def _first_step_errors(relaxation: float) -> list[float]:
    """Coarse Fig. 3 to 0.1 s (error-controlled), remeshed around its interface; the first
    step's error estimate of c (relative to max |c|) at Δt = 2, 0.5 and 0.125 ms."""
    s = scene.load("fig3", dict(CHEAP, **{"numerics.time_stepping": "adaptive",
                                          "numerics.time_tolerance": 1e-2,
                                          "numerics.dt": 25e-6,
                                          "numerics.remesh_relaxation": relaxation,
                                          # full Newton steps, as measured: with the step
                                          # limit (Debian 13) the estimates were 0.028,
                                          # 0.021, 0.016 (without: 0.020, 0.018, 0.015)
                                          "numerics.newton_max_growth": 0.0}))
    old = P.build(s)
    P.set_initial_state(old)
    T = old.dimless.time
    march(old.ga, P.newton_solver(old), 0.1 / T, P.time_policy(old))
    new = InterfaceFollower(old).remesh(old)
    solver, errors = P.newton_solver(new), []
    for dt in (2e-3, 5e-4, 1.25e-4):
        new.ga.set_dt(dt / T)
        new.set_time(new.ga.t + dt / T)
        assert attempt(new.ga, solver).converged
        error, size = new.ga.local_error()[0][new.fields.differential.index("c")]
        errors.append(error / size)
        new.ga.restore()
    return errors


def test_the_carried_phase_field_is_relaxed_so_the_first_step_error_shrinks_with_dt():
    """Carried onto the new mesh, the profile is not that mesh's discrete equilibrium; its
    mesh-scale part relaxes within any step, so without `remesh_relaxation` the first step's
    error estimate of c hardly shrinks with Δt (measured: 0.021, 0.018, 0.015 at 2, 0.5 and
    0.125 ms), and the controller shrank the step until it stopped seeing it (Fig. 3 at
    ε = 40 µm, medium: from 59 to 0.8 ms in 25 redone attempts;
    docs/studies/remeshing.md#the-steps-after-a-remesh). Relaxed for 100 µs first: 0.011, 0.0051, 0.0027."""
    plain, relaxed = _first_step_errors(0.0), _first_step_errors(1e-4)
    assert all(a / b < 1.3 for a, b in zip(plain, plain[1:]))
    assert all(a / b > 1.5 for a, b in zip(relaxed, relaxed[1:]))
    assert relaxed[-1] < 0.3 * plain[-1]
