"""Recorders: after every accepted step, measure the problem's state into one row (a dict keyed
by the column names); at the end, a summary. They measure; `fibrotaxis.run.output` writes."""

from __future__ import annotations

import copy
import re
import time

import numpy as np
from dolfinx import fem

from fibrotaxis import compat
from fibrotaxis.analysis import diagnostics as D
from fibrotaxis.analysis import observables as O
from fibrotaxis.meshes import tags as T

__all__ = ["DropletRecorder", "ChannelRecorder", "DROPLET_COLUMNS", "CHANNEL_COLUMNS",
           "mean_velocity", "recorder_for"]

#: the columns of a droplet scene's timeseries.csv (docs/outputs.md)
#: the ridge tips' columns of a droplet scene (DropletRecorder.tip_columns)
TIP_COLUMNS = ("fiber_strain_L", "fiber_strain_R", "grad_u_L", "grad_u_R")
DROPLET_COLUMNS = ["t_s", "x_c_um", "v_um_per_s", "alpha_L_deg", "alpha_R_deg", "uy_L_um",
                   "uy_R_um", *TIP_COLUMNS, "liquid_volume_rel", "energy", "dissipation_per_s",
                   "wall_source_per_s", "dt_s", "newton_its", "wall_s", "err_est", "rejected",
                   "newton_its_rejected"]
#: the columns of the Turek–Hron channel's timeseries.csv
CHANNEL_COLUMNS = ["t_s", "load", "ux_A_m", "uy_A_m", "drag_N_per_m", "lift_N_per_m", "dt_s",
                   "newton_its", "wall_s", "err_est", "rejected", "newton_its_rejected"]
#: how the channel's forces are evaluated (written to summary.json)
FORCE_METHOD = ("consistent reaction: minus the fluid momentum residual tested with the unit "
                "vector at the velocity nodes of the cylinder and the flag interface (0 elsewhere)")
NAN = float("nan")


class _Recorder:
    """Rows, counts and time errors common to every scene."""

    columns: list[str] = []

    def __init__(self, problem):
        self.problem = problem
        self.d = problem.dimless
        self.rows: list[dict] = []
        self.t0_wall = time.perf_counter()
        self.steps = self.newton_iterations = self.rejected = 0
        #: Newton iterations of the attempts redone (the cost the accepted ones do not show)
        self.newton_iterations_rejected = 0
        self.time_errors = []        # accepted steps' err (relative to the tolerance)
        #: attempts redone, by reason (its numbers as #): what cut the steps
        self.rejections_by_reason: dict[str, int] = {}

    #: attributes that hold the problem or its mesh: rebuilt, not part of the state
    _BOUND = ("problem", "d", "surface_c", "surface_u", "P1v", "tips")

    def state(self) -> dict:
        """The rows, counters and accumulated budgets (copies; for a checkpoint), the wall
        clock as the time elapsed so far."""
        out = {k: copy.deepcopy(v) for k, v in vars(self).items()
               if k not in self._BOUND and k != "t0_wall"}
        out["wall_elapsed"] = self.wall()
        return out

    def set_state(self, state: dict) -> None:
        """Go on from `state()` (the problem bound is this recorder's own)."""
        state = copy.deepcopy(state)
        self.t0_wall = time.perf_counter() - state.pop("wall_elapsed")
        vars(self).update(state)

    def wall(self) -> float:
        """Wall time since the run started (restarts: the segments' sum) [s]."""
        return time.perf_counter() - self.t0_wall

    def redone(self, why: str) -> None:
        """Count an attempt redone (`stepping.march`'s on_reject) under its reason's kind."""
        kind = re.sub(r"[-+]?\d+(\.\d*)?(e[-+]?\d+)?", "#", why)
        self.rejections_by_reason[kind] = self.rejections_by_reason.get(kind, 0) + 1

    def _append(self, row: dict, result, step) -> dict:
        row.update(dt_s=step.dt * self.d.time, newton_its=result.iterations,
                   wall_s=self.wall(), err_est=step.error,
                   rejected=step.rejections, newton_its_rejected=step.rejected_iterations)
        self.steps += 1
        self.newton_iterations += result.iterations
        self.rejected += step.rejections
        self.newton_iterations_rejected += step.rejected_iterations
        self.time_errors.append(step.error)
        self.rows.append(row)
        return row

    def error(self, policy) -> dict:
        """What the run can say about its own time accuracy."""
        adaptive = policy is not None and policy.adaptive
        return {"time_stepping": "steady" if policy is None else
                ("adaptive" if adaptive else "fixed"),
                "time_tolerance": policy.tol if adaptive else None,
                # Σ local errors: a worst-case bound on the accumulated relative time error
                "time_error_estimate": float(np.nansum(self.time_errors) * policy.tol)
                if adaptive else None}


class DropletRecorder(_Recorder):
    """A droplet's position, velocity, apparent angles, ridges and energy law after every step;
    the surface profile at the field-output times."""

    columns = DROPLET_COLUMNS

    def __init__(self, problem):
        super().__init__(problem)
        self.L_um = self.d.length * 1e6
        self.mass0 = O.mass(problem)
        self.volume0 = O.liquid_volume(problem)
        self.x0_um = O.centroid(problem)[0] * self.L_um
        self.energy0 = O.energy(problem)["total"]
        self.energy_prev, self.energy_rise = self.energy0, 0.0
        #: the energy the remeshes' interpolations changed, kept out of the energy law
        self.energy_remeshed = 0.0
        self.deformable = problem.scene.uses("solid")
        self.y_surface = problem.meshdata.spec.solid_thickness
        self._bind(problem)
        self.contact_x = []          # reference x of the last contact lines found
        #: (t [s], E, D, S [per s]) at the initial state and after every step (energy budget)
        self.energy_law = [self._energy_law(problem.ga.t, self.energy0)]

    def set_state(self, state: dict) -> None:
        super().set_state(state)
        if "volume0" not in state:   # a checkpoint older than the column: no V(0) to divide by
            self.volume0 = NAN

    def _bind(self, problem) -> None:
        """What the recorder keeps of the problem's mesh."""
        self.problem = problem
        # in 3D the droplet's section by its symmetry plane z = box[2]/2, through mesh nodes
        box = problem.meshdata.spec.box
        self.plane = (2, box[2] / 2) if len(box) == 3 else None
        self.surface_c = self._section("c")
        self.surface_u = self._section("u") if self.deformable else None
        self.P1v = compat.function_space(problem.mesh, "Lagrange", 1, (problem.mesh.geometry.dim,))
        self.tips = None
        if self.deformable and self.plane is None:
            md = problem.meshdata
            self.tips = D.RidgeTips(problem.fields.collapsed("u")[0], problem.material,
                                    md.cell_tags.find(T.SOLID), self.y_surface)

    def _section(self, name: str) -> np.ndarray:
        """A field's dofs on the solid surface (in 3D, those on the section's plane)."""
        dofs = self.problem.boundary_dofs(name, T.SURFACE)
        if self.plane is None:
            return dofs
        x = self.problem.fields.collapsed(name)[0].tabulate_dof_coordinates()[dofs]
        return dofs[D.on_plane(x, *self.plane)]

    def rebind(self, problem, energy_before: float) -> None:
        """Go on measuring a rebuilt problem (a remesh) whose state was carried over from one
        of energy `energy_before`: the change is booked as remeshing, not as dynamics."""
        self._bind(problem)
        energy = O.energy(problem)["total"]
        self.energy_remeshed += energy - energy_before
        self.energy_prev = energy

    def surface(self) -> np.ndarray:
        """The solid surface: rows (X, x, y, u_y), lengths in R."""
        if self.deformable:
            return D.surface_profile(self.problem.field("u"), self.surface_u, self.y_surface)
        xs = np.unique(np.round(self.problem.field("c").function_space.tabulate_dof_coordinates()[
            self.surface_c, 0], 13))
        return np.column_stack([xs, xs, np.zeros_like(xs), np.zeros_like(xs)])

    def triple_points(self, profile):
        """Deformed x of the contact lines and u_y there, or None."""
        crossings = D.crossings_along(self.problem.field("c"), self.surface_c)
        if len(crossings) < 2:
            return None
        XL, XR = crossings[0], crossings[-1]
        self.contact_x = [XL, XR]
        X, x, uy = profile[:, 0], profile[:, 1], profile[:, 3]
        return (np.interp(XL, X, x), np.interp(XR, X, x), np.interp(XL, X, uy), np.interp(XR, X, uy))

    def wall_gap(self, refresh: bool = False):
        """(side, distance) of the contact line nearest a side wall, the distance in ε, from
        the last contact lines found (`refresh`: found anew in the present state); None
        without contact lines."""
        if refresh:
            self.triple_points(self.surface())
        if not self.contact_x:
            return None
        left, right = self.contact_x[0], self.problem.meshdata.spec.box[0] - self.contact_x[-1]
        return ("left", left / self.d.Cn) if left < right else ("right", right / self.d.Cn)

    def outline(self) -> np.ndarray:
        """The droplet's c = 1/2 line in the current (deformed) configuration (in 3D, in the
        section's plane): unordered points (x, y), lengths in R (gathered on every rank)."""
        disp = None
        if self.deformable:
            disp = fem.Function(self.P1v)
            disp.interpolate(self.problem.field("u"))
        return D.level_set_points(self.problem.field("c"), 0.5, disp, self.plane)

    def angles(self, profile, triple) -> tuple[float, float]:
        try:
            aL, aR, _, _ = D.apparent_angles(self.outline(), profile[:, :3], triple[:2], self.d.Cn)
        except (ValueError, np.linalg.LinAlgError):
            aL = aR = NAN
        return aL, aR

    def __call__(self, result, step) -> dict:
        p, t = self.problem, self.problem.ga.t
        energy = O.energy(p)["total"]
        self.energy_rise = max(self.energy_rise, (energy - self.energy_prev) / abs(self.energy0))
        self.energy_prev = energy
        self.energy_law.append(self._energy_law(t, energy))
        profile = self.surface()
        triple = self.triple_points(profile)
        aL, aR = self.angles(profile, triple) if triple else (NAN, NAN)
        prev = self.rows[-1] if self.rows else None
        t_s, x_um = t * self.d.time, O.centroid(p)[0] * self.L_um
        row = {"t_s": t_s, "x_c_um": x_um,
               "v_um_per_s": (x_um - prev["x_c_um"]) / (t_s - prev["t_s"]) if prev else 0.0,
               "alpha_L_deg": aL, "alpha_R_deg": aR,
               "uy_L_um": triple[2] * self.L_um if triple else NAN,
               "uy_R_um": triple[3] * self.L_um if triple else NAN,
               **self.tip_columns(triple is not None),
               "liquid_volume_rel": O.liquid_volume(p) / self.volume0}
        row.update(zip(("energy", "dissipation_per_s", "wall_source_per_s"), self.energy_law[-1][1:]))
        return self._append(row, result, step)

    def tip_columns(self, found: bool) -> dict:
        """The largest fiber strain H − 1 and |∇u| in the solid within ε of each contact line
        (2D; NaN without contact lines or a solid)."""
        if self.tips is None or not found:
            return dict.fromkeys(TIP_COLUMNS, NAN)
        ends = (self.contact_x[0], self.contact_x[-1])
        (hL, gL), (hR, gR) = self.tips(self.problem.field("u"), ends, self.d.Cn)
        return dict(zip(TIP_COLUMNS, (hL, hR, gL, gR)))

    def _energy_law(self, t, energy):
        rates = O.energy_rates(self.problem)
        return (t * self.d.time, energy - self.energy_remeshed, rates["dissipation"] / self.d.time,
                rates["wall_source"] / self.d.time)

    def summary(self) -> dict:
        return {"velocity_um_per_s": self.velocity(),
                "travel_um": self.rows[-1]["x_c_um"] - self.x0_um if self.rows else 0.0,
                "mass_drift_rel": abs(O.mass(self.problem) - self.mass0) / abs(self.mass0),
                # not conserved: the Cahn–Hilliard shrinkage (fibrotaxis.parameters.dissolution)
                "liquid_volume_change_rel": O.liquid_volume(self.problem) / self.volume0 - 1,
                "energy_increase_max": self.energy_rise,
                "energy_remeshed_rel": self.energy_remeshed / abs(self.energy0),
                "energy_budget": {k: v / abs(self.energy0) for k, v in
                                  D.energy_budget(*np.array(self.energy_law).T).items()}}

    def error(self, policy) -> dict:
        out = super().error(policy)
        out.update({k: v for k, v in self.summary().items()
                    if k not in ("velocity_um_per_s", "travel_um")})
        out["h_over_eps_at_contact_lines"] = self.contact_resolution()
        return out

    def contact_resolution(self):
        """h/ε of the solid-surface facets within 2ε of the last contact lines (None without)."""
        if not self.contact_x:
            return None
        Cn, md = self.d.Cn, self.problem.meshdata
        return D.facet_size_near(md.mesh, md.facet_tags, T.SURFACE, self.contact_x, 2 * Cn) / Cn

    def velocity(self) -> float:
        if len(self.rows) < 2:
            return NAN
        return mean_velocity([r["t_s"] for r in self.rows], [r["x_c_um"] for r in self.rows])


def mean_velocity(t, x) -> float:
    """Mean velocity over the last half of the simulated time: the displacement
    x(t_end) − x(t_end/2) over t_end/2 (x linear between steps), which does not depend on where
    the steps fall (a least-squares slope does, when the motion is slow). Units of x / t."""
    t, x = np.asarray(t), np.asarray(x)
    return float((x[-1] - np.interp(t[-1] / 2, t, x)) / (t[-1] / 2))


class ChannelRecorder(_Recorder):
    """The Turek–Hron quantities after every step (or continuation step), in SI (NaN where the
    scene has no such thing: the tip without a solid, the forces without a fluid)."""

    columns = CHANNEL_COLUMNS
    #: the bodies the forces act on
    BODY = (T.CYLINDER, T.FLAG)
    QUANTITIES = CHANNEL_COLUMNS[2:6]

    def __call__(self, result, step, load=None) -> dict:
        p, d = self.problem, self.d
        t = p.ga.t
        tip = O.point_value(p, "u", p.meshdata.spec.tip) * d.length \
            if p.scene.uses("solid") else np.full(2, np.nan)
        force = O.reaction(p, self.BODY) * d.stress * d.length \
            if p.scene.uses("navier_stokes") else np.full(2, np.nan)
        row = {"t_s": t * d.time, "load": p.loads.at(t) if load is None else load,
               "ux_A_m": tip[0], "uy_A_m": tip[1], "drag_N_per_m": force[0],
               "lift_N_per_m": force[1]}
        return self._append(row, result, step)

    def summary(self) -> dict:
        if not self.rows:
            return {}
        last = self.rows[-1]
        out = {name: None if np.isnan(last[name]) else float(last[name]) for name in self.QUANTITIES}
        out["force_method"] = FORCE_METHOD
        if not self.problem.steady:
            late = [r for r in self.rows if r["t_s"] >= last["t_s"] / 2]
            for name in self.QUANTITIES:
                values = [r[name] for r in late]
                out[f"{name}_range_last_half"] = [float(min(values)), float(max(values))]
        return out


def recorder_for(problem):
    """The scene's recorder: the channel's, or a droplet's."""
    kind = problem.scene["geometry"]["kind"]
    return ChannelRecorder(problem) if kind == "turek_hron" else DropletRecorder(problem)
