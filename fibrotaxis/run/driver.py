"""`fibrotaxis run`: one scene from its initial state to t_end (or to its steady state),
writing as it goes. The output folder's contract is docs/outputs.md."""

from __future__ import annotations

import time
from pathlib import Path

from mpi4py import MPI

from fibrotaxis import problem as P
from fibrotaxis.run import checkpoint
from fibrotaxis.run import output
from fibrotaxis.run.checkpoint import RunState
from fibrotaxis.run.fields import FieldSeries
from fibrotaxis.time.guards import StateGuard
from fibrotaxis.meshes import build as build_mesh
from fibrotaxis.parameters import dimensionless
from fibrotaxis.run.record import recorder_for
from fibrotaxis.run.remesh import InterfaceFollower
from fibrotaxis.run.steady_motion import SteadyMotion
from fibrotaxis.scene import load as load_scene
from fibrotaxis.time.steady import continuation
from fibrotaxis.time.stepping import Step, StepFailure, march

__all__ = ["run_scene", "resume", "restored", "OutputFailure", "WallLimit"]


class WallLimit(RuntimeError):
    """The run reached its wall-time limit (`max_wall_s`) and stopped after an accepted step, its
    checkpoint written: not a failure, `--restart` goes on from there."""


class RunEnded(RuntimeError):
    """The run's answer is in before t_end, and it ends there, completed: a contact line came
    within `droplet.stop_at_wall` ε of a side wall (the box, no longer the layer, would set the
    motion), or the droplet's motion is steady (`droplet.steady_window`)."""


class OutputFailure(RuntimeError):
    """Writing the run's outputs failed (a full disk, a folder removed): the run stopped; the
    message names the file and the last complete checkpoint."""


class _Run:
    """One run's problem, solver, recorder and writers; after a remesh (`follow_interface`)
    all of them move to the rebuilt problem. From a checkpoint (`restart`) every part takes
    its saved state."""

    def __init__(self, scene, comm, dimless, out: Path, t_end, restart: RunState | None = None,
                 max_wall_s=None):
        self.out, self.t_end = out, t_end
        self.max_wall_s, self.started = max_wall_s, time.perf_counter()
        self.stop_gap = scene["droplet"]["stop_at_wall"] if "droplet" in scene else 0.0
        self.motion_rule = SteadyMotion.from_scene(scene)
        if restart is None:
            self.problem = P.build(scene, comm, dimless)
            P.set_initial_state(self.problem)
        else:
            self.problem = _restored_problem(scene, comm, dimless, restart)
        self.solver = P.newton_solver(self.problem)
        self.guard = StateGuard(self.problem)
        self.recorder = recorder_for(self.problem)
        if restart is not None:
            self.recorder.set_state(restart.recorder)
        every = scene["outputs"]["every"] if scene["outputs"]["fields"] else 0
        saved = restart.outputs if restart else None
        self.outputs = output.RunOutputs(self.recorder, out, every,
                                         FieldSeries(self.problem, out, saved) if every else None,
                                         saved)
        self.follower = InterfaceFollower(self.problem) \
            if scene["numerics"]["follow_interface"] else None
        steady = self.problem.steady
        self.policy = None if steady else P.time_policy(self.problem)
        self.dt_next, self.checkpointed = None, None
        #: the guard's measures, their extremes over the accepted states (summary.json)
        self.extremes = {}
        if restart is not None:
            self._resume_parts(restart)
        self.schedule = None if steady else checkpoint.Schedule(
            scene["outputs"]["checkpoint_every"], scene["outputs"]["checkpoint_wall_s"], comm)
        mesh = self.problem.mesh
        output.say(f"mesh: {mesh.topology.index_map(mesh.topology.dim).size_global} cells, "
                   f"{self.problem.dofs} dofs"
                   + ("; the fine band follows the interface" if self.follower else ""), comm=comm)

    def _resume_parts(self, restart: RunState) -> None:
        """The controller's, the follower's and the run's own state from the checkpoint."""
        if self.follower is not None:
            self.follower.events = restart.remeshes
        vars(self.policy).update(restart.policy)
        self.dt_next, self.extremes = restart.dt_next, restart.extremes

    def state(self) -> RunState:
        """The run as it stands after its last accepted step (copies), for a checkpoint."""
        problem = self.problem
        return RunState(
            integrator=problem.ga.state(), partition=problem.meshdata.partition,
            spec=problem.meshdata.spec,
            fingerprints=problem.mesh.comm.allgather(checkpoint.fingerprint(problem.mesh)),
            policy=dict(vars(self.policy)), dt_next=self.dt_next, t_end=self.t_end,
            extremes=dict(self.extremes), recorder=self.recorder.state(),
            outputs=self.outputs.state(),
            remeshes=list(self.follower.events) if self.follower else [])

    def on_step(self, result, step):
        """Record and write the accepted step; remesh when the interface has left its band;
        checkpoint when due."""
        self._collectively(lambda: self.outputs(self.recorder(result, step)))
        self.dt_next = step.next_dt
        for key, value in self.guard.last.items():   # the guard last judged this state
            pick = max if key == "c_max" else min
            self.extremes[key] = pick(self.extremes.get(key, value), value)
        self._check_end()
        rebuilt = None
        if self.follower is not None and self.follower.due(self.problem):
            rebuilt = self._remesh()
        if self.schedule.due(self.recorder.steps):
            self.write_checkpoint()
        self._check_wall()
        return rebuilt

    def _collectively(self, write):
        """write(), and an OSError of any rank raised on every rank (rank 0 writes the series
        alone: the others would otherwise wait for it in the next step)."""
        comm, failed = self.problem.mesh.comm, None
        try:
            write()
        except OSError as err:
            failed = err
        errors = comm.allgather(failed)
        first = next((e for e in errors if e is not None), None)
        if first is not None:
            raise first

    def _check_end(self, refresh: bool = False):
        """End the run (RunEnded; `solve` writes the checkpoint) once a contact line is
        within `stop_gap` ε of a side wall (`refresh`: the contact lines found anew, not
        taken from the last recorded step), or once the motion is steady."""
        found = self.recorder.wall_gap(refresh) if self.stop_gap else None
        if found is not None and found[1] <= self.stop_gap:
            t = self.problem.ga.t * self.problem.dimless.time
            raise RunEnded(f"the {found[0]} contact line is {found[1]:.3g} eps from its side "
                           f"wall at t = {t:.6g} s, within droplet.stop_at_wall = "
                           f"{self.stop_gap:g}")
        verdict = self.motion_verdict()
        if verdict is not None and self.motion_rule.done(verdict):
            raise RunEnded(self.motion_rule.reason(verdict))

    def motion_verdict(self) -> dict | None:
        """The steady-motion rule's verdict on the steps so far (None: no rule)."""
        if self.motion_rule is None:
            return None
        rows = self.recorder.rows
        return self.motion_rule.assess([r["t_s"] for r in rows], [r["x_c_um"] for r in rows])

    def _check_wall(self):
        """Stop (WallLimit; `solve` writes the checkpoint) once this invocation has run
        `max_wall_s`, judged on rank 0 so that every rank stops after the same step."""
        if self.max_wall_s is None:
            return
        comm = self.problem.mesh.comm
        if comm.bcast(time.perf_counter() - self.started >= self.max_wall_s, root=0):
            t = self.problem.ga.t * self.problem.dimless.time
            raise WallLimit(f"stopped at t = {t:.6g} s by the wall limit of {self.max_wall_s:g} s "
                            f"(checkpoint written: fibrotaxis run --restart {self.out})")

    def _remesh(self):
        energy = self.recorder.energy_prev
        self.problem = self.follower.remesh(self.problem)
        self.solver.destroy()
        self.solver = P.newton_solver(self.problem)
        self.guard = StateGuard(self.problem)
        self.recorder.rebind(self.problem, energy)
        self.outputs.rebind(self.problem)
        event = self.follower.events[-1]
        output.say(f"remeshed at t = {event['t'] * self.problem.dimless.time:.4g} s (the interface "
                   f"moved {event['moved_eps']:.2f} eps): {event['dofs_before']} -> "
                   f"{event['dofs_after']} dofs", comm=self.problem.mesh.comm)
        return self.problem.ga, self.solver

    def write_checkpoint(self, unless_written: bool = False) -> None:
        """The run's `state()` as its checkpoint (checkpoint's module doc); with
        `unless_written`, not if that step's is the last written."""
        if unless_written and self.checkpointed == self.recorder.steps:
            return
        self.state().write(self.out, self.problem.mesh.comm)
        self.schedule.written()
        self.checkpointed = self.recorder.steps

    def solve(self, t_end, progress):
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
            self._check_end(refresh=True)   # a restart of a run that ended at the wall
            march(problem.ga, self.solver, t_end, self.policy, on_step,
                  lambda t: self.problem.set_time(t), self.dt_next, lambda: self.guard(),
                  self.recorder.redone)
        except (StepFailure, WallLimit, RunEnded):
            self.write_checkpoint(unless_written=True)      # the last good state
            raise
        else:   # a restart with a later t_end goes on from here
            self.write_checkpoint(unless_written=True)
        finally:
            if bar is not None:
                bar.close()


def _restored_problem(scene, comm, dimless, restart: RunState):
    """The problem on its checkpoint's mesh (rebuilt from the spec, checked against the
    fingerprints), in its checkpoint's state."""
    problem = P.Problem(scene, build_mesh(restart.spec, comm, restart.partition), dimless)
    if comm.allgather(checkpoint.fingerprint(problem.mesh)) != restart.fingerprints:
        raise checkpoint.CheckpointError(
            "the mesh rebuilt from the checkpoint's spec and partition differs from the one it "
            "was written on (another gmsh or dolfinx version?): it cannot be continued here")
    problem.ga.set_state(restart.integrator)
    return problem


def restored(out, comm=MPI.COMM_WORLD):
    """The problem of the run folder `out` at its last checkpoint (its scene, mesh and state):
    for measuring what the run did not record."""
    out = Path(out)
    scene = load_scene(out / "scene.toml")
    return _restored_problem(scene, comm, dimensionless(scene), RunState.read(out, comm))


def run_scene(scene, out, t_end_s=None, comm=MPI.COMM_WORLD, progress=True,
              max_wall_s=None) -> dict:
    """Run a scene; returns the summary (also written to out/summary.json). `max_wall_s`: stop
    after the first step that ends this many seconds after the start (status "stopped ... by the
    wall limit", a checkpoint written), e.g. within a batch job's allotment."""
    dimless = dimensionless(scene)
    out = output.prepare(out, scene, dimless, comm)
    t_end = None if scene["numerics"]["steady"] else \
        (t_end_s if t_end_s is not None else scene["numerics"]["t_end"]) / dimless.time
    return _execute(_Run(scene, comm, dimless, out, t_end, max_wall_s=max_wall_s), out,
                    progress and comm.rank == 0)


def resume(out, t_end_s=None, comm=MPI.COMM_WORLD, progress=True, max_wall_s=None) -> dict:
    """Continue the run in `out` from its last checkpoint, to `t_end_s` (default: the end time
    it was started with), writing on into the same folder, for at most `max_wall_s` (as
    `run_scene`); returns the summary. The result is the uninterrupted run's (docs/outputs.md,
    "Checkpoints and restart")."""
    out = Path(out)
    restart = RunState.read(out, comm)
    scene = load_scene(out / "scene.toml")
    dimless = dimensionless(scene)
    t_end = restart.t_end if t_end_s is None else t_end_s / dimless.time
    run = _Run(scene, comm, dimless, out, t_end, restart, max_wall_s)
    t_s = restart.t * dimless.time
    output.record_restart(out, restart.step, t_s, comm)
    output.say(f"restarted from step {restart.step} at t = {t_s:.6g} s, to "
               f"{t_end * dimless.time:.6g} s", comm=comm)
    return _execute(run, out, progress and comm.rank == 0)


def _execute(run, out: Path, progress: bool) -> dict:
    """March (or continue) `run` to its end, then write the summary and the pictures. A write
    that fails (OSError) stops the run with OutputFailure: nothing more is written, the last
    complete checkpoint stays the one to restart from."""
    status, ended = "completed", None
    try:
        try:
            run.solve(run.t_end, progress)
        except RunEnded as err:
            ended = str(err)
        except (StepFailure, WallLimit) as err:
            status = str(err)
        finally:
            run.outputs.close()
    except OSError as err:
        t = run.problem.ga.t * run.problem.dimless.time
        last = (f"the last complete checkpoint is of step {run.checkpointed} (`fibrotaxis run "
                f"--restart {out}` goes on from it)" if run.checkpointed else "no checkpoint yet")
        raise OutputFailure(f"writing the outputs failed at t = {t:.6g} s, step "
                            f"{run.recorder.steps} ({err.strerror or err}: {err.filename}); "
                            f"{last}") from err
    problem, recorder, dimless = run.problem, run.recorder, run.problem.dimless
    error = recorder.error(run.policy)
    summary = {
        "steps": recorder.steps,
        "rejected_steps": recorder.rejected,
        "rejections_by_reason": recorder.rejections_by_reason,
        "newton_iterations": recorder.newton_iterations,
        "newton_iterations_rejected": recorder.newton_iterations_rejected,
        "wall_s": recorder.wall(),
        "t_end_s": problem.ga.t * dimless.time,
        **recorder.summary(),
        "time_error_estimate": error["time_error_estimate"],
        "error": error,
        "dimensionless": dimless.eight(),
        "numbers": dimless.numbers,
        "parameters": problem.scene.as_toml_dict(),
        "versions": output.versions(),
        "status": status,
        # why a completed run ended before t_end (None: it reached t_end)
        "ended": ended,
        "dofs": problem.dofs,
        "extremes": run.extremes,
        "steady_motion": run.motion_verdict(),
        "remeshes": [{**e, "t": e["t"] * dimless.time} for e in run.follower.events]
        if run.follower else [],
    }
    comm = problem.mesh.comm
    output.write_summary(out, summary, comm)
    if problem.scene["outputs"]["pictures"] and recorder.rows:
        from fibrotaxis.analysis.pictures import run_pictures
        run_pictures(problem, out)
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
