"""Writers of a run's output folder (the contract: docs/outputs.md). Every folder records the
scene as run, the dimensionless numbers, the versions and the git revision that produced it.
Rank 0 writes the text files and prints; the XDMF files are collective."""

from __future__ import annotations

import csv
import datetime
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
import tomli_w
from dolfinx.io import XDMFFile
from mpi4py import MPI

import fibrotaxis

from fibrotaxis import compat
from fibrotaxis.scene import SceneError

__all__ = ["OutputError", "say", "versions", "git_revision", "prepare", "write_summary",
           "record_restart", "replace_file", "write_mesh", "TimeSeriesWriter", "ProfileWriter",
           "RunOutputs"]


class OutputError(SceneError):
    """The output folder cannot be written (said before any compute, like a scene error)."""


def say(*args, comm=MPI.COMM_WORLD, **kwargs) -> None:
    """print on rank 0 only."""
    if comm.rank == 0:
        print(*args, **kwargs, flush=True)


def git_revision() -> str:
    """The source tree's commit (with "-dirty" if modified), or "unknown" outside git."""
    here = Path(fibrotaxis.__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def blas_library() -> str:
    """The BLAS this process has loaded (the shared object libblas.so.3 resolves to, e.g.
    Debian's reference BLAS or OpenBLAS), or "unknown"."""
    try:
        maps = Path("/proc/self/maps").read_text()
    except OSError:
        return "unknown"
    paths = {line.split()[-1] for line in maps.splitlines() if "blas" in line.split("/")[-1]}
    return ", ".join(sorted(str(Path(p).resolve()) for p in paths)) or "unknown"


def versions() -> dict:
    import basix
    import dolfinx
    import ffcx
    import gmsh
    import mpi4py
    import numpy
    import petsc4py
    import ufl
    return {
        "fibrotaxis": fibrotaxis.__version__, "git_revision": git_revision(),
        "dolfinx": dolfinx.__version__, "ufl": ufl.__version__, "basix": basix.__version__,
        "ffcx": ffcx.__version__, "petsc4py": petsc4py.__version__, "mpi4py": mpi4py.__version__,
        "gmsh": ".".join(map(str, compat.gmsh_version())), "numpy": numpy.__version__,
        "python": platform.python_version(), "mpi_ranks": MPI.COMM_WORLD.size,
        "blas": blas_library(),
    }


def prepare(out: str | Path, scene, dimensionless, comm=MPI.COMM_WORLD) -> Path:
    """Create `out` and write `scene.toml` (the scene as run) and `run.json` (versions, git
    revision, dimensionless numbers, command line, date)."""
    out = Path(out)
    error = None
    if comm.rank == 0:
        try:
            out.mkdir(parents=True, exist_ok=True)
            (out / "scene.toml").write_text(tomli_w.dumps(scene.as_toml_dict()))
            record = {"scene": scene.name, "command": sys.argv, "date": _now(),
                      "versions": versions(), "dimensionless": dimensionless.as_dict()}
            (out / "run.json").write_text(json.dumps(record, indent=2) + "\n")
        except OSError as err:
            error = f"cannot write the output folder {out}: {err.strerror or err}"
    error = comm.bcast(error, root=0)
    if error:
        raise OutputError(error)
    return out


def record_restart(out: Path, step: int, t_s: float, comm=MPI.COMM_WORLD) -> None:
    """Add a restart (from accepted step `step`, at t_s) to run.json's `restarts`."""
    if comm.rank == 0:
        path = out / "run.json"
        record = json.loads(path.read_text())
        record.setdefault("restarts", []).append({
            "step": step, "t_s": t_s, "command": sys.argv, "date": _now(), "versions": versions()})
        _write_text(path, json.dumps(record, indent=2) + "\n")
    comm.barrier()


def write_summary(out: Path, summary: dict, comm=MPI.COMM_WORLD) -> None:
    """summary.json, replaced atomically (a killed run leaves the previous one whole)."""
    if comm.rank == 0:
        _write_text(out / "summary.json", json.dumps(summary, indent=2, default=_jsonable) + "\n")


def replace_file(path: Path, write) -> None:
    """Write `path` through `write(binary file)` under a temporary name, sync it, rename it: a
    kill at any moment leaves the old file or the new one, whole."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        write(f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _write_text(path: Path, text: str) -> None:
    replace_file(path, lambda f: f.write(text.encode()))


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _jsonable(x):
    if isinstance(x, tuple):
        return list(x)
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    raise TypeError(type(x))


def write_mesh(meshdata, path: str | Path) -> Path:
    """The mesh with its cell and facet tags, in one XDMF file (collective)."""
    mesh = meshdata.mesh
    tdim = mesh.topology.dim
    mesh.topology.create_connectivity(tdim - 1, tdim)
    path = Path(path)
    with XDMFFile(mesh.comm, str(path), "w") as xdmf:
        xdmf.write_mesh(mesh)
        compat.write_meshtags(xdmf, meshdata.cell_tags, mesh)
        compat.write_meshtags(xdmf, meshdata.facet_tags, mesh)
    return path


class TimeSeriesWriter:
    """timeseries.csv: one row per accepted step, the columns in a fixed order, flushed after
    every row (rank 0). `rows`: written first (a restart's rows up to its checkpoint: a killed
    run may have written more)."""

    def __init__(self, path: Path, columns: list[str], comm=MPI.COMM_WORLD, rows=()):
        self.columns = columns
        self.file = open(path, "w", newline="") if comm.rank == 0 else None
        if self.file is not None:
            self.writer = csv.writer(self.file)
            self.writer.writerow(columns)
        for row in rows:
            self.write(row)

    def write(self, row: dict) -> None:
        if self.file is not None:
            # a checkpoint's rows may predate a column: NaN there
            self.writer.writerow([f"{row.get(name, math.nan):.10g}" for name in self.columns])
            self.file.flush()

    def close(self) -> None:
        if self.file is not None:
            self.file.close()


class ProfileWriter:
    """A CSV of point sets at the field-output times, lengths in µm (rank 0 writes at the end):
    interface.csv, the solid surface (reference x, deformed x, y, u_y); droplet.csv, the
    droplet's c = 1/2 line (deformed x, y; unordered points)."""

    def __init__(self, path: Path, columns: list[str], length_um: float, comm=MPI.COMM_WORLD):
        self.path, self.columns, self.L_um, self.rank0 = path, columns, length_um, comm.rank == 0
        self.profiles = []

    def add(self, t_s: float, points: np.ndarray) -> None:
        """`points`: one row per point, lengths in R."""
        self.profiles.append((t_s, points))

    def close(self) -> None:
        if not self.rank0:
            return
        with open(self.path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t_s"] + [f"{name}_um" for name in self.columns])
            for t, points in self.profiles:
                for row in points:
                    w.writerow([f"{t:.8g}"] + [f"{v * self.L_um:.8g}" for v in row])


class RunOutputs:
    """The writers of one run, fed after every accepted step: the time series, a droplet run's
    point sets and `fields` (a `fibrotaxis.run.fields.FieldSeries`, None without field output),
    every `every` steps and at the end. `state`: a restart's (`state()` of the run it
    continues): the time series is rewritten up to the checkpoint."""

    def __init__(self, recorder, out: Path, every: int, fields=None, state: dict | None = None):
        comm = recorder.problem.mesh.comm
        self.recorder, self.every, self.fields, self.steps = recorder, every, fields, 0
        self.series = TimeSeriesWriter(out / "timeseries.csv", recorder.columns, comm,
                                       recorder.rows)
        L_um = recorder.d.length * 1e6
        #: a droplet run's point sets at the field times: the solid surface and the c = 1/2 line
        self.profiles = {} if not hasattr(recorder, "surface") else {
            "profiles": (recorder.surface, ProfileWriter(
                out / "interface.csv", ["X", "x", "y", "uy"], L_um, comm)),
            "outlines": (recorder.outline, ProfileWriter(
                out / "droplet.csv", ["x", "y"], L_um, comm))}
        if state is not None:
            self.steps = state["steps"]
            for key, (_, writer) in self.profiles.items():
                writer.profiles = state.get(key, [])

    def state(self) -> dict:
        return dict({"steps": self.steps}, **(self.fields.state() if self.fields else {}),
                    **{key: list(writer.profiles) for key, (_, writer) in self.profiles.items()})

    def rebind(self, problem) -> None:
        """Go on with a rebuilt problem (the recorder already measures it): its fields go to a
        new part."""
        if self.fields is not None:
            self.fields.rebind(problem)

    def __call__(self, row: dict) -> None:
        self.series.write(row)
        self.steps += 1
        if self.every and self.steps % self.every == 0:
            self._write_fields()

    def _write_fields(self) -> None:
        t = self.recorder.problem.ga.t
        self.fields.write(t)
        for measure, writer in self.profiles.values():
            writer.add(t * self.recorder.d.time, measure())

    def close(self) -> None:
        """The final state's fields (always), then close the files."""
        if self.every and self.steps and self.fields.written_at != self.recorder.problem.ga.t:
            self._write_fields()
        self.series.close()
        for _, writer in self.profiles.values():
            writer.close()
