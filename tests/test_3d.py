"""The 3D layer (Fig. 2's geometry) at a tiny setting: its mesh mirrored about the droplet's
symmetry plane, the half domain that keeps only one side of it, and a few coupled steps on the half
domain (ε = 50 µm, h = ε/2, 28k dofs: the model's 3D forms run, conserve mass and pull the
ridges up; nothing here is resolved)."""

import csv

import numpy as np
import pytest

from fibrotaxis import scene
from fibrotaxis.meshes import tags as T
from fibrotaxis.problem import build
from fibrotaxis.run.driver import run_scene
from fibrotaxis.scene import SceneError
from meshtools import TINY_3D as TINY, is_mirror_image


def _tiny(**overrides):
    return scene.load("fig2_3d", dict(TINY, **overrides))


def _volume(mesh) -> float:
    import ufl
    from dolfinx import fem
    return mesh.comm.allreduce(fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=mesh))))


@pytest.fixture(scope="module")
def full():
    return build(_tiny())


@pytest.fixture(scope="module")
def half():
    return build(_tiny(**{"geometry.half_domain": True}))


@pytest.fixture(scope="module")
def unrelaxed():
    """The half domain without the scene's initial relaxation of the phase field."""
    return build(_tiny(**{"geometry.half_domain": True, "numerics.initial_relaxation": 0.0}))


def test_the_half_domain_is_the_near_half_of_the_box(full, half):
    """Half the volume; the mid-plane z = box[2]/2 is the half domain's MIDPLANE boundary and
    an inner (untagged) plane of the whole box's mesh, with nodes on it in both."""
    box = full.meshdata.spec.box
    assert _volume(half.mesh) == pytest.approx(_volume(full.mesh) / 2, rel=1e-10)
    assert half.mesh.geometry.x[:, 2].max() == pytest.approx(box[2] / 2, rel=1e-12)
    for problem, tagged in ((half, True), (full, False)):
        ft = problem.meshdata.facet_tags
        mid = ft.indices[ft.values == T.MIDPLANE]
        assert (len(mid) > 0) == tagged
        on = np.isclose(problem.mesh.geometry.x[:, 2], box[2] / 2, atol=1e-12)
        assert on.sum() > 20
    cells = [p.mesh.topology.index_map(3).size_global for p in (half, full)]
    assert 0.4 < cells[0] / cells[1] < 0.6


def test_the_whole_box_is_its_own_mirror_image_about_the_mid_plane(full):
    """Node for node and cell for cell, so that the symmetric scene's discrete solution is
    symmetric too; the check can fail: the box is not symmetric about x = box[0]/2."""
    box = full.meshdata.spec.box
    assert is_mirror_image(full.mesh, 2, box[2])
    assert not is_mirror_image(full.mesh, 0, box[0])


def test_the_half_domain_holds_the_normal_velocity_and_displacement_on_the_mid_plane(half):
    for name in ("v", "u"):
        dofs = half.boundary_dofs(name, T.MIDPLANE)
        held = [bc for bc in half.bcs if np.isin(bc.dof_indices()[0], np.asarray(
            half.fields.sub(name).sub(2).collapse()[1])[dofs]).any()]
        assert len(dofs) > 0 and held, name


def test_the_half_domain_is_refused_where_the_scene_is_not_mirror_symmetric():
    with pytest.raises(SceneError, match="needs a 3D layer box"):
        scene.load("fig3", {"geometry.half_domain": True})

    def fibers_along(direction):
        data = scene.apply_overrides(scene.read_raw("fig2_3d")[0], dict(
            TINY, **{"geometry.half_domain": True, "fibers.direction": direction}))
        del data["fibers"]["beta_deg"]
        return scene.validate(data)

    with pytest.raises(SceneError, match="neither in the x-y plane nor along z"):
        fibers_along([0.6, 0.0, 0.8])
    fibers_along([0.0, 0.0, 1.0])  # along z: symmetric about the plane


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("half3d")
    summary = run_scene(_tiny(**{"geometry.half_domain": True}), out, 7e-5, progress=False)
    with open(out / "timeseries.csv") as f:
        return out, summary, list(csv.DictReader(f))


def test_a_few_3d_steps_conserve_mass_and_raise_the_left_ridge(run):
    """Three start-up steps (10, 20, 40 µs): completed with mass conserved to the Newton
    tolerance and the free energy falling; on the mid-plane section the contact lines are
    found, the apparent angles equal (the start is mirror symmetric in x, 121.4° both, to
    0.05°), and the fibers (β = 60°) raise the left triple line (0.28 µm against −0.18 µm
    on the right), Fig. 2's asymmetry; the droplet has barely moved (< 1 µm of its 130 µm)."""
    out, summary, rows = run
    assert summary["status"] == "completed" and summary["steps"] == 3
    assert summary["mass_drift_rel"] < 1e-8 and summary["energy_increase_max"] < 1e-9
    last = rows[-1]
    assert float(last["alpha_L_deg"]) == pytest.approx(float(last["alpha_R_deg"]), abs=0.5)
    assert float(last["uy_L_um"]) > 0.1 and float(last["uy_L_um"]) > float(last["uy_R_um"]) + 0.2
    assert abs(float(last["x_c_um"]) - 130.0) < 1.0
    for name in ("droplet.png", "history.png", "final.png", "fields.xdmf", "droplet.csv"):
        assert (out / name).stat().st_size > 0, name


@pytest.mark.slow
def test_the_half_domain_gives_the_whole_box_s_solution(run, tmp_path):
    """The whole box (51k dofs, mirrored mesh) over the same three steps: its numbers are the
    half domain's to the Newton tolerance (measured over 2 ms: 9 digits, energy 2× the half's
    to 2e-10), so the symmetry conditions are right and the whole box's solution symmetric."""
    summary = run_scene(_tiny(**{"outputs.fields": False, "outputs.pictures": False}),
                        tmp_path, 7e-5, progress=False)
    with open(tmp_path / "timeseries.csv") as f:
        whole = list(csv.DictReader(f))[-1]
    half = run[2][-1]
    for key in ("x_c_um", "uy_L_um", "uy_R_um", "alpha_L_deg", "alpha_R_deg"):
        assert float(whole[key]) == pytest.approx(float(half[key]), rel=1e-6), key
    assert float(whole["energy"]) == pytest.approx(2 * float(half["energy"]), rel=1e-8)
    assert summary["newton_iterations"] == run[1]["newton_iterations"]


def _initial_residual(problem):
    """The residual's vector at the problem's initial state (at rest), conditions applied: its
    c rows are then the phase field's diffusion ∫ (1/Pe) ∇μ·∇r alone."""
    from dolfinx import fem
    from dolfinx.fem import petsc as fp
    from fibrotaxis import compat
    from fibrotaxis.problem import set_initial_state
    set_initial_state(problem)
    F = fem.form(problem.residual, **compat.jit_kwargs(problem.form_options))
    b = fp.create_vector(F)
    fp.assemble_vector(b, F)
    fp.set_bc(b, problem.bcs, compat.petsc_vec(problem.y), -1.0)
    return b.array


def test_the_initial_chemical_potential_solves_the_residuals_mu_equation(unrelaxed):
    """μ₀ from c₀ is the residual's own: its μ rows vanish at the initial state (to round-off),
    on the wetted surface too. (It once carried a ∫_solid μ s term the residual does not have,
    which left 1e-2 there.)"""
    r = _initial_residual(unrelaxed)
    mu = np.abs(r[unrelaxed.fields.collapsed("mu")[1]])
    c = np.abs(r[unrelaxed.fields.collapsed("c")[1]])
    assert mu.max() < 1e-10 * c.max() and c.max() > 1e-3


def _initial_rates(problem):
    """(largest |c row| of the initial residual, ∫_fluid c, ∫_fluid x c)."""
    import ufl
    from dolfinx import fem
    r = _initial_residual(problem)
    V, dofs = problem.fields.collapsed("c")
    c = fem.Function(V)
    c.x.array[:] = problem.ga.y_n.x.array[dofs]
    fluid = problem.dx(T.FLUID)
    moments = [fem.assemble_scalar(fem.form(q * fluid))
               for q in (c, c * ufl.SpatialCoordinate(problem.mesh)[0])]
    return np.abs(r[dofs]).max(), *moments


def test_the_initial_relaxation_damps_the_fast_phase_field_modes_and_keeps_the_mass(unrelaxed, half):
    """The interpolated profile's mesh-scale part relaxes in microseconds under the phase field
    alone: on Fig. 2's coarse 3D mesh the first step's change of c went as Δt^0.6-0.9 and the
    error control needed 1 µs steps (docs/studies/3d.md). `numerics.initial_relaxation` relaxes it
    before the first step: the initial diffusion rate falls (12.7x here, 30x for Fig. 2's first
    step), with the mass kept to round-off and the droplet where it was."""
    assert half.scene["numerics"]["initial_relaxation"] == 1e-4   # the scene's
    (rate0, mass0, moment0), (rate, mass, moment) = map(_initial_rates, (unrelaxed, half))
    assert rate < rate0 / 5
    assert mass == pytest.approx(mass0, rel=1e-12)
    assert abs(moment / mass - moment0 / mass0) < 1e-4  # the centroid's x in R (5e-6)


def test_an_initial_relaxation_needs_a_phase_field():
    with pytest.raises(SceneError, match="'numerics.initial_relaxation' = 0.001 relaxes"):
        scene.load("turek_hron_csm1", {"numerics.initial_relaxation": 1e-3})
