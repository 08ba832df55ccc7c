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
# # Error against run time
#
# How far is a run from the converged answer, and what does getting closer cost? Two small
# studies on Fig. 3's set-up (ε = 40 µm), both ordinary sweeps (`fibrotaxis.sweep`: each
# point a run folder, finished ones reused, Snakemake on the cores you give it):
#
# 1. **time**: the step-size controller's tolerance, against a tight reference;
# 2. **space**: the mesh presets at fixed ε.
#
# Then the work–precision plot (error in the velocity against wall time) and what each run's
# `summary.json` says about its own error (`error` block).

# %%
import json
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from fibrotaxis.sweep import Plan, gather, snakemake

QUICK = os.environ.get("FIBROTAXIS_NOTEBOOK_QUICK") == "1"
OUT = Path(os.environ.get("FIBROTAXIS_NOTEBOOK_OUT", "results/notebooks")) / "error_and_cost"
JOBS = 2
T_END = 0.001 if QUICK else 0.05
BASE = ["numerics.eps=40e-6", "outputs.fields=false", "outputs.pictures=false"]

# %% [markdown]
# ## Time: tolerances against a reference
# The reference is the tightest tolerance; the error of the others is their velocity's
# distance to it.

# %%
tolerances = [1e-1, 1e-2] if QUICK else [1e-1, 3e-2, 1e-2, 1e-3, 1e-4]
time_plan = Plan("fig3", OUT / "time", set=BASE + ["numerics.resolution=coarse" if QUICK else
                                                   "numerics.resolution=medium"],
                 grid={"numerics.time_tolerance": tolerances}, t_end=T_END)
assert snakemake(time_plan, JOBS) == 0
time_rows = gather(time_plan)
reference = time_rows[-1]["velocity_um_per_s"]
for r in time_rows:
    r["error"] = abs(r["velocity_um_per_s"] - reference) / abs(reference)
    print(f"tol {r['numerics.time_tolerance']:.0e}: v = {r['velocity_um_per_s']:.5g} um/s, "
          f"{r['steps']} steps, {r['wall_s']:.0f} s, error {r['error']:.1e}")

# %% [markdown]
# ## Space: mesh presets
# h at the interfaces = ε/2 (coarse), ε/3 (medium), ε/4.5 (fine). The velocity converges only
# where h ≤ ε/4.5 and h ≤ 1.3 √(M η₁) (docs/results.md, "Convergence in h").

# %%
presets = ["coarse", "medium"] if QUICK else ["coarse", "medium", "fine"]
mesh_plan = Plan("fig3", OUT / "mesh", set=BASE + [f"numerics.time_tolerance={1e-1 if QUICK else 1e-2}"],
                 grid={"numerics.resolution": presets}, t_end=T_END)
assert snakemake(mesh_plan, JOBS) == 0
mesh_rows = gather(mesh_plan)
finest = mesh_rows[-1]["velocity_um_per_s"]
for r in mesh_rows:
    r["error"] = abs(r["velocity_um_per_s"] - finest) / abs(finest)
    print(f"{r['numerics.resolution']:>7}: {r['dofs']} dofs, v = {r['velocity_um_per_s']:.5g} um/s, "
          f"{r['wall_s']:.0f} s, distance to the finest {r['error']:.1e}")

# %% [markdown]
# ## Work against precision
# The error of each run against its wall time (the reference points, error 0, left out).

# %%
fig, ax = plt.subplots(figsize=(6, 4))
for rows, label in ((time_rows[:-1], "time tolerance"), (mesh_rows[:-1], "mesh preset")):
    ax.loglog([r["wall_s"] for r in rows], [max(r["error"], 1e-12) for r in rows], "o-", label=label)
ax.set(xlabel="wall time [s]", ylabel="relative error in the velocity")
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "work_precision.png", dpi=120)

# %% [markdown]
# ## What a run says about its own error
# `summary.json`'s `error` block: the controller's estimate of the time error, mass drift, the
# largest energy rise, the energy budget's residual and h/ε at the contact lines.

# %%
first = next(iter(time_plan.points))
summary = json.loads((time_plan.folder(first) / "summary.json").read_text())
print(json.dumps(summary["error"], indent=2))
