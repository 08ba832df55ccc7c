"""The pictures of a run's output folder: final.png from the state itself (`plotting`, pyvista),
and from the folder's files history.png (its time series) and droplet.png (the Fig. 3 layout,
`figures`), which `fibrotaxis plot DIR` redraws anywhere without dolfinx. `plotting` and
`figures` never import each other: this module chooses what a folder gets."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fibrotaxis.analysis import figures
from fibrotaxis.analysis.figure_data import settled_range
from fibrotaxis.analysis.rundata import RunData

__all__ = ["history_plot", "channel_plot", "plot_run", "run_pictures"]


def history_plot(run: RunData, path: str | Path) -> Path:
    """A droplet run's time series: velocity, apparent angles, triple-point displacements."""
    s = run.series()
    t = s["t_s"]
    fig, ax = figures.pyplot().subplots(3, 1, figsize=(6, 8), sharex=True)
    v = s["v_um_per_s"]
    ax[0].plot(t[1:], v[1:], **figures.sparse(t))   # the first row has no earlier position
    ax[0].set_ylabel("droplet velocity [µm/s]")
    limits = settled_range(t, v)
    if limits:
        ax[0].set_ylim(*limits)
        if np.any((v[1:] < limits[0]) | (v[1:] > limits[1])):
            ax[0].set_title("the start-up transient is off scale", loc="right", fontsize=8,
                            color="#555555")
    figures.values_axis(ax[0], v[1:])
    if t.size < 2:
        figures.not_drawn(ax[0], "the velocity", "one step only (a velocity needs two)")
    for side in "LR":
        ax[1].plot(t, s[f"alpha_{side}_deg"], label=rf"$\alpha_{side}$", **figures.sparse(t))
        ax[2].plot(t, s[f"uy_{side}_um"], label=f"{'left' if side == 'L' else 'right'} triple point",
                   **figures.sparse(t))
    ax[1].set_ylabel("apparent angle [deg]")
    ax[2].set_ylabel("$u_y$ [µm]")
    figures.time_axis(ax[2])
    for a in ax[1:]:
        a.legend(fontsize=8)
    figures.status_title(fig, run, run.name)
    fig.tight_layout()
    return figures.save(fig, path)


def channel_plot(run: RunData, path: str | Path) -> Path:
    """The Turek–Hron channel: tip displacement and forces against time, or against the load
    fraction for a steady run."""
    s = run.series()
    against = "load" if run.scene["numerics"]["steady"] else "t_s"
    x = s[against]
    fig, ax = figures.pyplot().subplots(3, 1, figsize=(6, 8), sharex=True)
    panels = (([("ux_A_m", "$u_x$ at A"), ("uy_A_m", "$u_y$ at A")], "tip displacement [m]"),
              ([("drag_N_per_m", "drag")], "drag [N/m]"), ([("lift_N_per_m", "lift")], "lift [N/m]"))
    for a, (lines, ylabel) in zip(ax, panels):
        for name, label in lines:
            a.plot(x, s[name], label=label, **figures.sparse(x))
        a.set_ylabel(ylabel)
    # above the panel: inside, the legend would hide an oscillation
    ax[0].legend(fontsize=8, ncol=2, loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False)
    if against == "t_s":
        figures.time_axis(ax[2])
    else:
        ax[2].set_xlabel("load fraction")
    figures.status_title(fig, run, run.name)
    fig.tight_layout()
    return figures.save(fig, path)


def plot_run(folder: str | Path) -> list[Path]:
    """Every picture a run folder's files allow (what `fibrotaxis plot DIR` draws):
    history.png once a step is recorded, and for a droplet run with interface profiles also
    droplet.png (the Fig. 3 layout), each saying what its files could not give."""
    run = RunData(folder)
    out = run.folder
    if run.scene["geometry"]["kind"] == "turek_hron":
        return [channel_plot(run, out / "history.png")] if run.steps else []
    drawn = [history_plot(run, out / "history.png")] if run.steps else []
    if run.point_sets("interface"):
        drawn.append(figures.mechanism_figure(run, out / "droplet.png"))
    return drawn


def run_pictures(problem, out: Path) -> None:
    """The pictures of a run's output folder (collective; after its summary is written): for a
    droplet run final.png from the state itself, then those drawn from its files (rank 0, after
    the collective part)."""
    from fibrotaxis.analysis.plotting import final_state_picture   # pyvista: only when drawing
    rank0 = problem.mesh.comm.rank == 0
    if problem.scene["geometry"]["kind"] != "turek_hron":
        final_state_picture(problem, Path(out) / "final.png",
                            fibers=[f.direction for f in problem.dimless.fibers],
                            status=RunData(out).status if rank0 else "")
    if rank0:
        plot_run(out)
