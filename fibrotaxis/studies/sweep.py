"""A sweep: the points of a scene's `[sweep.grid]` (or one point), each an ordinary
`fibrotaxis run` in its own folder, then one gathered CSV. Snakemake
(`scripts/workflow/Snakefile`) schedules the runs, on local cores or a SLURM cluster; this
module is what the workflow and the figure scripts share: the plan, one point's run (fresh,
or resumed from its checkpoint), the gathering, and the Snakemake call.

Folder layout under `out`: `sweep.json` (the plan's configuration), `runs/<point>/` (one run
folder each, docs/outputs.md), `logs/<point>.log`, `sweep.csv` (one row per point),
`.sweep.lock` (held while a sweep runs there)."""

from __future__ import annotations

import contextlib
import csv
import fcntl
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass, field, fields
from pathlib import Path

import tomli_w

from fibrotaxis.analysis.rundata import RunData
from fibrotaxis.scene import SceneError, load, parse_override, sweep_points

__all__ = ["Plan", "point_name", "run_point", "gather", "snakemake", "SweepBusy", "COLUMNS"]

#: the columns from summary.json's `steady_motion` (the steady stop's verdict; empty without it)
STEADY = {"steady_state": "state", "v_steady_um_per_s": "velocity_um_per_s",
          "v_steady_error_um_per_s": "error_um_per_s"}
#: the gathered per-run numbers (sweep.csv), after the swept keys
COLUMNS = ["status", "velocity_um_per_s", "travel_um", "uy_L_um", "uy_R_um", "alpha_L_deg",
           "alpha_R_deg", "zeta", "steps", "rejected_steps", "newton_iterations",
           "newton_iterations_rejected", "wall_s", "dofs",
           "t_end_s", "mass_drift_rel", "energy_increase_max", "min_det_F", "c_min", "c_max",
           *STEADY]
#: the columns that come from summary.json's `extremes`
EXTREMES = ("min_det_F", "c_min", "c_max")


def point_name(overrides: dict) -> str:
    """A folder name for one point: its keys' last parts and values, e.g.
    ``theta_deg-120_beta_deg-60``, a list's items joined by "+"; ``base`` for the scene itself.
    Only letters, digits and ``_.+-``: the name is a path and a Snakemake wildcard."""
    if not overrides:
        return "base"

    def text(value):
        if isinstance(value, float):
            return f"{value:g}"
        if isinstance(value, (list, tuple)):
            return "+".join(text(v) for v in value)
        return re.sub(r"[^A-Za-z0-9_.+-]", "", str(value))

    return "_".join(f"{key.rsplit('.', 1)[-1]}-{text(value)}" for key, value in overrides.items())


@dataclass
class Plan:
    """What to run: `scene` (a built-in name or a TOML path) with the physics blocks `add`
    added and `remove` left out (as `fibrotaxis run --with/--without`) and the overrides `set`
    (a list of "key=value"), at each point of `grid` (dotted key → values; None: the scene's
    own `[sweep.grid]`, or the scene alone where it has none) or at each of `cases` (a list of
    override dicts: points that are no product, e.g. one parameter at a time), to `t_end` [s]
    (None: the scene's), each on `ranks` MPI ranks launched by `launcher` ("{n}": the count),
    each invocation for at most `max_wall_s` of wall time (None: no limit; a point so stopped
    is a result, "stopped ... by the wall limit", resumable by `fibrotaxis run --restart`)."""

    scene: str
    out: Path
    set: list[str] = field(default_factory=list)
    add: list[str] = field(default_factory=list)
    remove: list[str] = field(default_factory=list)
    grid: dict | None = None
    cases: list | None = None
    t_end: float | None = None
    ranks: int = 1
    launcher: str = "mpirun -n {n}"
    max_wall_s: float | None = None

    def __post_init__(self):
        self.out = Path(self.out).resolve()
        if Path(self.scene).is_file():   # Snakemake runs the points from another directory
            self.scene = str(Path(self.scene).resolve())
        if not (isinstance(self.ranks, int) and self.ranks >= 1):
            raise SceneError(f"sweep 'ranks' = {self.ranks!r}: must be an integer >= 1")
        if self.t_end is not None and not self.t_end > 0:
            raise SceneError(f"sweep 't_end' = {self.t_end!r}: must be > 0 (seconds)")
        if self.max_wall_s is not None and not self.max_wall_s > 0:
            raise SceneError(f"sweep 'max_wall_s' = {self.max_wall_s!r}: must be > 0 (seconds)")
        if self.cases is not None:
            points = [dict(case) for case in self.cases]
        elif self.grid is None:
            base = load(self.scene, self.set, self.add, self.remove)
            points = base.sweep_points() if base["sweep"]["grid"] else [{}]
        else:
            points = sweep_points({"sweep": {"grid": self.grid}})
        self.points = {point_name(p): p for p in points}
        if len(self.points) != len(points):
            raise SceneError(f"sweep of {self.scene}: two points share a folder name")
        # a wrong key, value or block stops here, before any run; each point is validated with
        # its own values, which may give a key that an added block needs
        self.scenes = {name: self._point_scene(p) for name, p in self.points.items()}

    def _point_scene(self, point: dict):
        overrides = {**dict(parse_override(s) for s in self.set), **point}
        try:
            return load(self.scene, overrides, self.add, self.remove)
        except SceneError as err:
            raise SceneError(f"sweep point {point}: {err}" if point else str(err)) from None

    @classmethod
    def from_config(cls, config: dict) -> "Plan":
        known = {f.name for f in fields(cls)}
        wrong = sorted(set(config) - known)
        if wrong:
            raise SceneError(f"sweep configuration: unknown key(s) {wrong}; allowed {sorted(known)}")
        return cls(**config)

    def config(self) -> dict:
        return {"scene": self.scene, "out": str(self.out), "set": list(self.set),
                "add": list(self.add), "remove": list(self.remove), "grid": self.grid,
                "cases": self.cases, "t_end": self.t_end, "ranks": self.ranks,
                "launcher": self.launcher, "max_wall_s": self.max_wall_s}

    def write(self) -> Path:
        """`out/sweep.json`: the configuration Snakemake reads (--configfile)."""
        self.out.mkdir(parents=True, exist_ok=True)
        path = self.out / "sweep.json"
        path.write_text(json.dumps(self.config(), indent=2) + "\n")
        return path

    def folder(self, name: str) -> Path:
        return self.out / "runs" / name

    def scene_text(self, name: str) -> str:
        """The point's scene as it will run, but for its `[outputs]` (what it writes and how
        often it checkpoints do not change the result): what a rerun is triggered by."""
        return _results_text(self.scenes[name].as_toml_dict())

    def runs(self) -> dict[str, RunData]:
        """The points' run folders that exist."""
        return {name: RunData(self.folder(name)) for name in self.points
                if (self.folder(name) / "scene.toml").is_file()}

    def end_time(self, name: str) -> float | None:
        """The point's end time [s]: the plan's, else its scene's (None: run to steady)."""
        numerics = self.scenes[name]["numerics"]
        if self.t_end is not None:
            return self.t_end
        return None if numerics["steady"] else numerics["t_end"]

    def command(self, name: str, restart: bool) -> list[str]:
        exe = [sys.executable, "-m", "fibrotaxis.cli"]
        if self.ranks > 1:
            exe = shlex.split(self.launcher.format(n=self.ranks)) + exe
        # always explicit: a restart otherwise goes to the end time its checkpoint was run to
        end = self.end_time(name)
        limits = ["--t-end", repr(end)] if end is not None else []
        if self.max_wall_s is not None:
            limits += ["--max-wall", repr(self.max_wall_s)]
        if restart:
            return exe + ["run", "--restart", str(self.folder(name))] + limits
        sets = [a for key, value in self.points[name].items()
                for a in ("--set", f"{key}={_toml_value(value)}")]
        blocks = [a for b in self.add for a in ("--with", b)] + \
            [a for b in self.remove for a in ("--without", b)]
        return exe + ["run", self.scene, *blocks, *sum((["--set", s] for s in self.set), []),
                      *sets, "--out", str(self.folder(name)), *limits]


#: [scene] keys of prose added since sweeps were run: a run whose scene differs in them alone
#: is the same run (the description, older, stays in what triggers a rerun, as it always was)
PROSE = ("unresolved",)


def _results_text(scene: dict) -> str:
    kept = {k: v for k, v in scene.items() if k != "outputs"}
    kept["scene"] = {k: v for k, v in kept["scene"].items() if k not in PROSE}
    return tomli_w.dumps(kept)


def holds_scene(folder: Path, scene) -> bool:
    """Whether the run folder `folder` ran `scene` (a Scene), `[outputs]` aside. The folder's
    scene is loaded as a scene is, so that a key added since with its default does not count."""
    path = Path(folder) / "scene.toml"
    try:
        ran = load(path) if path.is_file() else None
    except SceneError:                        # a key since renamed or a range since narrowed
        ran = None
    return ran is not None and \
        _results_text(ran.as_toml_dict()) == _results_text(scene.as_toml_dict())


def _toml_value(value) -> str:
    return tomli_w.dumps({"v": value})[4:].strip()


#: what an MPI initialisation (an Open MPI singleton: a figure script builds its problem)
#: puts into the environment, which its subprocesses inherit; an mpirun started with it exits
#: with status 1 at once, printing nothing. The user's own settings (other OMPI_MCA_*,
#: OMPI_ALLOW_RUN_AS_ROOT*) are kept.
_MPI_INITIALISED = re.compile(r"(PMIX_|PRTE_|OMPI_APP_CTX_|OMPI_COMM_WORLD_|OMPI_UNIVERSE_SIZE|"
                              r"OMPI_MCA_(ess|pmix|orte_launch|orte_precondition_transports|"
                              r"orte_ess_num_procs)$)")


def launch_environment(**extra) -> dict:
    """The environment the runs and Snakemake are started with: this process's, without what
    an MPI initialisation put there (in this process or in one it descends from, such as
    pytest's workers), plus `extra`."""
    env = {k: v for k, v in os.environ.items() if not _MPI_INITIALISED.match(k)}
    return dict(env, **extra)


def run_point(plan: Plan, name: str, log: Path | None = None) -> int:
    """Run one point: resumed from its checkpoint when its folder holds one of the same scene
    (a killed job goes on where it stopped), else from the start in an emptied folder. Exit
    status: 0 completed, 1 stopped early (its summary says why: a result, not an error of the
    sweep), anything else a failure."""
    folder = plan.folder(name)
    same = (folder / "checkpoint.json").is_file() and holds_scene(folder, plan.scenes[name])
    if folder.exists() and not same:
        shutil.rmtree(folder)
    cmd = plan.command(name, restart=same)
    if log is None:
        return subprocess.run(cmd, env=launch_environment()).returncode
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "a") as f:
        f.write(f"$ {shlex.join(cmd)}\n")
        f.flush()
        status = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT,
                                env=launch_environment(PYTHONUNBUFFERED="1")).returncode
        f.write(f"[exit status {status}]\n")
    return status


def _last(series: dict, name: str) -> float:
    values = series.get(name)
    return float(values[-1]) if values is not None and values.size else float("nan")


def gather(plan: Plan, path: Path | None = None) -> list[dict]:
    """One row per point (in the plan's order): the swept values and the run's numbers
    (end-of-run ridges and angles, `summary.json`'s velocity and costs); written to `path`
    (default `out/sweep.csv`). A point without a summary is reported as not run."""
    rows = []
    runs = plan.runs()
    for name, point in plan.points.items():
        row = {"point": name, **point}
        run = runs.get(name)
        if run is None or run.summary is None:
            row.update({c: float("nan") for c in COLUMNS}, status="not run" if run is None
                       else run.status)
        else:
            s, series = run.summary, run.series()
            row.update({c: s.get(c, float("nan")) for c in COLUMNS})
            row.update({c: _last(series, c) for c in ("uy_L_um", "uy_R_um", "alpha_L_deg",
                                                      "alpha_R_deg")})
            row["zeta"] = s["dimensionless"].get("zeta", float("nan"))
            row.update({c: s.get("extremes", {}).get(c, float("nan")) for c in EXTREMES})
            verdict = s.get("steady_motion") or {}
            row.update({c: verdict.get(key, "" if c == "steady_state" else float("nan"))
                        for c, key in STEADY.items()})
        rows.append(row)
    path = Path(path) if path else plan.out / "sweep.csv"
    with open(path, "w", newline="") as f:
        keys = list(dict.fromkeys(k for point in plan.points.values() for k in point))
        writer = csv.DictWriter(f, fieldnames=["point", *keys, *COLUMNS], restval="")
        writer.writeheader()
        writer.writerows(rows)
    return rows


#: scripts/workflow/Snakefile of a checkout (the workflow is not installed with the package)
SNAKEFILE = Path(__file__).resolve().parents[2] / "scripts" / "workflow" / "Snakefile"


class SweepBusy(RuntimeError):
    """Another sweep started through this module runs in the same folder."""


#: held (flock) by the sweep running in a folder; the kernel releases it when that process
#: dies, however it dies
SWEEP_LOCK = ".sweep.lock"


@contextlib.contextmanager
def _only_sweep(out: Path):
    """This process's exclusive hold on the folder `out`, or SweepBusy."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / SWEEP_LOCK, "w") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise SweepBusy(f"another sweep is running in {out}: wait for it to end, or give "
                            "this one another output folder") from None
        yield


def snakemake(plan: Plan, jobs: int = 1, extra=(), snakefile: Path = SNAKEFILE) -> int:
    """Run the plan's missing points through Snakemake on `jobs` cores (each point takes
    `plan.ranks` of them) and gather them; the exit status of Snakemake. A sweep killed
    before (SIGKILL, a job's time limit) leaves Snakemake's lock in the folder, and Snakemake
    would refuse to start: with the folder held, no other sweep of this module runs there, so
    that lock is stale and is removed (`--unlock`). SweepBusy if another one runs there."""
    config = plan.write()
    base = [sys.executable, "-m", "snakemake", "--snakefile", str(snakefile), "--configfile",
            str(config), "--directory", str(plan.out)]
    with _only_sweep(plan.out):
        if any((plan.out / ".snakemake" / "locks").glob("*.lock")):
            subprocess.run(base + ["--unlock"], env=launch_environment(), check=True,
                           capture_output=True)
        cmd = base + ["--cores", str(jobs), "--rerun-incomplete", "--keep-going",
                      "--quiet", "rules", "host", *extra]
        return subprocess.run(cmd, env=launch_environment()).returncode
