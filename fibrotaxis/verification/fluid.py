"""Fluid verification problems on rigid walls, shared by tests/test_fluid.py (which asserts) and
scripts/verify_fluid.py (which prints): the Laplace pressure of a free droplet, the relaxation of
a sessile droplet to its contact angle, a flat interface at rest, the capillary tube."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import ufl
from mpi4py import MPI

from fibrotaxis import problem as P, scene as sc
from fibrotaxis.analysis import diagnostics as D
from fibrotaxis.analysis import observables as O
from fibrotaxis.meshes import LayerSpec, build as build_mesh_of
from fibrotaxis.meshes import tags as T
from fibrotaxis.problem.mesh import mesh_spec
from fibrotaxis.parameters import dimensionless
from fibrotaxis.time.stepping import march

#: a cheap glycerol-air set-up (R = 160 µm): a mobility giving Pe ≈ 9, which relaxes contact
#: lines in a few time units; the equilibrium does not depend on Pe
FAST = {"numerics.M": 2e-9, "numerics.dt": 5e-3, "numerics.time_stepping": "fixed"}


def build(name: str, overrides: dict) -> P.Problem:
    return P.build(sc.load(name, overrides))


@dataclass
class Run:
    problem: P.Problem
    mass0: float
    energies: list = field(default_factory=list)
    #: (t, observed value) after every step, when run() is given an observable
    history: list = field(default_factory=list)
    report: object = None

    @property
    def mass_drift(self) -> float:
        return abs(O.mass(self.problem) - self.mass0) / self.mass0

    def change_over(self, span: float) -> float:
        """|observed value at the end − at the end minus span|: is it still moving?"""
        t, value = np.array(self.history).T
        return float(abs(value[-1] - np.interp(t[-1] - span, t, value)))

    @property
    def energy_increase(self) -> float:
        """Largest step-to-step rise of the total energy, relative to the initial energy."""
        e = np.array(self.energies)
        return float(max(np.diff(e).max(), 0.0) / abs(e[0]))


def run(problem: P.Problem, t_end: float, observe=None, distance=None) -> Run:
    """From the scene's initial state (or the phase field of the signed `distance`) to t_end
    (dimensionless), recording mass, energy and observe(problem) if given."""
    P.set_initial_state(problem, distance)
    solver = P.newton_solver(problem)
    out = Run(problem, O.mass(problem), [O.energy(problem)["total"]])

    def record(result, _):
        out.energies.append(O.energy(problem)["total"])
        if observe is not None:
            out.history.append((problem.ga.t, observe(problem)))

    if observe is not None:
        out.history.append((0.0, observe(problem)))
    out.report = march(problem.ga, solver, t_end, P.time_policy(problem), on_step=record,
                       set_time=problem.set_time)
    return out


def _without_wetting(overrides: dict, label: str) -> sc.Scene:
    """The rigid-droplet scene with the overrides and no wetting block (90° walls)."""
    data = sc.apply_overrides(sc.read_raw("rigid_droplet")[0],
                              dict(overrides, **{"scene.physics": ["navier_stokes", "cahn_hilliard"]}))
    data.pop("wetting")
    return sc.Scene(sc.validate(data), label)


def _force(capillary_force):
    return {} if capillary_force is None else {"numerics.capillary_force": capillary_force}


def free_droplet(resolution="coarse", eps=40e-6, capillary_force="korteweg", t_end=8.0,
                 comm=MPI.COMM_WORLD) -> Run:
    """A circular droplet (R = 160 µm) away from every wall, no wetting block."""
    overrides = dict(FAST, **{
        "droplet.y0": 220e-6,
        "geometry.box": [640e-6, 440e-6], "droplet.x0": 320e-6, "numerics.eps": eps,
        "numerics.resolution": resolution}, **_force(capillary_force))
    return run(P.build(_without_wetting(overrides, "free_droplet"), comm), t_end)


def laplace_pressure(r: Run) -> float:
    """(p inside − p outside) / (γ/R): p averaged over r < R/2 and over the box's corners
    (more than R + 3 eps from the centre). 1 for a sharp interface."""
    m = r.problem
    (cap,) = m.meshdata.spec.caps
    x = ufl.SpatialCoordinate(m.mesh)
    dist = ufl.sqrt((x[0] - cap.centre[0]) ** 2 + (x[1] - cap.centre[1]) ** 2)
    p = m.fields.split(m.ga.y_n).p
    inside = ufl.conditional(ufl.lt(dist, 0.5 * cap.radius), 1.0, 0.0)
    outside = ufl.conditional(ufl.gt(dist, cap.radius + 3 * m.dimless.Cn), 1.0, 0.0)
    mean = lambda w: m.integral(p * w) / m.integral(w)  # noqa: E731
    return (mean(inside) - mean(outside)) / m.dimless.Oh**2


def droplet_radius(r: Run) -> float:
    """Radius of the circle fitted to the c = 1/2 contour (a free droplet shrinks by O(Cn):
    part of its mass dissolves into the air, at the chemical potential of its Laplace pressure)."""
    return D.fit_circle(D.level_set_points(r.problem.field("c")))[1]


#: the sessile droplet's relaxation time at the FAST mobility (how it was chosen:
#: docs/verification.md, "Sessile contact angles")
SESSILE_T_END = 8.0


def sessile_angle(theta_deg, resolution="coarse", eps=20e-6, theta0_deg=90.0,
                  t_end=SESSILE_T_END, capillary_force=None) -> tuple[float, Run]:
    """A cap started at theta0 on a rigid wall relaxes to theta (the mesh is refined along the
    caps it relaxes through, geometry.relaxation_caps); its angle (contact_angle) at the end, and
    the run with the angle after every step in its history."""
    problem = build("rigid_droplet", dict(FAST, **{
        "wetting.theta_deg": theta_deg, "droplet.theta0_deg": theta0_deg, "numerics.eps": eps,
        "numerics.resolution": resolution}, **_force(capillary_force)))
    r = run(problem, t_end, observe=contact_angle)
    return r.history[-1][1], r


def contact_angle(problem: P.Problem) -> float:
    """diagnostics.contact_angle of the c = 1/2 contour, the diffuse layer (y < eps) left out."""
    points = D.level_set_points(problem.field("c"))
    return D.contact_angle(points, 0.0, problem.dimless.Cn)[0]


def flat_interface(resolution="coarse", t_end=5.0, capillary_force="potential") -> Run:
    """Liquid below y = 1.25 R, air above, 90° walls (no wetting block), a uniform mesh: an
    exact steady state of the continuous problem."""
    overrides = dict(FAST, **{"numerics.eps": 40e-6, "numerics.resolution": resolution},
                     **_force(capillary_force))
    s = _without_wetting(overrides, "flat_interface")
    d = dimensionless(s)
    spec = mesh_spec(s, d.length)
    uniform = LayerSpec(box=spec.box, solid_thickness=0.0, h_interface=spec.h_interface,
                        h_far=spec.h_interface, band=spec.band, transition=spec.transition)
    problem = P.Problem(s, build_mesh_of(uniform, MPI.COMM_WORLD), d)
    return run(problem, t_end, distance=lambda x: 1.25 - x[1])


@dataclass
class TubeResult:
    Ca: float
    Ca_cl: float
    Ca_tip: float
    times: np.ndarray
    contact_line: np.ndarray
    tip: np.ndarray
    profile: np.ndarray      # final c = 1/2 contour points (x, r), lengths in R_c
    steps: int
    newton: int


def capillary_tube(Ca: float, t_end=None, dt=8e-3, resolution="coarse") -> TubeResult:
    """Air displacing glycerol (paper's Appendix set-up): Ca_cl and Ca_tip are the slopes of the
    contact line's (wall) and the tip's (axis) positions against time, in units γ/η₁ (so they
    are capillary numbers directly), fitted over the second half of the run."""
    problem = build("capillary_tube", {"inflow.Ca": Ca, "numerics.dt": dt,
                                        "numerics.time_stepping": "fixed",
                                        "numerics.resolution": resolution})
    wall = problem.boundary_dofs("c", T.SURFACE)
    axis = problem.boundary_dofs("c", T.AXIS)

    def fronts(p):
        c = p.field("c")
        return D.crossings_along(c, wall)[0], D.crossings_along(c, axis)[0]

    # long enough for the meniscus to travel ~0.8 R_c at the inflow speed Ca
    t_end = t_end if t_end is not None else 0.8 / Ca
    r = run(problem, t_end, observe=fronts)
    h = np.array([(t, *xs) for t, xs in r.history[1:]])     # the steps, not the initial state
    late = h[:, 0] >= h[-1, 0] / 2
    slope = lambda col: float(np.polyfit(h[late, 0], h[late, col], 1)[0])  # noqa: E731
    return TubeResult(Ca=Ca, Ca_cl=slope(1), Ca_tip=slope(2), times=h[:, 0],
                      contact_line=h[:, 1], tip=h[:, 2],
                      profile=D.level_set_points(problem.field("c")), steps=r.report.steps,
                      newton=r.report.newton_iterations)
