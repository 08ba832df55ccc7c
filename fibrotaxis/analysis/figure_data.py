"""The numbers the figures are drawn from, out of a run folder's point sets and time series
(`rundata.RunData`): the droplet's outline as a polygon, its contact lines, a ridge magnified,
the profiles and windows a panel shows. Plain numpy, no matplotlib: what a figure draws can be
checked, and written as CSV, without drawing it.

Lengths in µm, times in s, as in the folder's files (docs/outputs.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fibrotaxis.analysis.rundata import RunData, moving_average, windowed_slope

__all__ = ["MAGNIFY", "at_time", "outline_polygon", "contact_points", "geometry_um",
           "ridge_profile", "fiber_segments", "profile_picks", "settled_range", "smoothed_history",
           "write_csv"]

#: the paper's insets magnify the solid's deformation 10×
MAGNIFY = 10.0


def at_time(sets, t: float):
    """The (t, points) pair of `sets` whose time is closest to t."""
    return min(sets, key=lambda s: abs(s[0] - t))


def _above(outline: np.ndarray, surface: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The c = 1/2 points in the fluid (the level set also crosses the first solid cells under
    the wetted surface, where c is held at 0) and their heights above the surface."""
    height = outline[:, 1] - np.interp(outline[:, 0], surface[:, 1], surface[:, 2])
    keep = height > -1e-3
    if np.count_nonzero(keep) < 3:
        raise ValueError("fewer than 3 points of the c = 1/2 line above the solid")
    return outline[keep], height[keep]


def outline_polygon(outline: np.ndarray, surface: np.ndarray) -> np.ndarray:
    """The droplet as a closed polygon: its c = 1/2 points (unordered) ordered by angle about
    their centroid (a cap is star-shaped about it), from the right contact line over the top to
    the left one, closed along the deformed surface (rows X, x, y, u_y) between them. ValueError
    when no droplet is left above the surface."""
    points, _ = _above(outline, surface)
    centre = points.mean(axis=0)
    angle = np.arctan2(points[:, 1] - centre[1], points[:, 0] - centre[0])
    order = np.argsort(angle)
    gaps = np.diff(np.r_[angle[order], angle[order][0] + 2 * np.pi])
    start = (int(np.argmax(gaps)) + 1) % len(order)      # the wetted base is the widest gap
    arc = points[np.roll(order, -start)]
    base = surface[(surface[:, 1] > arc[-1, 0]) & (surface[:, 1] < arc[0, 0])][:, 1:3]
    return np.vstack([arc, base, arc[:1]])


def contact_points(outline: np.ndarray, surface: np.ndarray) -> tuple[float, float]:
    """Deformed x of the left and right contact lines: on each side of the droplet's centroid
    the c = 1/2 point nearest the solid surface (rows X, x, y, u_y). ValueError when the line
    does not reach the surface on both sides."""
    points, height = _above(outline, surface)
    middle = points[:, 0].mean()
    sides = [points[:, 0] < middle, points[:, 0] >= middle]
    if not all(side.any() for side in sides):
        raise ValueError("the c = 1/2 line does not reach the surface on both sides")
    return tuple(float(points[side][np.argmin(height[side]), 0]) for side in sides)


def geometry_um(run: RunData) -> tuple[float, float]:
    """The layer's thickness (0 on a rigid wall) and the box length [µm]."""
    geo = run.scene["geometry"]
    return geo.get("solid_thickness", 0.0) * 1e6, geo["box"][0] * 1e6


def ridge_profile(surface: np.ndarray, x_contact: float, half_width: float, H: float,
                  magnify: float = MAGNIFY) -> tuple[np.ndarray, np.ndarray, float]:
    """The solid's surface (rows X, x, y, u_y) near one contact line with its displacement
    magnified: (x, y) of the magnified surface across the window of `half_width` about the
    contact line (to its edges, where the surface reaches them), and the contact line where the
    magnified map puts it."""
    X, x, y = surface[:, 0], surface[:, 1], surface[:, 2]
    xm, ym = X + magnify * (x - X), H + magnify * (y - H)
    X_contact = np.interp(x_contact, x, X)
    x_contact = X_contact + magnify * (x_contact - X_contact)
    sel = np.abs(xm - x_contact) < half_width
    edges = np.clip(x_contact + np.array([-half_width, half_width]), xm[0], xm[-1])
    xs = np.r_[edges[0], xm[sel], edges[1]]
    return xs, np.interp(xs, xm, ym), float(x_contact)


def fiber_segments(betas, H: float, x_positions) -> list[tuple[np.ndarray, np.ndarray]]:
    """(tail, head) of an arrow along each fiber angle β [deg] at mid-layer at each x, its
    height 70 % of the layer's (flat fibers: a length of 2 H)."""
    out = []
    for beta in betas:
        d = np.array([np.cos(np.radians(beta)), np.sin(np.radians(beta))])
        half = 0.35 * H * d / max(abs(d[1]), 0.35)
        out += [(np.array([x, H / 2]) - half, np.array([x, H / 2]) + half) for x in x_positions]
    return out


def profile_picks(n: int, count: int) -> list[int]:
    """Indices of at most `count` of n profiles, evenly spread, the first and last included."""
    return sorted({round(i) for i in np.linspace(0, n - 1, min(count, n))}) if n else []


def settled_range(t: np.ndarray, v: np.ndarray) -> tuple[float, float] | None:
    """Limits showing v after the start-up transient (the first 10 % of the run, which would
    flatten the rest): its 1st to 99th percentile with a margin; None with too few samples."""
    settled = v[(t > 0.1 * t[-1]) & np.isfinite(v)] if t.size else v[:0]
    if settled.size <= 2:
        return None
    lo, hi = np.percentile(settled, [1, 99])
    pad = 0.2 * (hi - lo) + 1e-9
    return float(lo - pad), float(hi + pad)


def smoothed_history(run: RunData, window_s: float | None = None) -> dict[str, np.ndarray]:
    """The time series the figures draw: v_d from a windowed fit of x_c(t) and moving averages
    of the apparent angles (the paper's filtering of the diffuse contact line's noise).
    Default window: 5 % of the run (at least 3 steps)."""
    s = run.series()
    t = s["t_s"]
    if window_s is None:
        window_s = max(0.05 * (t[-1] - t[0]) if t.size else 0.0,
                       3 * np.percentile(np.diff(t), 90) if t.size > 1 else 0.0)
    out = {"t_s": t, "x_c_um": s["x_c_um"], "v_d_um_per_s": windowed_slope(t, s["x_c_um"], window_s),
           "uy_L_um": s["uy_L_um"], "uy_R_um": s["uy_R_um"]}
    for side in "LR":
        out[f"alpha_{side}_avg_deg"] = moving_average(t, s[f"alpha_{side}_deg"], window_s)
    out["window_s"] = np.full_like(t, window_s)
    return out


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> Path:
    """Columns of equal length as a CSV (the numbers a figure draws)."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.8g")
    return Path(path)
