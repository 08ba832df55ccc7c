"""`fibrotaxis run`: one scene from its initial state to t_end (or to its steady state),
writing as it goes.

Output folder (the contract other tools rely on). Every scene:
  summary.json     steps, rejected_steps, newton_iterations, wall_s, t_end_s, time_error_estimate,
                   error (what the run can say about its own accuracy), dimensionless, numbers,
                   parameters, versions, status, dofs, and the scene's quantities
  timeseries.csv   one row per accepted step (below), ending with err_est (the local time error
                   over the tolerance; nan at fixed steps) and rejected (attempts redone)
  fields.xdmf      P1 interpolants of the fields (v, p, c, mu, u) on the reference mesh (warp by u)
plus scene.toml and run.json (versions, git revision) from `fibrotaxis.output.prepare`.

Droplet scenes (layer, tube):
  summary.json     velocity_um_per_s (mean over the last half of the simulated time, +x
                   positive), travel_um (x_c(t_end) − x_c(0)), mass_drift_rel,
                   energy_increase_max, energy_budget (diagnostics.energy_budget over the run:
                   dissipated, source_work (the wall source), residual; relative to the
                   initial energy)
  timeseries.csv   t_s, x_c_um, v_um_per_s, alpha_L_deg, alpha_R_deg, uy_L_um, uy_R_um, energy,
                   dissipation_per_s, wall_source_per_s (the energy law's rates,
                   Model.energy_rates, per second), dt_s, newton_its, wall_s, err_est, rejected
  interface.csv    u_y along the solid surface at the output times
  final.png, history.png, interface.png

The Turek–Hron channel (SI units, forces per unit depth):
  summary.json     ux_A_m, uy_A_m (tip displacement; null with a rigid flag), drag_N_per_m,
                   lift_N_per_m (on cylinder + flag), force_method; time stepped: the min and
                   max of each over the last half of the run
  timeseries.csv   t_s, load, ux_A_m, uy_A_m, drag_N_per_m, lift_N_per_m, dt_s, newton_its,
                   wall_s; a steady solve writes one row per continuation step (load = the
                   fraction of the loads, t_s = 0), a time-stepped run one per step (load = the
                   inflow ramp)
  history.png      tip displacement and forces against the load or time
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np
from dolfinx import fem
from dolfinx.io import XDMFFile
from mpi4py import MPI

from . import compat, diagnostics as D, meshes, output
from .meshes import tags as T
from .model import Model
from .parameters import dimensionless
from .steady import continuation
from .stepping import Step, StepFailure, march

COLUMNS = ["t_s", "x_c_um", "v_um_per_s", "alpha_L_deg", "alpha_R_deg", "uy_L_um", "uy_R_um",
           "energy", "dissipation_per_s", "wall_source_per_s", "dt_s", "newton_its", "wall_s",
           "err_est", "rejected"]
CHANNEL_COLUMNS = ["t_s", "load", "ux_A_m", "uy_A_m", "drag_N_per_m", "lift_N_per_m", "dt_s",
                   "newton_its", "wall_s", "err_est", "rejected"]
#: how the channel's forces are evaluated (written to summary.json)
FORCE_METHOD = ("consistent reaction: minus the fluid momentum residual tested with the unit "
                "vector at the velocity nodes of the cylinder and the flag interface (0 elsewhere)")


class _Series:
    """The time series (CSV, rank 0 writes) and the fields file (XDMF) of a run."""

    columns: list[str] = []

    def __init__(self, model: Model, out: Path, fields_every: int):
        self.m, self.out, self.every = model, out, fields_every
        self.d = model.dimless
        self.T_s = self.d.time
        self.rank0 = model.mesh.comm.rank == 0
        self.rows = []
        self.t0_wall = time.perf_counter()
        self.steps = self.newton_iterations = self.rejected = 0
        self.time_errors = []        # accepted steps' err (relative to the tolerance)
        self.fields_written_at = None
        mesh = model.mesh
        self.P1v = compat.function_space(mesh, "Lagrange", 1, (mesh.geometry.dim,))
        self.xdmf = XDMFFile(mesh.comm, str(out / "fields.xdmf"), "w") if fields_every else None
        if self.xdmf is not None:
            self.xdmf.write_mesh(mesh)
        if self.rank0:
            self.csv = open(out / "timeseries.csv", "w", newline="")
            self.writer = csv.writer(self.csv)
            self.writer.writerow(self.columns)

    def _record(self, row, result, step):
        """Append a row (with the step's error estimate and rejections); the fields every
        `every` accepted steps."""
        row = row + [step.error, step.rejections]
        self.steps += 1
        self.newton_iterations += result.iterations
        self.rejected += step.rejections
        self.time_errors.append(step.error)
        self.rows.append(row)
        if self.rank0:
            self.writer.writerow([f"{x:.10g}" for x in row])
            self.csv.flush()
        if self.every and self.steps % self.every == 0:
            self.write_fields(self.m.ga.t)

    def write_fields(self, t):
        for name in [f.name for f in self.m.fields]:
            f = self.m.field(name)
            if compat.element_degree(f.function_space) > 1:
                g = fem.Function(self.P1v, name=name)
                g.interpolate(f)
                f = g
            self.xdmf.write_function(f, t)
        self.fields_written_at = t

    def error(self, policy) -> dict:
        """What the run can say about its own time accuracy (Recorders add their own)."""
        adaptive = policy is not None and policy.adaptive
        return {"time_stepping": "steady" if policy is None else
                ("adaptive" if adaptive else "fixed"),
                "time_tolerance": policy.tol if adaptive else None,
                # Σ local errors: a worst-case bound on the accumulated relative time error
                "time_error_estimate": float(np.nansum(self.time_errors) * policy.tol)
                if adaptive else None}

    def finish(self):
        """The final state's fields (always), then close the files."""
        if self.every and self.steps and self.fields_written_at != self.m.ga.t:
            self.write_fields(self.m.ga.t)
        if self.xdmf is not None:
            self.xdmf.close()
        if self.rank0:
            self.csv.close()


class Recorder(_Series):
    """A droplet's diagnostics after every accepted step."""

    columns = COLUMNS

    def __init__(self, model: Model, out: Path, fields_every: int):
        self.L_um = model.dimless.length * 1e6
        self.profiles = []
        self.mass0 = model.mass()
        self.x0_um = model.centroid()[0] * self.L_um
        self.energy0 = model.energy()["total"]
        self.energy_prev, self.energy_rise = self.energy0, 0.0
        self.y_surface = model.md.spec.solid_thickness
        self.surface_c = model.boundary_dofs("c", T.SURFACE)
        self.surface_u = model.boundary_dofs("u", T.SURFACE) if model.solid else None
        self.contact_x = []          # reference x of the last contact lines found
        super().__init__(model, out, fields_every)
        #: (t [s], E, D, S [per s]) at the initial state and after every step (energy budget)
        self.energy_law = [self._energy_law(model.ga.t, self.energy0)]

    def surface(self):
        if self.m.solid:
            return D.surface_profile(self.m.field("u"), self.surface_u, self.y_surface)
        xs = np.unique(np.round(self.m.field("c").function_space.tabulate_dof_coordinates()[
            self.surface_c, 0], 13))
        return np.column_stack([xs, xs, np.zeros_like(xs), np.zeros_like(xs)])

    def triple_points(self, profile):
        """Reference and deformed x of the contact lines, u_y there."""
        c = self.m.field("c")
        crossings = D.crossings_along(c, self.surface_c)
        if len(crossings) < 2:
            return None
        XL, XR = crossings[0], crossings[-1]
        self.contact_x = [XL, XR]
        X, x, uy = profile[:, 0], profile[:, 1], profile[:, 3]
        return (np.interp(XL, X, x), np.interp(XR, X, x), np.interp(XL, X, uy), np.interp(XR, X, uy))

    def angles(self, profile, triple):
        c = self.m.field("c")
        disp = None
        if self.m.solid:
            disp = fem.Function(self.P1v)
            disp.interpolate(self.m.field("u"))
        points = D.level_set_points(c, 0.5, disp)
        try:
            aL, aR, _, _ = D.apparent_angles(points, profile[:, :3], triple[:2], self.d.Cn)
        except (ValueError, np.linalg.LinAlgError):
            aL = aR = float("nan")
        return aL, aR

    def __call__(self, model, result, step):
        t = model.ga.t
        xc = model.centroid()[0]
        energy = model.energy()["total"]
        self.energy_rise = max(self.energy_rise, (energy - self.energy_prev) / abs(self.energy0))
        self.energy_prev = energy
        self.energy_law.append(self._energy_law(t, energy))
        profile = self.surface()
        triple = self.triple_points(profile)
        aL, aR = self.angles(profile, triple) if triple else (float("nan"),) * 2
        prev = self.rows[-1] if self.rows else None
        t_s, x_um = t * self.T_s, xc * self.L_um
        v = (x_um - prev[1]) / (t_s - prev[0]) if prev else 0.0
        row = [t_s, x_um, v, aL, aR,
               triple[2] * self.L_um if triple else float("nan"),
               triple[3] * self.L_um if triple else float("nan"),
               *self.energy_law[-1][1:], step.dt * self.T_s,
               result.iterations,
               time.perf_counter() - self.t0_wall]
        self._record(row, result, step)

    def _energy_law(self, t, energy):
        rates = self.m.energy_rates()
        return (t * self.T_s, energy, rates["dissipation"] / self.T_s,
                rates["wall_source"] / self.T_s)

    def write_fields(self, t):
        super().write_fields(t)
        self.profiles.append((t * self.T_s, self.surface()))

    def summary(self) -> dict:
        m = self.m
        return {"velocity_um_per_s": self.velocity(),
                "travel_um": self.rows[-1][1] - self.x0_um if self.rows else 0.0,
                "mass_drift_rel": abs(m.mass() - self.mass0) / abs(self.mass0),
                "energy_increase_max": self.energy_rise,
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
        Cn = self.d.Cn
        return D.facet_size_near(self.m.mesh, self.m.md.facet_tags, T.SURFACE, self.contact_x,
                                 2 * Cn) / Cn

    def finish(self):
        super().finish()
        if self.rank0:
            _write_interface_csv(self.out, self.profiles, self.L_um)

    def pictures(self, out, comm):
        from . import plotting
        plotting.history_plots(self.rows, COLUMNS, out / "history.png")
        plotting.interface_plot(self.profiles, out / "interface.png", self.L_um)
        if comm.size == 1:
            fibers = [f["direction"] for f in self.m.dimless.scaled.get("fibers", [])]
            plotting.final_state_picture(self.m, out / "final.png", fibers=fibers)

    def velocity(self) -> float:
        rows = np.array(self.rows)
        return mean_velocity(rows[:, 0], rows[:, 1]) if len(rows) >= 2 else float("nan")


def mean_velocity(t, x) -> float:
    """Mean velocity over the last half of the simulated time: the displacement
    x(t_end) − x(t_end/2) over t_end/2 (x linear between steps), which does not depend on where
    the steps fall (a least-squares slope does, when the motion is slow). Units of x / t."""
    t, x = np.asarray(t), np.asarray(x)
    return float((x[-1] - np.interp(t[-1] / 2, t, x)) / (t[-1] / 2))


class ChannelRecorder(_Series):
    """The Turek–Hron quantities after every accepted step (or continuation step), in SI."""

    columns = CHANNEL_COLUMNS
    #: the bodies the forces act on
    BODY = (T.CYLINDER, T.FLAG)

    def __call__(self, model, result, step, load=None):
        t = model.ga.t
        d = self.d
        tip = model.point_value("u", model.md.spec.tip) * d.length if model.solid \
            else np.full(2, np.nan)
        force = model.reaction(self.BODY) * d.stress * d.length
        row = [t * self.T_s, model.inflow_ramp(t) if load is None else load, tip[0], tip[1],
               force[0], force[1], step.dt * self.T_s, result.iterations,
               time.perf_counter() - self.t0_wall]
        self._record(row, result, step)

    def summary(self) -> dict:
        if not self.rows:
            return {}
        rows = np.array(self.rows)
        names = CHANNEL_COLUMNS[2:6]
        out = {name: (None if np.isnan(rows[-1, i + 2]) else float(rows[-1, i + 2]))
               for i, name in enumerate(names)}
        out["force_method"] = FORCE_METHOD
        if not self.m.steady:
            late = rows[rows[:, 0] >= rows[-1, 0] / 2]
            for i, name in enumerate(names):
                out[f"{name}_range_last_half"] = [float(late[:, i + 2].min()),
                                                  float(late[:, i + 2].max())]
        return out

    def pictures(self, out, comm):
        from . import plotting
        plotting.channel_history_plot(self.rows, CHANNEL_COLUMNS, out / "history.png",
                                      against="load" if self.m.steady else "t_s")


def run_scene(scene, out, t_end_s=None, comm=MPI.COMM_WORLD, progress=True) -> dict:
    """Run a scene; returns the summary (also written to out/summary.json)."""
    dimless = dimensionless(scene)
    out = output.prepare(out, scene, dimless, comm)
    md = meshes.from_scene(scene, dimless.length, comm)
    model = Model(scene, md, dimless)
    model.set_initial_state()
    every = scene["outputs"]["every"] if scene["outputs"]["fields"] else 0
    recorder = ChannelRecorder if scene["geometry"]["kind"] == "turek_hron" else Recorder
    rec = recorder(model, out, every)
    status, bar = "completed", None
    policy = None if model.steady else model.time_policy()
    wall0 = time.perf_counter()
    try:
        if model.steady:
            continuation(model, lambda m, result, load: rec(
                m, result, Step(0.0, float("nan"), 0), load=load))
        else:
            t_end = (t_end_s if t_end_s is not None else scene["numerics"]["t_end"]) / dimless.time
            bar = _progress(t_end, dimless.time) if progress and comm.rank == 0 else None

            def on_step(m, result, step):
                rec(m, result, step)
                if bar is not None:
                    bar.update(m.ga.t, rec.steps, step.dt * dimless.time, result.iterations)

            march(model, t_end, policy, on_step)
    except StepFailure as err:
        status = str(err)
    finally:
        if bar is not None:
            bar.close()
        rec.finish()
    error = rec.error(policy)
    summary = {
        "steps": rec.steps,
        "rejected_steps": rec.rejected,
        "newton_iterations": rec.newton_iterations,
        "wall_s": time.perf_counter() - wall0,
        "t_end_s": model.ga.t * dimless.time,
        **rec.summary(),
        "time_error_estimate": error["time_error_estimate"],
        "error": error,
        "dimensionless": dimless.eight(),
        "numbers": dimless.numbers,
        "parameters": scene.as_toml_dict(),
        "versions": output.versions(),
        "status": status,
        "dofs": model.W.dofmap.index_map.size_global,
    }
    if comm.rank == 0:
        (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_jsonable) + "\n")
        if scene["outputs"]["pictures"] and rec.rows:
            rec.pictures(out, comm)
    return summary


def _jsonable(x):
    if isinstance(x, tuple):
        return list(x)
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    raise TypeError(type(x))


def _write_interface_csv(out, profiles, L_um):
    """The surface profiles (reference x, deformed x, y, u_y; lengths in R) in µm."""
    with open(out / "interface.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "X_um", "x_um", "y_um", "uy_um"])
        for t, prof in profiles:
            for row in prof:
                w.writerow([f"{t:.8g}"] + [f"{v * L_um:.8g}" for v in row])


class _progress:
    """Rank 0's progress bar over simulated time: t, step, Δt, Newton its, ETA."""

    def __init__(self, t_end, time_unit):
        from tqdm import tqdm
        self.unit = time_unit
        self.bar = tqdm(total=round(t_end * time_unit, 9), unit="s(sim)", dynamic_ncols=True,
                        bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}<{remaining}] {postfix}")

    def update(self, t, step, dt_s, its):
        self.bar.n = round(t * self.unit, 9)
        self.bar.set_postfix_str(f"step {step}, dt {dt_s:.3g} s, Newton {its}")

    def close(self):
        self.bar.close()
