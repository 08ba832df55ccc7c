"""`fibrotaxis run`: one scene from its initial state to t_end (or to its steady state),
writing as it goes. The output folder's contract is docs/outputs.md."""

from __future__ import annotations

import time
from pathlib import Path

from mpi4py import MPI

from . import output, problem as P
from .parameters import dimensionless
from .record import recorder_for
from .remesh import InterfaceFollower
from .steady import continuation
from .stepping import Step, StepFailure, march

__all__ = ["run_scene"]


class _Outputs:
    """The writers of one run, fed after every accepted step."""

    def __init__(self, problem, recorder, out: Path, every: int):
        comm = problem.mesh.comm
        self.problem, self.recorder, self.every, self.steps = problem, recorder, every, 0
        self.out, self.meshes = out, 0
        self.series = output.TimeSeriesWriter(out / "timeseries.csv", recorder.columns, comm)
        self.fields = output.FieldWriter(problem, out / "fields.xdmf") if every else None
        self.droplet = hasattr(recorder, "surface")
        self.interface = output.InterfaceWriter(out / "interface.csv", recorder.d.length * 1e6,
                                                comm) if self.droplet else None

    def rebind(self, problem) -> None:
        """Go on with a rebuilt problem: its fields go to a new file, fields-<k>.xdmf (the
        k-th remesh), since an XDMF series holds one mesh."""
        if self.fields is not None:
            self.fields.close()
            self.meshes += 1
            self.fields = output.FieldWriter(problem, self.out / f"fields-{self.meshes}.xdmf")
        self.problem = problem

    def __call__(self, row: dict) -> None:
        self.series.write(row)
        self.steps += 1
        if self.every and self.steps % self.every == 0:
            self._write_fields()

    def _write_fields(self) -> None:
        t = self.problem.ga.t
        self.fields.write(t)
        if self.droplet:
            self.interface.add(t * self.recorder.d.time, self.recorder.surface())

    def close(self) -> None:
        """The final state's fields (always), then close the files."""
        if self.every and self.steps and self.fields.written_at != self.problem.ga.t:
            self._write_fields()
        if self.fields is not None:
            self.fields.close()
        self.series.close()
        if self.interface is not None:
            self.interface.close()


class _Run:
    """One run's problem, solver, recorder and writers; after a remesh (`follow_interface`)
    all of them move to the rebuilt problem."""

    def __init__(self, scene, comm, dimless, out: Path):
        self.problem = P.build(scene, comm, dimless)
        P.set_initial_state(self.problem)
        self.solver = P.newton_solver(self.problem)
        self.recorder = recorder_for(self.problem)
        self.outputs = _Outputs(self.problem, self.recorder, out,
                                scene["outputs"]["every"] if scene["outputs"]["fields"] else 0)
        self.follower = InterfaceFollower(self.problem) \
            if scene["numerics"]["follow_interface"] else None
        mesh = self.problem.mesh
        output.say(f"mesh: {mesh.topology.index_map(mesh.topology.dim).size_global} cells, "
                   f"{self.problem.dofs} dofs"
                   + ("; the fine band follows the interface" if self.follower else ""), comm=comm)

    def on_step(self, result, step):
        """Record and write the accepted step; remesh when the interface has left its band."""
        self.outputs(self.recorder(result, step))
        if self.follower is None or not self.follower.due(self.problem):
            return None
        energy = self.recorder.energy_prev
        self.problem = self.follower.remesh(self.problem)
        self.solver = P.newton_solver(self.problem)
        self.recorder.rebind(self.problem, energy)
        self.outputs.rebind(self.problem)
        event = self.follower.events[-1]
        output.say(f"remeshed at t = {event['t'] * self.problem.dimless.time:.4g} s (the interface "
                   f"moved {event['moved_eps']:.2f} eps): {event['dofs_before']} -> "
                   f"{event['dofs_after']} dofs", comm=self.problem.mesh.comm)
        return self.problem.ga, self.solver

    def solve(self, t_end, policy, progress):
        """Time-step (or continue to the steady state), recording and writing after every step."""
        problem = self.problem
        if problem.steady:
            continuation(problem.ga, self.solver, problem.set_load, lambda result, load: self.outputs(
                self.recorder(result, Step(0.0, float("nan"), 0), load=load)))
            return
        bar = _Progress(t_end, problem.dimless.time) if progress else None

        def on_step(result, step):
            rebuilt = self.on_step(result, step)
            if bar is not None:
                bar.update(self.problem.ga.t, self.recorder.steps, step.dt * problem.dimless.time,
                           result.iterations)
            return rebuilt
        try:
            march(problem.ga, self.solver, t_end, policy, on_step,
                  lambda t: self.problem.set_time(t))
        finally:
            if bar is not None:
                bar.close()


def run_scene(scene, out, t_end_s=None, comm=MPI.COMM_WORLD, progress=True) -> dict:
    """Run a scene; returns the summary (also written to out/summary.json)."""
    dimless = dimensionless(scene)
    out = output.prepare(out, scene, dimless, comm)
    run = _Run(scene, comm, dimless, out)
    steady = run.problem.steady
    policy = None if steady else P.time_policy(run.problem)
    t_end = (t_end_s if t_end_s is not None else scene["numerics"]["t_end"]) / dimless.time \
        if not steady else None
    status, wall0 = "completed", time.perf_counter()
    try:
        run.solve(t_end, policy, progress and comm.rank == 0)
    except StepFailure as err:
        status = str(err)
    finally:
        run.outputs.close()
    problem, recorder = run.problem, run.recorder
    error = recorder.error(policy)
    summary = {
        "steps": recorder.steps,
        "rejected_steps": recorder.rejected,
        "newton_iterations": recorder.newton_iterations,
        "wall_s": time.perf_counter() - wall0,
        "t_end_s": problem.ga.t * dimless.time,
        **recorder.summary(),
        "time_error_estimate": error["time_error_estimate"],
        "error": error,
        "dimensionless": dimless.eight(),
        "numbers": dimless.numbers,
        "parameters": scene.as_toml_dict(),
        "versions": output.versions(),
        "status": status,
        "dofs": problem.dofs,
        "remeshes": [{**e, "t": e["t"] * dimless.time} for e in run.follower.events]
        if run.follower else [],
    }
    output.write_summary(out, summary, comm)
    if comm.rank == 0 and scene["outputs"]["pictures"] and recorder.rows:
        from .plotting import run_pictures
        run_pictures(problem, recorder, run.outputs.interface, out)
    return summary


class _Progress:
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
