"""A finished (or stopped, or killed) run's output folder read back as numbers: what the
figures, the sweeps and `fibrotaxis plot` draw from. Plain files only (docs/outputs.md), no
dolfinx: a folder copied off a cluster reads the same on a laptop."""

from __future__ import annotations

import csv
import json
import tomllib
from pathlib import Path

import numpy as np

__all__ = ["RunData", "moving_average", "windowed_slope"]


class RunData:
    """One output folder. `summary` is None while a run has not ended (or was killed)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if not (self.folder / "scene.toml").is_file():
            raise FileNotFoundError(f"{self.folder} is not a run folder (no scene.toml)")
        self.scene = tomllib.loads((self.folder / "scene.toml").read_text())
        path = self.folder / "summary.json"
        self.summary = json.loads(path.read_text()) if path.is_file() else None

    @property
    def name(self) -> str:
        return self.scene["scene"]["name"]

    @property
    def completed(self) -> bool:
        return self.summary is not None and self.summary["status"] == "completed"

    @property
    def status(self) -> str:
        return "running or killed" if self.summary is None else self.summary["status"]

    def series(self) -> dict[str, np.ndarray]:
        """timeseries.csv, one array per column (empty arrays for a run without steps; no
        columns for a run stopped before it began). A row cut short (a run killed while
        writing it) is left out."""
        path = self.folder / "timeseries.csv"
        if not path.is_file():
            return {}
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            return {}
        whole = [r for r in rows[1:] if len(r) == len(rows[0]) and all(r)]
        return {name: np.array([float(r[i]) for r in whole]) for i, name in enumerate(rows[0])}

    @property
    def steps(self) -> int:
        """The accepted steps timeseries.csv records."""
        return len(self.series().get("t_s", ()))

    def point_sets(self, which: str = "interface") -> list[tuple[float, np.ndarray]]:
        """interface.csv (the solid surface: X, x, y, u_y) or droplet.csv (the c = 1/2 line: x,
        y) as (t [s], points [µm]) at each field-output time, in time order."""
        path = self.folder / f"{which}.csv"
        lines = path.read_text().splitlines()[1:] if path.is_file() else []
        if not lines:       # a run stopped before its first output writes only the header
            return []
        data = np.loadtxt(lines, delimiter=",", ndmin=2)
        times, start = np.unique(data[:, 0], return_index=True)
        return [(float(t), data[data[:, 0] == t, 1:]) for t in times[np.argsort(start)]]

    def fibers(self) -> list[float]:
        """The fiber angles β [deg] of the layer's families (empty without fibers)."""
        if "fibers" not in self.scene["scene"]["physics"]:
            return []
        f = self.scene["fibers"]
        return [float(g["beta_deg"]) for g in [f] + list(f.get("additional", []))]

def moving_average(t: np.ndarray, y: np.ndarray, window: float) -> np.ndarray:
    """The mean of y over the centred time window of width `window` around each t (steps of
    any size; NaNs are left out)."""
    out = np.full_like(y, np.nan, dtype=float)
    for i, ti in enumerate(t):
        sel = (np.abs(t - ti) <= window / 2) & np.isfinite(y)
        if sel.any():
            out[i] = y[sel].mean()
    return out


def windowed_slope(t: np.ndarray, x: np.ndarray, window: float) -> np.ndarray:
    """dx/dt at each t from a least-squares line through the points of the centred window
    (the paper's droplet velocity "from the data of droplet position over time", without the
    step-to-step noise of a finite difference)."""
    out = np.full_like(x, np.nan, dtype=float)
    for i, ti in enumerate(t):
        sel = np.abs(t - ti) <= window / 2
        if sel.sum() >= 3:
            out[i] = np.polyfit(t[sel], x[sel], 1)[0]
    return out
