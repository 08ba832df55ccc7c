"""A run folder that is already there: what it holds, in one line, and moving it aside for
`fibrotaxis run --overwrite`. A run of hours is never written over without being asked. Plain
files, no dolfinx."""

from __future__ import annotations

import csv
import json
import shutil
import tomllib
from pathlib import Path

__all__ = ["held_run", "move_aside"]

#: any of these makes a folder a run's (the checkpoints: checkpoint.json and checkpoint-<step>/)
MARKERS = ("scene.toml", "summary.json", "checkpoint.json")


def held_run(folder) -> str | None:
    """What the run in `folder` is (its scene, status and the time it reached), None when the
    folder holds no run."""
    folder = Path(folder)
    if not folder.is_dir() or not (any((folder / m).exists() for m in MARKERS)
                                   or any(folder.glob("checkpoint-*"))):
        return None
    try:
        name = tomllib.loads((folder / "scene.toml").read_text())["scene"]["name"]
    except (OSError, ValueError, KeyError):
        name = "unknown"
    try:
        summary = json.loads((folder / "summary.json").read_text())
        status = summary["status"] + (f" ({summary['ended']})" if summary.get("ended") else "")
    except (OSError, ValueError, KeyError):
        status = "no summary: killed, or still running"
    reached = _time_reached(folder)
    at = f", t = {reached:.4g} s reached" if reached is not None else ""
    checkpoint = ", a checkpoint" if (folder / "checkpoint.json").is_file() else ""
    return f"scene {name}, {status}{at}{checkpoint}"


def _time_reached(folder: Path) -> float | None:
    """The time of the last row of the run's time series [s]."""
    try:
        with open(folder / "timeseries.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        return float(rows[-1]["t_s"]) if rows else None
    except (OSError, ValueError, KeyError):
        return None


def move_aside(folder) -> Path:
    """Rename the run in `folder` to `<folder>.previous` (replacing an older one there) and
    return that path: the new run starts in an empty folder, and the old one stays whole, one
    rename away, until the user removes it. A rename within one file system is atomic."""
    folder = Path(folder)
    aside = folder.with_name(folder.name + ".previous")
    if aside.exists():
        shutil.rmtree(aside)
    folder.rename(aside)
    return aside
