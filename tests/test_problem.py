"""The problem's composition: fields by name in the blocks' order, the residual as the sum of
the used blocks' terms, and the linear solver its numerics set up (the fieldsplit blocks and
Schur complements against LU; the solver's own parts are tests/test_solve.py's)."""

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI

from fibrotaxis import blocks, problem as P, scene
from fibrotaxis.meshes import tags as T
from fibrotaxis.problem import boundary
from meshtools import COARSE


@pytest.fixture(scope="module")
def fig3():
    return P.build(scene.load("fig3", {**COARSE, "numerics.eps": 40e-6}), MPI.COMM_SELF)


def test_fields_follow_the_blocks(fig3):
    assert fig3.fields.names == ("v", "p", "c", "mu", "u")
    assert fig3.fields.algebraic == (False, True, False, True, False)
    assert fig3.fields.differential == ("v", "c", "u")
    declared = [f.name for name, b in blocks.BLOCKS.items() if fig3.scene.uses(name)
                for f in b.fields]
    # in the blocks' order, a field two blocks declare (the fluid's and the solid's v) once
    assert list(fig3.fields.names) == list(dict.fromkeys(declared)) and declared.count("v") == 2


@pytest.fixture(scope="module")
def p3():
    """The static ridge in P3 (coarse): its mirrored mesh has cells whose edges run against
    their neighbours'."""
    return P.build(scene.load("static_wetting", {**COARSE, "numerics.velocity_degree": 3,
                                                 "numerics.quadrature_degree": 6}), MPI.COMM_SELF)


def test_the_velocity_degree_raises_v_and_u_and_the_pressure_with_them(fig3, p3):
    """numerics.velocity_degree = 3: v and u in P3, p in P2 (Taylor-Hood), c and mu in P1;
    numerics.phase_degree = 2: c and mu in P2; a quadrature too low for the velocity is
    refused before any compute."""
    from fibrotaxis import compat
    phase2 = P.build(scene.load("fig3", {**COARSE, "numerics.eps": 40e-6,
                                         "numerics.phase_degree": 2}), MPI.COMM_SELF)
    for problem, k, m in ((fig3, 2, 1), (p3, 3, 1), (phase2, 2, 2)):
        degrees = {n: compat.element_degree(problem.fields.collapsed(n)[0])
                   for n in problem.fields.names}
        assert degrees == {"v": k, "u": k, "p": k - 1, "c": m, "mu": m}
    assert p3.y.x.array.size > 2 * fig3.y.x.array.size
    with pytest.raises(scene.SceneError,
                       match=r"'numerics\.quadrature_degree' = 4 must be at least 6"):
        scene.load("fig3", {"numerics.velocity_degree": 3})


def _smooth(x):
    """A vector field no P3 space holds, as numpy (for interpolate) and UFL."""
    sin = ufl.sin if isinstance(x, ufl.SpatialCoordinate) else np.sin
    return (x[0] ** 3 + x[1], sin(3 * x[1]) + x[0] * x[1])


def _on_own_space(problem, name):
    f = fem.Function(problem.fields.collapsed(name)[0])
    f.interpolate(lambda x: np.vstack(_smooth(x)))
    return f


def _squared(expr, measure):
    return fem.assemble_scalar(fem.form(ufl.inner(expr, expr) * measure))


def test_the_fields_own_spaces_are_conforming_in_p3(fig3, p3):
    """A P3 field's copy on its own space (`collapsed`, as the guards, the diagnostics and the
    output take it) is the mixed state's field: continuous, and equal to it (dolfinx's own
    collapse keeps the mixed space's edge dofs, and forms on its space see jumps of the
    function's size across the edges whose orientation their cells disagree on); a Dirichlet
    condition with a function on it as value sets that function's trace. Up to degree 2 the
    pairing is dolfinx's."""
    g = ufl.as_vector(_smooth(ufl.SpatialCoordinate(p3.mesh)))
    ds = ufl.Measure("ds", domain=p3.mesh, subdomain_data=p3.meshdata.facet_tags)
    for name in ("v", "u"):
        V, dofs = p3.fields.collapsed(name)
        y = fem.Function(p3.fields.W)
        y.x.array[dofs] = _on_own_space(p3, name).x.array
        part = p3.fields.split(y)[name]
        assert _squared(ufl.jump(part), ufl.dS) < 1e-20
        assert _squared(part - g, ufl.dx) < 1e-8 * _squared(g, ufl.dx)
        copy = fem.Function(V)
        copy.x.array[:] = y.x.array[dofs]
        assert _squared(ufl.jump(copy), ufl.dS) < 1e-20
        assert _squared(copy - part, ufl.dx) < 1e-20
    y = fem.Function(p3.fields.W)
    fem.set_bc(y.x.array, [boundary.dirichlet(p3, "v", T.FLUID_TOP, _on_own_space(p3, "v"))])
    trace = p3.fields.split(y)["v"] - g
    assert _squared(trace, ds(T.FLUID_TOP)) < 1e-8 * _squared(g, ds(T.FLUID_TOP))
    for name in fig3.fields.names:
        assert np.array_equal(fig3.fields.collapsed(name)[1], fig3.fields.sub(name).collapse()[1])


def test_named_values_refuse_unknown_fields(fig3):
    Y = fig3.fields.split(fig3.y)
    assert set(Y) == {"v", "p", "c", "mu", "u"} and Y.c is Y["c"]
    with pytest.raises(AttributeError, match="no field 'T'.*v, p, c, mu, u"):
        Y.T


def _start_up(overrides=None):
    """The coarse Fig. 3 (eps = 40 um) after its first 4 fixed-step start-up steps (0.2 ms):
    the end state and the solver."""
    from fibrotaxis.time.stepping import march
    s = scene.load("fig3", {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3,
                            "numerics.time_stepping": "fixed", **(overrides or {})})
    p = P.build(s, MPI.COMM_SELF)
    P.set_initial_state(p)
    solver = P.newton_solver(p)
    march(p.ga, solver, 4 * 5e-5 / p.dimless.time, P.time_policy(p))
    return p.y.x.array.copy(), solver


@pytest.fixture(scope="module")
def lu_start_up():
    return _start_up()[0]


def _same_end(end, reference):
    """The same state to the Newton tolerance."""
    return np.abs(end - reference).max() < 1e-5 * np.abs(reference).max()


def _gmres_per_newton(solver):
    """GMRES iterations per Newton iteration of the last Newton solve."""
    return solver.snes.getLinearSolveIterations() / solver.snes.getIterationNumber()


def test_the_fieldsplit_solver_gives_the_lu_solution(lu_start_up):
    """GMRES with the block preconditioner over the default blocks (fluid and solid [v, p, u],
    the phase field [c, mu]; each by LU) ends the coarse Fig. 3 start-up where LU does, to
    the Newton tolerance; each block is a named sub-solver, and GMRES iterates (the blocks'
    coupling is not in the preconditioner), but few times (measured: 4 per Newton iteration
    in the last step at the default GMRES rtol 1e-6, 6-16 at 1e-10)."""
    end, solver = _start_up({"numerics.linear_solver": "fieldsplit"})
    pc = solver.snes.getKSP().getPC()
    assert pc.getType() == "fieldsplit"
    assert [k.getOptionsPrefix() for k in pc.getFieldSplitSubKSP()] == \
        [f"fibrotaxis_fieldsplit_{b}_" for b in ("v_p_u", "c_mu")]
    assert 2 < _gmres_per_newton(solver) < 12
    assert _same_end(end, lu_start_up)


def test_the_phase_field_by_algebraic_multigrid_gives_the_lu_solution(lu_start_up):
    """numerics.fieldsplit_schur = [["c", "mu"]]: the phase-field block as the Schur complement
    of mu in c, each by one BoomerAMG cycle, no LU; the same start-up end as LU to the Newton
    tolerance, with more GMRES iterations than the exact block (measured: 9 per Newton
    iteration in the last step, against 4; with the full factorisation at rtol 1e-10 on the
    first 8 steps 14, 16, 20 on the coarse, medium, fine mesh, against about 10)."""
    end, solver = _start_up({"numerics.linear_solver": "fieldsplit",
                             "numerics.fieldsplit_schur": [["c", "mu"]]})
    block = solver.snes.getKSP().getPC().getFieldSplitSubKSP()[1].getPC()
    assert block.getType() == "fieldsplit"
    assert [k.getPC().getType() for k in block.getFieldSplitSubKSP()] == ["hypre", "hypre"]
    assert 4 < _gmres_per_newton(solver) < 30
    assert _same_end(end, lu_start_up)


def test_the_pressure_by_its_schur_complement_gives_the_lu_solution(lu_start_up):
    """numerics.fieldsplit_schur = [[["v", "u"], ["p"]]]: the fluid-solid block as the
    pressure's Schur complement, preconditioned by the pressure mass weighted by 1/eta and
    the pressure Laplacian (one BoomerAMG cycle each) and the exact constant mode; the same
    start-up end as LU to the Newton tolerance. Measured: 14.5 GMRES iterations per Newton
    iteration in the last step (4 with the block by LU)."""
    end, solver = _start_up({"numerics.linear_solver": "fieldsplit",
                             "numerics.fieldsplit_schur": [[["v", "u"], ["p"]]]})
    block = solver.snes.getKSP().getPC().getFieldSplitSubKSP()[0].getPC()
    assert block.getType() == "fieldsplit"
    a00, complement = block.getFieldSplitSubKSP()
    assert a00.getOptionsPrefix() == "fibrotaxis_fieldsplit_v_p_u_fieldsplit_v_u_"
    # still ours after several Jacobians (PETSc's options would make it BoomerAMG on A11)
    assert complement.getPC().getType() == "python"
    # no empty row where the solid pins p: an empty row corrupts BoomerAMG's set-up
    for A in solver.complements.by_block["v_p_u"].getPythonContext().matrices:
        assert np.abs(A.getDiagonal().array).min() > 0
    assert 5 < _gmres_per_newton(solver) < 40
    assert _same_end(end, lu_start_up)


def test_the_velocity_by_its_schur_complement_gives_the_lu_solution(lu_start_up):
    """[[["v", "u"], ["p"]], [["u"], ["v"]]]: no LU in the fluid-solid block. The pressure's
    complement as above; [v, u] as the velocity's complement, u eliminated first, preconditioned
    by the Jacobian's velocity block plus the solid's stiffness (alpha_f/kappa) K (the solid
    block's approximation) by one nodal BoomerAMG cycle, u by another. The same start-up end as
    LU to the Newton tolerance. Measured: 26 GMRES iterations per Newton iteration in the
    last step (lower factorisations; over the 4 steps with full ones 18, 36 with the
    components coarsened apart, 125 with PETSc's selfp in place of the stiffness)."""
    end, solver = _start_up({"numerics.linear_solver": "fieldsplit",
                             "numerics.fieldsplit_schur": [[["v", "u"], ["p"]], [["u"], ["v"]]]})
    a00 = solver.snes.getKSP().getPC().getFieldSplitSubKSP()[0].getPC().getFieldSplitSubKSP()[0]
    u_solve, complement = a00.getPC().getFieldSplitSubKSP()
    assert u_solve.getPC().getType() == complement.getPC().getType() == "hypre"
    ours = solver.complements.by_block["v_u"]
    assert complement.getOperators()[1].handle == ours.handle and ours.getBlockSize() == 2
    assert _gmres_per_newton(solver) < 60
    assert _same_end(end, lu_start_up)


def test_a_group_of_a_schur_split_may_be_split_again():
    """[[["v", "u"], ["p"]], [["u"], ["v"]]]: the group [v, u] of the pressure's split is split
    again (named as that group), each field by BoomerAMG, the pressure's complement by the
    sum of inverses, the velocity's by its added stiffness; the order of an entry's fields
    does not matter for finding its block."""
    from fibrotaxis.blocks import Complement
    from fibrotaxis.problem import newton_options
    complements = {"p": Complement((), after=("v",)),
                   "v": Complement((None,), after=("u",), kind="added")}
    s = scene.load("fig3", {"numerics.linear_solver": "fieldsplit",
                            "numerics.fieldsplit_schur": [[["v", "u"], ["p"]], [["u"], ["v"]],
                                                          ["mu", "c"]]})
    options = newton_options(s, complements)
    assert options.fieldsplit_schur == {"v_p_u": (["v", "u"], ["p"]),
                                        "v_u": (["u"], ["v"]), "c_mu": (["mu"], ["c"])}
    assert options.fieldsplit_user == {"v_p_u": "inverses", "v_u": "added"}
    petsc = options.petsc
    outer, inner = "fieldsplit_v_p_u_", "fieldsplit_v_p_u_fieldsplit_v_u_"
    assert petsc[outer + "fieldsplit_p_pc_type"] == "python"
    for prefix in (outer, inner):                   # ours, not PETSc's A11 - A10 diag(A00)^-1 A01
        assert prefix + "pc_fieldsplit_schur_precondition" not in petsc
    assert petsc[inner + "pc_fieldsplit_type"] == "schur"
    assert petsc[inner + "fieldsplit_u_pc_type"] == petsc[inner + "fieldsplit_v_pc_type"] == "hypre"
    assert petsc[inner + "fieldsplit_v_pc_hypre_boomeramg_nodal_coarsen"] == 6   # a vector
    assert petsc["fieldsplit_c_mu_fieldsplit_mu_pc_type"] == "hypre"
    assert "fieldsplit_c_mu_fieldsplit_mu_pc_hypre_boomeramg_nodal_coarsen" not in petsc
    assert petsc["fieldsplit_c_mu_pc_fieldsplit_schur_precondition"] == "selfp"


@pytest.mark.parametrize("name, coarsening", [("fig3", "falgout"), ("fig2_3d", "hmis")])
def test_every_boomeramg_gets_the_coarsening_of_its_dimension(name, coarsening):
    """numerics.amg_coarsening = "auto": HMIS (hypre's advice for 3D) on every BoomerAMG of a
    3D scene, the inverses of the pressure's complement included (under their shared
    prefix), hypre's default in 2D; a scene's own choice wins."""
    from fibrotaxis.blocks import Complement
    from fibrotaxis.problem import newton_options
    from fibrotaxis.solve import AMG_COARSENING
    complements = {"p": Complement((), after=("v",))}
    keys = {"numerics.linear_solver": "fieldsplit",
            "numerics.fieldsplit_schur": [[["v", "u"], ["p"]], [["u"], ["v"]], ["c", "mu"]]}
    for choice, expected in (("auto", coarsening), ("falgout", "falgout"), ("hmis", "hmis")):
        petsc = newton_options(scene.load(name, {**keys, "numerics.amg_coarsening": choice}),
                               complements).petsc
        hypre = [k[:-len("pc_type")] for k, v in petsc.items() if v == "hypre"]
        assert len(hypre) == 4
        prefixes = hypre + ["fieldsplit_v_p_u_fieldsplit_p_inverse_"]
        for prefix in prefixes:
            assert {k: petsc.get(prefix + k) for k in AMG_COARSENING["hmis"]} == {
                k: AMG_COARSENING[expected].get(k) for k in AMG_COARSENING["hmis"]}, prefix


def test_an_approximation_serves_only_the_split_it_assumes():
    """The velocity's complement is approximated with u eliminated first: where p is
    eliminated instead ([v, p] split as p then v) PETSc's selfp is used."""
    from fibrotaxis.blocks import Complement
    from fibrotaxis.problem import newton_options
    s = scene.load("fig3", {"numerics.linear_solver": "fieldsplit",
                            "numerics.fieldsplit_schur": [[["v", "p"], ["u"]], [["p"], ["v"]]]})
    options = newton_options(s, {"v": Complement((None,), after=("u",), kind="added")})
    assert options.fieldsplit_schur["v_p"] == (["p"], ["v"]) and options.fieldsplit_user == {}
    assert options.petsc["fieldsplit_v_p_u_fieldsplit_v_p_pc_fieldsplit_schur_precondition"] == "selfp"


@pytest.mark.parametrize("pairs, message", [
    ([["c"]], "with two fields"), ([["c", "c"]], "with two fields"),
    ([["v", "p"]], "with two fields"), ([[["v"], ["p"]]], "in two groups"),
    ([[["v", "u"], ["p", "u"]]], "in two groups"), ([[["v", "u", "p"], []]], "in two groups"),
])
def test_a_schur_block_must_be_a_fieldsplit_block_of_two_fields(pairs, message):
    with pytest.raises(scene.SceneError, match="numerics.fieldsplit_schur.*" + message):
        scene.load("fig3", {"numerics.linear_solver": "fieldsplit",
                            "numerics.fieldsplit_schur": pairs})
    with pytest.raises(scene.SceneError, match="set it to 'fieldsplit'"):
        scene.load("fig3", {"numerics.fieldsplit_schur": [["c", "mu"]]})
    # none: LU in a scene that splits (fig2_3d)
    assert scene.load("fig2_3d", {"numerics.linear_solver": "lu",
                                  "numerics.fieldsplit_schur": []})["numerics"]["linear_solver"] == "lu"


@pytest.mark.parametrize("groups, message", [
    ([["v", "p"], ["c", "mu"]], "missing \\['u'\\]"),
    ([["v", "p", "u"], ["c", "mu"], ["u"]], "twice \\['u'\\]"),
    ([["v", "p"], ["c", "mu"], ["u", "T"]], "unknown \\['T'\\]"),
    ([], "must be a list of non-empty lists"),
])
def test_fieldsplit_blocks_must_partition_the_fields(groups, message):
    with pytest.raises(scene.SceneError, match="numerics.fieldsplit.*" + message):
        scene.load("fig3", {"numerics.linear_solver": "fieldsplit", "numerics.fieldsplit": groups})
    with pytest.raises(scene.SceneError, match="set it to 'fieldsplit'"):
        scene.load("fig3", {"numerics.fieldsplit": [["v", "p"], ["c", "mu"], ["u"]]})


def test_the_residual_has_one_term_per_used_block(fig3):
    """Leaving out a block leaves out its term: without wetting the residual has fewer
    integrals on the interface, and the same cell integrals."""
    data = scene.apply_overrides(scene.read_raw("fig3")[0], {**COARSE, "numerics.eps": 40e-6})
    data["scene"]["physics"].remove("wetting")
    data.pop("wetting")
    without = P.build(scene.Scene(scene.validate(data), "fig3 without wetting"), MPI.COMM_SELF)
    kinds = lambda F: [i.integral_type() for i in F.integrals()]  # noqa: E731
    full, less = kinds(fig3.residual), kinds(without.residual)
    assert full.count("cell") == less.count("cell")
    assert full.count("interior_facet") == less.count("interior_facet") + 1


def test_reusing_the_factorisation_keeps_the_trajectory():
    """numerics.newton_reuse_lu = 4 (GMRES on the current Jacobian with the last LU, rebuilt
    after a solve of more than 4 GMRES iterations): the coarse Fig. 3 start-up (its first 0.4 ms)
    ends at the same state to the Newton tolerance with fewer factorisations (measured over the
    first 50 ms: 34 instead of 72, x_c equal to 1e-6 µm)."""
    from fibrotaxis.analysis import observables as O
    from fibrotaxis.time.stepping import march
    ends = {}
    for reuse in (0, 4):
        s = scene.load("fig3", {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3,
                                "numerics.time_stepping": "fixed",
                                "numerics.newton_reuse_lu": reuse})
        p = P.build(s, MPI.COMM_SELF)
        P.set_initial_state(p)
        solver = P.newton_solver(p)
        march(p.ga, solver, 8 * 5e-5 / p.dimless.time, P.time_policy(p))
        ends[reuse] = (O.centroid(p)[0] * p.dimless.length * 1e6, solver.factorisations,
                       p.ga.t)
    (x0, lu0, t0), (x4, lu4, t4) = ends[0], ends[4]
    assert t0 == t4 and abs(x4 - x0) < 0.01 and lu4 < 0.8 * lu0


def test_a_field_two_blocks_declare_must_be_declared_alike():
    from fibrotaxis.problem.problem import _union
    v2, v1 = blocks.Field("v", "Lagrange", 2, True, False), blocks.Field("v", "Lagrange", 1, True, False)
    assert _union([v2, blocks.Field("p", "Lagrange", 1, False, True), v2])[-1].name == "p"
    with pytest.raises(ValueError, match="blocks declare field 'v' differently"):
        _union([v2, v1])
