"""The paper's figures, drawn with matplotlib from run folders (`rundata.RunData`) through the
numbers of `figure_data`; no dolfinx, so they redraw anywhere from copied outputs (`fibrotaxis
plot DIR`, the figure scripts).

Geometry is drawn at true scale; only the ridge insets magnify the solid's displacement
(×`MAGNIFY`, as the paper's insets), and there the fluid is left out, so a high ridge never
shows the droplet overhanging it. A panel whose numbers are missing (a stopped run's empty
point sets, a droplet that left no outline) says so in its place; a run that did not complete
says its status in the title."""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import numpy as np

from fibrotaxis.analysis.figure_data import (MAGNIFY, at_time, contact_points, fiber_segments,
                                             geometry_um, outline_polygon, profile_picks,
                                             ridge_profile, smoothed_history)
from fibrotaxis.analysis.rundata import RunData

os.environ.setdefault("MPLBACKEND", "Agg")

__all__ = ["mechanism_figure", "durotaxis_figure", "velocity_diagram", "sweep_curve",
           "ridges_figure", "draw_state", "draw_ridge", "not_drawn", "status_title", "time_axis", "sparse",
           "values_axis", "save", "pyplot"]

LIQUID, SOLID = "#6baed6", "#fdd0a2"
NO_PROFILES = "interface.csv missing or empty"


def pyplot():
    """matplotlib.pyplot, imported on first drawing (the numbers need no matplotlib)."""
    import matplotlib.pyplot as plt
    return plt


def save(fig, path) -> Path:
    """Write `fig` to `path` and close it."""
    fig.savefig(path, dpi=130)
    pyplot().close(fig)
    return Path(path)


def not_drawn(ax, what: str, reason: str, y: float = 0.5) -> None:
    """Say in the panel `ax`, at the height y of its box, what it could not draw and why,
    wrapped to the panel's width."""
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72
    ax.text(0.5, y, "\n".join(textwrap.wrap(f"{what} not drawn: {reason}", int(width_pt / 5))),
            transform=ax.transAxes, ha="center", va="center", fontsize=8, color="#b2182b")


def sparse(t: np.ndarray) -> dict:
    """A line's style for a series of few samples: dots, which a single sample needs to show."""
    return {"marker": "."} if len(t) < 20 else {}


def status_title(fig, run: RunData, text: str) -> None:
    """The figure's title, with the run's status when it did not complete."""
    if not run.completed:
        text += "\n" + "\n".join(textwrap.wrap(f"run {run.status}", 110))
    fig.suptitle(text, fontsize=11)


def time_axis(ax) -> None:
    """t on the x axis, with few enough ticks that their labels (0.0025, ...) stay apart."""
    from matplotlib.ticker import MaxNLocator
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel("t [s]")


def values_axis(ax, y: np.ndarray) -> None:
    """y's tick labels without an offset, and a nearly constant y (80 ± 1e-11) shown about its
    value rather than its round-off magnified."""
    ax.ticklabel_format(axis="y", useOffset=False)
    y = y[np.isfinite(y)]
    if y.size and np.ptp(y) <= 1e-6 * np.abs(y).max():
        centre, half = float(y.mean()), max(0.05 * float(np.abs(y).max()), 1e-9)
        ax.set_ylim(centre - half, centre + half)


def _fiber_arrows(ax, betas, H, x_positions):
    for tail, head in fiber_segments(betas, H, x_positions):
        ax.annotate("", xy=tuple(head), xytext=tuple(tail),
                    arrowprops=dict(arrowstyle="->", lw=1.2, color="black"))


def draw_state(ax, run: RunData, t: float, fibers: bool = True, title: str = "") -> float:
    """The layer and the droplet at the field-output time nearest t, at true scale; returns
    that time."""
    H, L = geometry_um(run)
    t_s, surface = at_time(run.point_sets("interface"), t)
    ax.fill(np.r_[surface[:, 1], L, 0.0], np.r_[surface[:, 2], 0.0, 0.0], color=SOLID,
            ec="#a6611a", lw=0.8)
    outlines = run.point_sets("droplet")
    try:
        if not outlines:
            raise ValueError("no droplet.csv outlines")
        poly = outline_polygon(at_time(outlines, t)[1], surface)
        ax.fill(poly[:, 0], poly[:, 1], color=LIQUID, ec="#08519c", lw=1.0)
    except ValueError as err:
        ax.set_ylim(0, 4 * max(H, 0.05 * L))      # room above the layer to say so
        not_drawn(ax, "the droplet", str(err), y=0.7)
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
    """The solid around one contact line with its displacement magnified (fluid left out),
    and the ridge's true height."""
    x, y, x_contact = ridge_profile(surface, x_contact, half_width, H, magnify)
    ax.fill(np.r_[x, x[-1], x[0]], np.r_[y, 0, 0], color=SOLID, ec="#a6611a", lw=1.0)
    ax.axvline(x_contact, color="#08519c", lw=0.8, ls=":")
    _fiber_arrows(ax, fibers, H, [x_contact - 0.5 * half_width, x_contact + 0.5 * half_width])
    ax.set_xlim(x_contact - half_width, x_contact + half_width)
    ax.set_ylim(0, max(y.max(), H) + 0.2 * H)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{title}\npeak $u_y$ = {(y.max() - H) / magnify:.3g} µm", fontsize=8)


def _ridge_pair(axes, run: RunData, t: float, title: str, magnify: float) -> None:
    """The left and right ridges at the field-output time nearest t in the two `axes`, each
    titled `title` with its {side}."""
    H, _ = geometry_um(run)
    t, surface = at_time(run.point_sets("interface"), t)
    outlines = run.point_sets("droplet")
    try:
        if not outlines:
            raise ValueError("no droplet.csv outlines")
        contacts = contact_points(at_time(outlines, t)[1], surface)
    except ValueError as err:
        for ax, side in zip(axes, ("left", "right")):
            ax.set_axis_off()
            not_drawn(ax, title.format(side=side, t=t), str(err))
        return
    for ax, xc, side in zip(axes, contacts, ("left", "right")):
        draw_ridge(ax, surface, xc, 2.5 * H, H, magnify, run.fibers(), title.format(side=side, t=t))
    top = max(ax.get_ylim()[1] for ax in axes)       # one scale: the two ridges compare
    for ax in axes:
        ax.set_ylim(0, top)


def _profiles_panel(ax, run: RunData, count: int = 5) -> None:
    profiles = run.point_sets("interface")
    cmap = pyplot().get_cmap("viridis")
    picks = profile_picks(len(profiles), count)
    for j, i in enumerate(picks):
        t, prof = profiles[i]
        ax.plot(prof[:, 1], prof[:, 3], color=cmap(j / max(len(picks) - 1, 1)), label=f"t = {t:.3g} s")
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("$u_y$ [µm]")
    if picks:
        ax.legend(fontsize=7)
    else:
        not_drawn(ax, "$u_y$", NO_PROFILES)


def _velocity_panel(ax, hist, angles: bool = True) -> None:
    t = hist["t_s"]
    lines = ax.plot(t, hist["v_d_um_per_s"], color="black", label="$v_d$", **sparse(t))
    time_axis(ax)
    values_axis(ax, hist["v_d_um_per_s"])
    ax.set_ylabel("$v_d$ [µm/s]")
    if not np.isfinite(hist["v_d_um_per_s"]).any():
        not_drawn(ax, "$v_d$", "fewer than 3 steps in every fitting window")
    if angles:
        ax2 = ax.twinx()
        for side, colour in (("L", "#d6604d"), ("R", "#4393c3")):
            lines += ax2.plot(t, hist[f"alpha_{side}_avg_deg"], color=colour,
                              label=rf"$\alpha_{side}$ (moving average)", **sparse(t))
        ax2.set_ylabel("apparent angle [deg]")
        # under the panel: inside, a legend hides a curve of one of the two axes
        ax2.legend(handles=lines, fontsize=7, ncol=3, loc="upper center",
                   bbox_to_anchor=(0.5, -0.18))


def _state_panel(fig, cell, run: RunData, t: float | None, label: str, title: str,
                 **kwargs) -> float | None:
    """draw_state in the grid cell `cell` titled `label` and `title` (formatted with its time
    t), or the reason it cannot (t None: no profiles)."""
    ax = fig.add_subplot(cell)
    if t is None:
        ax.set_axis_off()
        not_drawn(ax, f"{label} the layer and the droplet", NO_PROFILES)
        return None
    return draw_state(ax, run, t, title=f"{label} {title.format(t=t)}", **kwargs)


def mechanism_figure(run: RunData, path: str | Path, magnify: float = MAGNIFY) -> Path:
    """Figs. 3 and 5: (A) the droplet at the first field time with the ridges magnified in
    insets, (B) at the last, (C) u_y along the surface at several times, (D) v_d(t) and the
    apparent angles' moving averages."""
    H, _ = geometry_um(run)
    profiles = run.point_sets("interface")
    fig = pyplot().figure(figsize=(11, 7.5))
    grid = fig.add_gridspec(3, 4, height_ratios=[0.6, 0.6, 1.2])
    for row, (label, pick) in enumerate((("A", 0), ("B", -1))):
        t = _state_panel(fig, grid[row, :2], run, profiles[pick][0] if profiles else None,
                         f"({label})", "t = {t:.3g} s")
        if t is not None and H > 0:     # the ridges' insets: a deformable layer only
            _ridge_pair([fig.add_subplot(grid[row, 2 + k]) for k in range(2)], run, t,
                        f"({label}) {{side}} ridge, u ×{magnify:g}", magnify)
    ax_c = fig.add_subplot(grid[2, :2])
    _profiles_panel(ax_c, run)
    ax_c.set_title("(C) $u_y$ along the fluid-solid interface", fontsize=10)
    ax_d = fig.add_subplot(grid[2, 2:])
    _velocity_panel(ax_d, smoothed_history(run))
    ax_d.set_title("(D) droplet velocity and apparent angles", fontsize=10)
    status_title(fig, run, f"{run.name}: θ = {run.scene['wetting']['theta_deg']:g}°, "
                     f"β = {', '.join(f'{b:g}°' for b in run.fibers()) or 'none'}")
    fig.tight_layout()
    return save(fig, path)


def durotaxis_figure(run: RunData, path: str | Path) -> Path:
    """Fig. 4: (A) the droplet at the start (outline) and at the end (filled), (B) u_y along
    the surface at two times, (C) v_d(t)."""
    profiles, outlines = run.point_sets("interface"), run.point_sets("droplet")
    fig = pyplot().figure(figsize=(10, 7))
    grid = fig.add_gridspec(2, 2)
    t_end = _state_panel(fig, grid[0, :], run, profiles[-1][0] if profiles else None,
                         "(A)", "droplet at the start (black) and at t = {t:.3g} s", fibers=False)
    if t_end is not None and outlines:
        try:
            poly = outline_polygon(outlines[0][1], profiles[0][1])
            fig.axes[0].plot(poly[:, 0], poly[:, 1], color="black", lw=1.2,
                             label=f"t = {outlines[0][0]:.3g} s")
            fig.axes[0].legend(fontsize=8)
        except ValueError as err:
            not_drawn(fig.axes[0], "the droplet at the start", str(err))
    ax_b = fig.add_subplot(grid[1, 0])
    _profiles_panel(ax_b, run, count=2)
    ax_b.set_title("(B) $u_y$ along the interface", fontsize=10)
    ax_c = fig.add_subplot(grid[1, 1])
    _velocity_panel(ax_c, smoothed_history(run), angles=False)
    ax_c.set_title("(C) droplet velocity", fontsize=10)
    status_title(fig, run, run.name)
    fig.tight_layout()
    return save(fig, path)


def velocity_diagram(theta: np.ndarray, beta: np.ndarray, v: np.ndarray, path: str | Path,
                     failed=()) -> Path:
    """Fig. 6A: v over the (β, θ) plane, circles at the runs over a linearly interpolated colour
    field, the symmetry lines β = 90° (v changes sign) and θ = 90°, and the lines θ = β and
    θ = β + 90° near which the paper finds |v| largest. `failed`: (θ, β) of runs that stopped."""
    import matplotlib.tri as mtri
    fig, ax = pyplot().subplots(figsize=(7.5, 5))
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
    ax.legend(fontsize=7, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.13))  # off the runs
    ax.set_title("droplet velocity over the θ-β plane" + (" (x: stopped)" if failed else ""),
                 fontsize=10)
    fig.tight_layout()
    return save(fig, path)


def sweep_curve(x: np.ndarray, v: np.ndarray, path: str | Path, xlabel: str, title: str,
                logx: bool = False, failed=()) -> Path:
    """Figs. 6B and 6C: v against one swept parameter (failed runs as crosses on the axis)."""
    fig, ax = pyplot().subplots(figsize=(6, 4))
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
    return save(fig, path)


def ridges_figure(runs: list[tuple[str, RunData]], path: str | Path,
                  magnify: float = MAGNIFY) -> Path:
    """Fig. 6D: the left and right ridges (solid only, u ×`magnify`) at the end of each run,
    one row per (label, run)."""
    fig, axes = pyplot().subplots(len(runs), 2, figsize=(8, 0.4 + 1.6 * len(runs)), squeeze=False)
    for row, (label, run) in zip(axes, runs):
        profiles = run.point_sets("interface")
        if profiles:
            _ridge_pair(row, run, profiles[-1][0],
                        f"{label}: {{side}} ridge at t = {{t:.3g}} s, u ×{magnify:g}", magnify)
            continue
        for ax in row:
            ax.set_axis_off()
            not_drawn(ax, f"{label}: the ridges", f"{NO_PROFILES} (run {run.status})")
    fig.tight_layout()
    return save(fig, path)
