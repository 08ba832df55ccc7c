# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # A first run: Fig. 3's droplet for a few milliseconds
#
# A non-wetting glycerol droplet (θ = 105°) on a 50 µm layer reinforced by fibers at β = 60°.
# We load the scene, look at its dimensionless numbers and its mesh, run it, and plot what the
# run folder holds. With `FIBROTAXIS_NOTEBOOK_QUICK=1` (what CI sets) everything is tiny and
# unresolved; the default is the medium mesh at ε = 40 µm, where the contact lines move
# (docs/studies/convergence.md), for 20 ms: a few minutes.

# %%
import os
from pathlib import Path

from fibrotaxis import compat  # noqa: F401  (loads VTK before dolfinx: pictures off screen)
import fibrotaxis
from fibrotaxis.analysis import figures
from fibrotaxis.analysis import rundata

QUICK = os.environ.get("FIBROTAXIS_NOTEBOOK_QUICK") == "1"
OUT = Path(os.environ.get("FIBROTAXIS_NOTEBOOK_OUT", "results/notebooks")) / "first_run"
settings = {"numerics.eps": 40e-6, "numerics.resolution": "coarse" if QUICK else "medium",
            "numerics.time_stepping": "fixed" if QUICK else "adaptive", "numerics.dt": 5e-3,
            "numerics.time_tolerance": 3e-2, "outputs.every": 1 if QUICK else 4}
T_END = 0.01 if QUICK else 0.02

# %% [markdown]
# ## The scene
# A scene is a validated table in SI units; `--set`-style overrides are a dict. The
# dimensionless numbers are the paper's (Oh, η̂, Cn, Pe, ζ, Υ) plus ν and k₂.

# %%
scene = fibrotaxis.load_scene("fig3", settings)
print(scene)
print(fibrotaxis.dimensionless(scene).describe())

# %% [markdown]
# ## The mesh
# Conforming fluid and solid cells (gmsh), refined where the interface and the ridges are.

# %%
from fibrotaxis.problem.mesh import build_mesh
from fibrotaxis.analysis.plotting import mesh_picture

meshdata = build_mesh(scene, fibrotaxis.dimensionless(scene).length)
OUT.mkdir(parents=True, exist_ok=True)
mesh_png = mesh_picture(meshdata, OUT / "mesh.png", title="fig3: cells and facet tags")
print(meshdata.mesh.topology.index_map(2).size_global, "cells")

# %%
from IPython.display import Image, display

display(Image(filename=str(mesh_png), width=700))

# %% [markdown]
# ## The run
# `run_scene` marches to `t_end` and writes the folder described in docs/outputs.md.

# %%
summary = fibrotaxis.run_scene(scene, OUT / "run", T_END, progress=False)
print(summary["status"], "-", summary["steps"], "steps,", summary["dofs"], "dofs,",
      f"{summary['wall_s']:.0f} s")
print(f"velocity {summary['velocity_um_per_s']:+.3g} um/s, mass drift {summary['mass_drift_rel']:.1e}")

# %% [markdown]
# ## What the folder holds
# The fields (pyvista, drawn by the run: `final.png`, true scale) and the figures drawn
# from the folder's files alone (`fibrotaxis plot DIR` redraws them anywhere).

# %%
display(Image(filename=str(OUT / "run" / "final.png"), width=700))

# %%
run = rundata.RunData(OUT / "run")
series = run.series()
import matplotlib.pyplot as plt

fig, ax = plt.subplots(1, 2, figsize=(10, 3.5))
ax[0].plot(series["t_s"], series["x_c_um"])
ax[0].set(xlabel="t [s]", ylabel="droplet centroid x_c [um]")
ax[1].plot(series["t_s"], series["uy_L_um"], label="left triple point")
ax[1].plot(series["t_s"], series["uy_R_um"], label="right triple point")
ax[1].set(xlabel="t [s]", ylabel="u_y [um]")
ax[1].legend()
fig.tight_layout()

# %%
display(Image(filename=str(figures.mechanism_figure(run, OUT / "fig3-layout.png")), width=800))
