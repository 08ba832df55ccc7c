"""Output folders: every folder records the scene as run, the dimensionless numbers, the
versions and the git revision that produced it. Rank 0 writes and prints."""

from __future__ import annotations

import datetime
import json
import platform
import subprocess
import sys
from pathlib import Path

import tomli_w
from mpi4py import MPI

import fibrotaxis

__all__ = ["say", "versions", "git_revision", "prepare"]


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


def versions() -> dict:
    import basix
    import dolfinx
    import ffcx
    import gmsh
    import mpi4py
    import numpy
    import petsc4py
    import ufl

    from . import compat
    return {
        "fibrotaxis": fibrotaxis.__version__, "git_revision": git_revision(),
        "dolfinx": dolfinx.__version__, "ufl": ufl.__version__, "basix": basix.__version__,
        "ffcx": ffcx.__version__, "petsc4py": petsc4py.__version__, "mpi4py": mpi4py.__version__,
        "gmsh": ".".join(map(str, compat.gmsh_version())), "numpy": numpy.__version__,
        "python": platform.python_version(), "mpi_ranks": MPI.COMM_WORLD.size,
    }


def prepare(out: str | Path, scene, dimensionless, comm=MPI.COMM_WORLD) -> Path:
    """Create `out` and write `scene.toml` (the scene as run) and `run.json` (versions, git
    revision, dimensionless numbers, command line, date)."""
    out = Path(out)
    if comm.rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        (out / "scene.toml").write_text(tomli_w.dumps(scene.as_toml_dict()))
        record = {"scene": scene.name, "command": sys.argv,
                  "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                  "versions": versions(), "dimensionless": dimensionless.as_dict()}
        (out / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    comm.barrier()
    return out
