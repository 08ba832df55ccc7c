"""Exact checkpoints of a time-stepped run, and the restart from one (`fibrotaxis run --restart
DIR`). Knows files and ranks, not physics: the run hands it its parts' states.

A checkpoint holds everything the rest of the run depends on (`RunState`, the one place its
schema is written and read), so that a restarted run continues as the uninterrupted one would,
to round-off: the integrator's state (y_n, ẏ_n, the error estimate's last states, the tracked
J c and its rate, t, Δt), the step the controller chose next and the controller's own state,
the recorder's rows, counters and budgets, the writers' counters, the remeshes so far, and the
mesh's builder spec and cell partition. The mesh is not stored but rebuilt
from its spec: gmsh and the partitioner are deterministic for one spec, one version and one
number of ranks, and a fingerprint of each rank's mesh checks that the rebuilt one is the same.
A restart on another number of ranks is refused.

Layout in the run's folder:

    checkpoint-<step>/rank-<r>.npz   rank r's arrays
    checkpoint-<step>/state.pkl      the rest (rank 0)
    checkpoint.json                  names the last complete checkpoint

Each file is written to a temporary name, synced and renamed; checkpoint.json is replaced only
once every rank's files are in place, and the previous checkpoint is deleted only then. A kill
at any moment therefore leaves checkpoint.json naming a complete checkpoint (or no file).
"""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import pickle
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mpi4py import MPI

from fibrotaxis import compat
from fibrotaxis.run.output import replace_file

__all__ = ["POINTER", "CheckpointError", "Checkpoint", "RunState", "Schedule", "write", "read",
           "fingerprint", "split", "join"]

#: the file naming the last complete checkpoint
POINTER = "checkpoint.json"


class CheckpointError(RuntimeError):
    """No usable checkpoint, or one this run cannot continue (said before any compute)."""


@dataclass
class Checkpoint:
    """What `read` gives: the parts' states (as `write` took them) and this rank's arrays."""
    state: dict
    arrays: dict[str, np.ndarray]


@dataclass
class RunState:
    """A run after an accepted step, as its checkpoint holds it: `write` puts it in the files and
    `read` takes it back, the one place each that knows which part goes where."""
    #: the integrator's `state()`: t, its constants (Δt among them), y_n, ẏ_n, history, tracked
    integrator: dict
    #: this rank's cell partition (offsets, destinations), replayed by the mesh's rebuild
    partition: tuple[np.ndarray, np.ndarray]
    spec: Any                    # the mesh's builder spec
    fingerprints: list[str]      # every rank's `fingerprint` of the mesh, in rank order
    policy: dict                 # the step controller's own state (its attributes)
    dt_next: float | None        # the step the controller chose next
    t_end: float | None          # the end the run was started (or last continued) with
    extremes: dict               # the guard's measures' extremes so far
    recorder: dict               # the recorder's `state()`: rows, counters, budgets
    outputs: dict                # the writers' state: counters, profiles, field parts
    remeshes: list               # the remeshes so far (InterfaceFollower.events)

    @property
    def step(self) -> int:
        """The accepted steps it follows."""
        return self.recorder["steps"]

    @property
    def t(self) -> float:
        return self.integrator["t"]

    def write(self, out: Path, comm=MPI.COMM_WORLD) -> Path:
        """Write it as the checkpoint of its step (collective; the module's `write`)."""
        integrator, arrays = split(self.integrator)
        arrays["partition_offsets"], arrays["partition_cells"] = self.partition
        state = {"integrator": integrator, "policy": self.policy, "dt_next": self.dt_next,
                 "t_end": self.t_end, "extremes": self.extremes, "recorder": self.recorder,
                 "outputs": self.outputs, "remeshes": self.remeshes, "spec": self.spec,
                 "fingerprints": self.fingerprints}
        return write(out, self.step, state, arrays, comm)

    @classmethod
    def read(cls, out: Path, comm=MPI.COMM_WORLD) -> RunState:
        """The last complete checkpoint of the run in `out`, for this rank (collective)."""
        got = read(out, comm)
        state, arrays = got.state, got.arrays
        return cls(integrator=join(state["integrator"], arrays),
                   partition=(arrays["partition_offsets"], arrays["partition_cells"]),
                   spec=state["spec"], fingerprints=state["fingerprints"],
                   policy=state["policy"], dt_next=state["dt_next"], t_end=state["t_end"],
                   # a checkpoint older than the extremes has none
                   extremes=state.get("extremes", {}), recorder=state["recorder"],
                   outputs=state["outputs"], remeshes=state["remeshes"])


def split(integrator: dict) -> tuple[dict, dict[str, np.ndarray]]:
    """An integrator's `state()` → (its scalars, its arrays by name) for the files."""
    scalars = {k: v for k, v in integrator.items() if k not in ("y_n", "ydot_n", "tracked")}
    scalars["history"] = [h for _, h in integrator["history"]]
    arrays = {"y_n": integrator["y_n"], "ydot_n": integrator["ydot_n"]}
    arrays.update({f"history_{k}": y for k, (y, _) in enumerate(integrator["history"])})
    for k, (q, qdot) in enumerate(integrator["tracked"]):
        arrays[f"tracked_{k}"], arrays[f"tracked_rate_{k}"] = q, qdot
    return scalars, arrays


def join(scalars: dict, arrays: dict[str, np.ndarray]) -> dict:
    """The inverse of `split`: an integrator's state from the files."""
    n_tracked = sum(1 for name in arrays if name.startswith("tracked_rate_"))
    return dict(scalars, y_n=arrays["y_n"], ydot_n=arrays["ydot_n"],
                history=[(arrays[f"history_{k}"], h) for k, h in enumerate(scalars["history"])],
                tracked=[(arrays[f"tracked_{k}"], arrays[f"tracked_rate_{k}"])
                         for k in range(n_tracked)])


def fingerprint(mesh) -> str:
    """A hash of this rank's part of the mesh (its node coordinates and cells)."""
    h = hashlib.sha256(np.ascontiguousarray(mesh.geometry.x).tobytes())
    h.update(np.ascontiguousarray(compat.geometry_cells(mesh)).tobytes())
    return h.hexdigest()


class Schedule:
    """When to write: every `every` accepted steps (0: never by count) and every `wall_s`
    seconds of wall time (None: never by time). Rank 0's clock decides for every rank."""

    def __init__(self, every: int, wall_s: float | None, comm=MPI.COMM_WORLD):
        self.every, self.wall_s, self.comm = every, wall_s, comm
        self.last = time.perf_counter()

    def due(self, steps: int) -> bool:
        by_count = bool(self.every) and steps % self.every == 0
        by_time = self.wall_s is not None and time.perf_counter() - self.last >= self.wall_s
        return bool(self.comm.bcast(by_count or by_time, root=0))

    def written(self) -> None:
        self.last = time.perf_counter()


def _sync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write(out: Path, step: int, state: dict, arrays: dict[str, np.ndarray],
          comm=MPI.COMM_WORLD) -> Path:
    """Write a checkpoint of accepted step `step` (collective): this rank's `arrays`, rank 0's
    `state`; then point checkpoint.json at it and delete the previous one."""
    out = Path(out)
    folder = None
    if comm.rank == 0:
        folder = out / f"checkpoint-{step}"
        if folder == _pointed(out):   # the same step again (a restart with nothing to do)
            folder = out / f"checkpoint-{step}-again"
        if folder.exists():           # not pointed to: left by a run killed while writing it
            shutil.rmtree(folder)
        folder.mkdir()
    folder = comm.bcast(folder, root=0)
    replace_file(folder / f"rank-{comm.rank}.npz", lambda f: np.savez(f, **arrays))
    if comm.rank == 0:
        replace_file(folder / "state.pkl", lambda f: pickle.dump(
            dict(state, ranks=comm.size), f, protocol=pickle.HIGHEST_PROTOCOL))
    comm.barrier()
    if comm.rank == 0:
        _sync_dir(folder)
        pointer = {"folder": folder.name, "step": step, "ranks": comm.size,
                   "written": datetime.datetime.now(datetime.timezone.utc).isoformat(
                       timespec="seconds")}
        replace_file(out / POINTER, lambda f: f.write((json.dumps(pointer, indent=1) + "\n").encode()))
        _sync_dir(out)
        for old in out.glob("checkpoint-*"):      # the previous one, and any left half-written
            if old != folder and old.is_dir():
                shutil.rmtree(old)
    comm.barrier()
    return folder


def _pointed(out: Path) -> Path | None:
    try:
        return out / json.loads((out / POINTER).read_text())["folder"]
    except (OSError, ValueError, KeyError):
        return None


def read(out: Path, comm=MPI.COMM_WORLD) -> Checkpoint:
    """The last complete checkpoint of the run in `out`, for this rank (collective)."""
    out = Path(out)
    error = state = None
    if comm.rank == 0:
        folder = _pointed(out)
        if folder is None:
            error = f"no checkpoint in {out} ({POINTER} missing or unreadable)"
        else:
            try:
                with open(folder / "state.pkl", "rb") as f:
                    state = pickle.load(f)
            except (OSError, pickle.UnpicklingError, EOFError) as err:
                error = f"the checkpoint {folder} is unreadable: {err}"
        if state is not None and state["ranks"] != comm.size:
            error = (f"the checkpoint in {out} was written on {state['ranks']} MPI ranks; restart "
                     f"it on as many (mpirun -n {state['ranks']}), not {comm.size}")
    error, state = comm.bcast((error, state), root=0)
    if error:
        raise CheckpointError(error)
    folder = _pointed(out) if comm.rank == 0 else None
    folder = comm.bcast(folder, root=0)
    with np.load(folder / f"rank-{comm.rank}.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return Checkpoint(state, arrays)
