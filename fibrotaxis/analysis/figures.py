"""The paper's figures, drawn from run folders (`rundata.RunData`) with matplotlib; no dolfinx,
so they redraw anywhere from copied outputs (`fibrotaxis plot DIR`, the figure scripts).

Geometry is drawn at true scale; only the ridge insets magnify the solid's displacement
(×`MAGNIFY`, as the paper's insets), and there the fluid is left out, so a high ridge never
shows the droplet overhanging it."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from fibrotaxis.analysis.rundata import RunData, moving_average, windowed_slope

os.environ.setdefault("MPLBACKEND", "Agg")

__all__ = ["MAGNIFY", "outline_polygon", "contact_points", "mechanism_figure", "durotaxis_figure",
           "velocity_diagram", "sweep_curve", "ridges_figure", "history_plot", "channel_plot",
           "plot_run", "smoothed_history", "geometry_um", "write_csv", "draw_state", "draw_ridge"]

#: the paper's insets magnify the solid's deformation 10×
MAGNIFY = 10.0
LIQUID, SOLID = "#6baed6", "#fdd0a2"


def _plt():
    import matplotlib.pyplot as plt
    return plt


def _above(outline: np.ndarray, surface: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The c = 1/2 points in the fluid (the level set also crosses the first solid cells under
    the wetted surface, where c is held at 0) and their heights above the surface."""
    height = outline[:, 1] - np.interp(outline[:, 0], surface[:, 1], surface[:, 2])
    keep = height > -1e-3
    return outline[keep], height[keep]


def outline_polygon(outline: np.ndarray, surface: np.ndarray) -> np.ndarray:
    """The droplet as a closed polygon: its c = 1/2 points (unordered) ordered by angle about
    their centroid (a cap is star-shaped about it), from the right contact line over the top to
    the left one, closed along the deformed surface (rows X, x, y, u_y) between them."""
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
    the c = 1/2 point nearest the solid surface (rows X, x, y, u_y)."""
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


def _at(sets, t):
    """The point set of `sets` ((t, points) pairs) closest to time t."""
    return min(sets, key=lambda s: abs(s[0] - t))


def _fiber_arrows(ax, betas, H, x_positions):
    for beta in betas:
        d = np.array([np.cos(np.radians(beta)), np.sin(np.radians(beta))])
        half = 0.35 * H * d / max(abs(d[1]), 0.35)
        for x in x_positions:
            ax.annotate("", xy=(x + half[0], H / 2 + half[1]), xytext=(x - half[0], H / 2 - half[1]),
                        arrowprops=dict(arrowstyle="->", lw=1.2, color="black"))


def draw_state(ax, run: RunData, t: float, fibers: bool = True, title: str = "") -> float:
    """The layer and the droplet at the field-output time nearest t, at true scale; returns
    that time."""
    H, L = geometry_um(run)
    t_s, surface = _at(run.point_sets("interface"), t)
    ax.fill(np.r_[surface[:, 1], L, 0.0], np.r_[surface[:, 2], 0.0, 0.0], color=SOLID,
            ec="#a6611a", lw=0.8)
    outlines = run.point_sets("droplet")
    if outlines:
        poly = outline_polygon(_at(outlines, t)[1], surface)
        ax.fill(poly[:, 0], poly[:, 1], color=LIQUID, ec="#08519c", lw=1.0)
    if fibers:
        _fiber_arrows(ax, run.fibers(), H, np.linspace(0.06, 0.94, 9) * L)
    ax.set_aspect("equal")
    ax.set_xlim(0, L)
    ax.set_ylim(0, None)
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("y [µm]")
    ax.set_title(title or f"t = {t_s:.3g} s", fontsize=10)
    return t_s


def draw_ridge(ax, surface: np.ndarray, x_contact: float, half_width: float, H: float,
               magnify: float = MAGNIFY, fibers=(), title: str = "") -> None:
    """The solid around one contact line with its displacement magnified (fluid left out)."""
    X, x, y = surface[:, 0], surface[:, 1], surface[:, 2]
    xm, ym = X + magnify * (x - X), H + magnify * (y - H)
    X_contact = np.interp(x_contact, x, X)       # the contact line where the magnified map puts it
    x_contact = X_contact + magnify * (x_contact - X_contact)
    sel = np.abs(xm - x_contact) <= half_width
    ax.fill(np.r_[xm[sel], xm[sel][-1], xm[sel][0]], np.r_[ym[sel], 0, 0], color=SOLID,
            ec="#a6611a", lw=1.0)
    ax.axvline(x_contact, color="#08519c", lw=0.8, ls=":")
    _fiber_arrows(ax, fibers, H, [x_contact - 0.5 * half_width, x_contact + 0.5 * half_width])
    ax.set_xlim(x_contact - half_width, x_contact + half_width)
    ax.set_ylim(0, max(ym[sel].max(), H) + 0.2 * H)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)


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


def _profiles_panel(ax, run: RunData, count: int = 5) -> None:
    profiles = run.point_sets("interface")
    picks = sorted({round(i) for i in np.linspace(0, len(profiles) - 1, min(count, len(profiles)))})
    cmap = _plt().get_cmap("viridis")
    for j, i in enumerate(picks):
        t, prof = profiles[i]
        ax.plot(prof[:, 1], prof[:, 3], color=cmap(j / max(len(picks) - 1, 1)), label=f"t = {t:.3g} s")
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("$u_y$ [µm]")
    ax.legend(fontsize=7)


def _velocity_panel(ax, hist, angles: bool = True) -> None:
    ax.plot(hist["t_s"], hist["v_d_um_per_s"], color="black", label="$v_d$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$v_d$ [µm/s]")
    if angles:
        ax2 = ax.twinx()
        ax2.plot(hist["t_s"], hist["alpha_L_avg_deg"], color="#d6604d", label=r"$\alpha_L$")
        ax2.plot(hist["t_s"], hist["alpha_R_avg_deg"], color="#4393c3", label=r"$\alpha_R$")
        ax2.set_ylabel("apparent angle [deg] (moving average)")
        ax2.legend(fontsize=7, loc="lower right")


def mechanism_figure(run: RunData, path: str | Path, magnify: float = MAGNIFY) -> Path:
    """Figs. 3 and 5: (A) the droplet at the first field time with the ridges magnified in
    insets, (B) at the last, (C) u_y along the surface at several times, (D) v_d(t) and the
    apparent angles' moving averages."""
    plt = _plt()
    H, L = geometry_um(run)
    profiles, outlines = run.point_sets("interface"), run.point_sets("droplet")
    fig = plt.figure(figsize=(11, 8.5))
    grid = fig.add_gridspec(3, 4, height_ratios=[0.8, 0.8, 1.2])
    ax_a = fig.add_subplot(grid[0, :2])
    t_a = draw_state(ax_a, run, profiles[0][0], title=f"(A) t = {profiles[0][0]:.3g} s")
    ax_b = fig.add_subplot(grid[1, :2])
    draw_state(ax_b, run, profiles[-1][0], title=f"(B) t = {profiles[-1][0]:.3g} s")
    surface = _at(profiles, t_a)[1]
    if outlines and H > 0:     # the ridges' insets: a deformable layer only
        xl, xr = contact_points(_at(outlines, t_a)[1], surface)
        for k, (xc, side) in enumerate(((xl, "left"), (xr, "right"))):
            draw_ridge(fig.add_subplot(grid[0, 2 + k]), surface, xc, 2.5 * H, H, magnify,
                       run.fibers(), f"(A) {side} ridge, u ×{magnify:g}")
        last = profiles[-1][1]
        xl, xr = contact_points(_at(outlines, profiles[-1][0])[1], last)
        for k, (xc, side) in enumerate(((xl, "left"), (xr, "right"))):
            draw_ridge(fig.add_subplot(grid[1, 2 + k]), last, xc, 2.5 * H, H, magnify,
                       run.fibers(), f"(B) {side} ridge, u ×{magnify:g}")
    _profiles_panel(fig.add_subplot(grid[2, :2]), run)
    ax_c = fig.axes[-1]
    ax_c.set_title("(C) $u_y$ along the fluid-solid interface", fontsize=10)
    ax_d = fig.add_subplot(grid[2, 2:])
    _velocity_panel(ax_d, smoothed_history(run))
    ax_d.set_title("(D) droplet velocity and apparent angles", fontsize=10)
    fig.suptitle(f"{run.name}: θ = {run.scene['wetting']['theta_deg']:g}°, "
                 f"β = {', '.join(f'{b:g}°' for b in run.fibers()) or 'none'}", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def durotaxis_figure(run: RunData, path: str | Path) -> Path:
    """Fig. 4: (A) the droplet at the start (outline) and at the end (filled), (B) u_y along
    the surface at two times, (C) v_d(t)."""
    plt = _plt()
    profiles, outlines = run.point_sets("interface"), run.point_sets("droplet")
    fig = plt.figure(figsize=(10, 7))
    grid = fig.add_gridspec(2, 2)
    ax_a = fig.add_subplot(grid[0, :])
    t_end = draw_state(ax_a, run, profiles[-1][0], fibers=False)
    if outlines:
        poly = outline_polygon(outlines[0][1], profiles[0][1])
        ax_a.plot(poly[:, 0], poly[:, 1], color="black", lw=1.2, label=f"t = {outlines[0][0]:.3g} s")
        ax_a.legend(fontsize=8)
    ax_a.set_title(f"(A) droplet at the start (black) and at t = {t_end:.3g} s", fontsize=10)
    ax_b = fig.add_subplot(grid[1, 0])
    _profiles_panel(ax_b, run, count=2)
    ax_b.set_title("(B) $u_y$ along the interface", fontsize=10)
    ax_c = fig.add_subplot(grid[1, 1])
    _velocity_panel(ax_c, smoothed_history(run), angles=False)
    ax_c.set_title("(C) droplet velocity", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def velocity_diagram(theta: np.ndarray, beta: np.ndarray, v: np.ndarray, path: str | Path,
                     failed=()) -> Path:
    """Fig. 6A: v over the (β, θ) plane, circles at the runs over a linearly interpolated colour
    field, the symmetry lines β = 90° (v changes sign) and θ = 90°, and the lines θ = β and
    θ = β + 90° near which the paper finds |v| largest. `failed`: (θ, β) of runs that stopped."""
    import matplotlib.tri as mtri
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 5))
    vmax = float(np.nanmax(np.abs(v))) if v.size else 1.0
    vmax = vmax or 1.0
    if v.size >= 3 and np.ptp(beta) > 0 and np.ptp(theta) > 0:
        tri = mtri.Triangulation(beta, theta)
        field = ax.tricontourf(tri, v, levels=np.linspace(-vmax, vmax, 21), cmap="RdBu_r")
    else:
        field = None
    dots = ax.scatter(beta, theta, c=v, cmap="RdBu_r", vmin=-vmax, vmax=vmax, s=60, ec="black",
                      zorder=3)
    for th, be in failed:
        ax.plot(be, th, "kx", ms=9, mew=2, zorder=4)
    fig.colorbar(field or dots, ax=ax, label="v [µm/s] (+x to the right)")
    b = np.linspace(0, 180, 2)
    ax.plot(b, b, "k--", lw=0.8, label=r"$\theta = \beta$")
    ax.plot(b, b + 90, "k-.", lw=0.8, label=r"$\theta = \beta + 90°$")
    ax.axvline(90, color="gray", lw=0.8)
    ax.axhline(90, color="gray", lw=0.8)
    ax.set_xlim(-5, 185)
    ax.set_ylim(min(theta.min(initial=45), 45) - 5, max(theta.max(initial=135), 135) + 5)
    ax.set_xlabel(r"fiber angle $\beta$ [deg]")
    ax.set_ylabel(r"contact angle $\theta$ [deg]")
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title("droplet velocity over the θ-β plane" + (" (x: stopped)" if failed else ""),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def sweep_curve(x: np.ndarray, v: np.ndarray, path: str | Path, xlabel: str, title: str,
                logx: bool = False, failed=()) -> Path:
    """Figs. 6B and 6C: v against one swept parameter (failed runs as crosses on the axis)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    order = np.argsort(x)
    ax.plot(x[order], v[order], "o-", color="black")
    for xf in failed:
        ax.plot(xf, 0.0, "rx", ms=9, mew=2)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("v [µm/s]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def ridges_figure(runs: list[tuple[str, RunData]], path: str | Path,
                  magnify: float = MAGNIFY) -> Path:
    """Fig. 6D: the left and right ridges (solid only, u ×`magnify`) at the end of each run,
    one row per (label, run)."""
    plt = _plt()
    fig, axes = plt.subplots(len(runs), 2, figsize=(8, 2.6 * len(runs)), squeeze=False)
    for row, (label, run) in zip(axes, runs):
        H, _ = geometry_um(run)
        t, surface = run.point_sets("interface")[-1]
        xl, xr = contact_points(_at(run.point_sets("droplet"), t)[1], surface)
        for ax, xc, side in ((row[0], xl, "left"), (row[1], xr, "right")):
            draw_ridge(ax, surface, xc, 2.5 * H, H, magnify, run.fibers(),
                       f"{label}: {side} ridge at t = {t:.3g} s, u ×{magnify:g}")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def history_plot(run: RunData, path: str | Path) -> Path:
    """A droplet run's time series: velocity, apparent angles, triple-point displacements."""
    plt = _plt()
    s = run.series()
    t = s["t_s"]
    fig, ax = plt.subplots(3, 1, figsize=(6, 8), sharex=True)
    ax[0].plot(t[1:], s["v_um_per_s"][1:])
    ax[0].set_ylabel("droplet velocity [µm/s]")
    settled = s["v_um_per_s"][t > 0.1 * t[-1]]  # the start-up transient would flatten the rest
    if settled.size > 2:
        lo, hi = np.percentile(settled, [1, 99])
        pad = 0.2 * (hi - lo) + 1e-9
        ax[0].set_ylim(lo - pad, hi + pad)
    for side in "LR":
        ax[1].plot(t, s[f"alpha_{side}_deg"], label=f"alpha_{side}")
        ax[2].plot(t, s[f"uy_{side}_um"], label=f"{'left' if side == 'L' else 'right'} triple point")
    ax[1].set_ylabel("apparent angle [deg]")
    ax[2].set_ylabel("u_y [µm]")
    ax[2].set_xlabel("t [s]")
    for a in ax[1:]:
        a.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def channel_plot(run: RunData, path: str | Path) -> Path:
    """The Turek–Hron channel: tip displacement and forces against time, or against the load
    fraction for a steady run."""
    plt = _plt()
    s = run.series()
    against = "load" if run.scene["numerics"]["steady"] else "t_s"
    x = s[against]
    fig, ax = plt.subplots(3, 1, figsize=(6, 8), sharex=True)
    for i, (names, label) in enumerate(((["ux_A_m", "uy_A_m"], "tip displacement [m]"),
                                        (["drag_N_per_m"], "drag [N/m]"),
                                        (["lift_N_per_m"], "lift [N/m]"))):
        for name in names:
            ax[i].plot(x, s[name], marker="." if len(x) < 20 else None, label=name)
        ax[i].set_ylabel(label)
    ax[0].legend()
    ax[2].set_xlabel("t [s]" if against == "t_s" else "load fraction")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def plot_run(folder: str | Path) -> list[Path]:
    """Every picture a run folder's files allow (what `fibrotaxis plot DIR` draws):
    history.png, and for a droplet run with fields also droplet.png (the Fig. 3 layout)."""
    run = RunData(folder)
    out = run.folder
    if run.scene["geometry"]["kind"] == "turek_hron":
        return [channel_plot(run, out / "history.png")]
    drawn = [history_plot(run, out / "history.png")] if run.series()["t_s"].size else []
    if run.point_sets("interface"):
        drawn.append(mechanism_figure(run, out / "droplet.png"))
    return drawn
