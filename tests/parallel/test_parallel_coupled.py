"""Under mpirun -n 2: the coupled run gives the serial numbers (1e-8 relative), also when it
remeshes as it goes, and in 3D."""

import csv
import tempfile

import pytest
from mpi4py import MPI

from fibrotaxis import scene
from fibrotaxis.run.driver import run_scene
from meshtools import COARSE, TINY_3D

pytestmark = pytest.mark.skipif(MPI.COMM_WORLD.size < 2, reason="needs mpirun -n 2 or more")


#: Newton converged far below the differences the tests allow
TIGHT = {"outputs.fields": False, "outputs.pictures": False, "numerics.newton_rtol": 1e-10,
         "numerics.newton_atol": 1e-11, "numerics.newton_stol": 0.0}
FIG3 = {**COARSE, "numerics.eps": 40e-6, "numerics.dt": 5e-3, "numerics.time_stepping": "fixed"}


def _last_row(comm, add=(), name="fig3", t_end=7.5e-4, **overrides):
    out = comm.bcast(tempfile.mkdtemp(prefix="fibrotaxis-par-") if comm.rank == 0 else None, root=0)
    base = FIG3 if name == "fig3" else TINY_3D
    s = scene.load(name, {**base, **TIGHT, **overrides}, add=add)
    summary = run_scene(s, out, t_end, comm=comm, progress=False)
    comm.barrier()
    with open(f"{out}/timeseries.csv") as f:
        return summary, {k: float(v) for k, v in list(csv.DictReader(f))[-1].items()}


@pytest.mark.parametrize("add, overrides", [
    ((), {}), (("surface_stress",), {"surface_stress.gamma_sv": 0.023}),
    ((), {"numerics.linear_solver": "fieldsplit"}),
    ((), {"numerics.linear_solver": "fieldsplit", "numerics.fieldsplit_schur": [
        [["v", "u"], ["p"]], [["u"], ["v"]], ["c", "mu"]]})])
def test_coupled_run_same_on_two_ranks_as_in_serial(add, overrides):
    """The paper's model; with the solid's surface stress (an interface-facet term); with the
    block preconditioner (its blocks' index sets are per rank), and with no LU at all: every
    block split again (index sets in the block's own numbering, a vector field's with its
    components as block size) down to single fields solved by AMG, the pressure's and the
    velocity's complements by their approximations (matrices and constant mode per rank)."""
    par_summary, par = _last_row(MPI.COMM_WORLD, add, **overrides)
    ser_summary, ser = _last_row(MPI.COMM_SELF, add, **overrides)
    for key in ("x_c_um", "uy_L_um", "uy_R_um", "alpha_L_deg", "alpha_R_deg", "energy"):
        assert par[key] == pytest.approx(ser[key], rel=1e-8), key
    assert par_summary["newton_iterations"] == ser_summary["newton_iterations"]


def test_a_run_that_remeshes_is_the_same_on_two_ranks():
    """A margin of 0.005 eps: a remesh after every step (gmsh on rank 0, the state carried
    across ranks)."""
    follow = {"numerics.follow_interface": True, "numerics.remesh_margin": 0.005}
    par_summary, par = _last_row(MPI.COMM_WORLD, **follow)
    ser_summary, ser = _last_row(MPI.COMM_SELF, **follow)
    assert len(par_summary["remeshes"]) == len(ser_summary["remeshes"]) >= 3
    for key in ("x_c_um", "uy_L_um", "uy_R_um", "energy"):
        assert par[key] == pytest.approx(ser[key], rel=1e-8), key


def test_the_3d_half_domain_is_the_same_on_two_ranks():
    """Two start-up steps of the tiny 3D scene on its half domain (28k dofs)."""
    half = {"geometry.half_domain": True}
    par_summary, par = _last_row(MPI.COMM_WORLD, name="fig2_3d", t_end=3e-5, **half)
    ser_summary, ser = _last_row(MPI.COMM_SELF, name="fig2_3d", t_end=3e-5, **half)
    for key in ("x_c_um", "uy_L_um", "uy_R_um", "energy"):
        assert par[key] == pytest.approx(ser[key], rel=1e-8), key
    assert par_summary["newton_iterations"] == ser_summary["newton_iterations"]
