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
# studies on Fig. 3's set-up (ε = 40 µm), both ordinary sweeps (`fibrotaxis.studies.sweep`: each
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

from fibrotaxis.studies.sweep import Plan, gather, snakemake

QUICK = os.environ.get("FIBROTAXIS_NOTEBOOK_QUICK") == "1"
OUT = Path(os.environ.get("FIBROTAXIS_NOTEBOOK_OUT", "results/notebooks")) / "error_and_cost"
JOBS = 2
T_END = 0.001 if QUICK else 0.05
BASE = ["numerics.eps=40e-6", "outputs.fields=false", "outputs.pictures=false"]

# %% [markdown]
# A study is a sweep of one key; the error of each run is its velocity's distance to the last
# (most accurate) run's.

# %%
def study(name: str, key: str, values: list, settings: list[str]) -> list[dict]:
    plan = Plan("fig3", OUT / name, set=BASE + settings, grid={key: values}, t_end=T_END)
    assert snakemake(plan, JOBS) == 0
    rows = gather(plan)
    reference = rows[-1]["velocity_um_per_s"]
    for r in rows:
        r["error"] = abs(r["velocity_um_per_s"] - reference) / abs(reference)
        print(f"{key} = {r[key]}: {r['dofs']} dofs, {r['steps']} steps, "
              f"v = {r['velocity_um_per_s']:.5g} um/s, {r['wall_s']:.0f} s, error {r['error']:.1e}")
    return rows


# %% [markdown]
# ## Time: tolerances against a reference
# The reference is the tightest tolerance.

# %%
time_rows = study("time", "numerics.time_tolerance",
                  [1e-1, 1e-2] if QUICK else [1e-1, 3e-2, 1e-2, 1e-3, 1e-4],
                  ["numerics.resolution=" + ("coarse" if QUICK else "medium")])

# %% [markdown]
# ## Space: mesh presets
# h at the interfaces = ε/2 (coarse), ε/3 (medium), ε/4.5 (fine); the reference is the finest.
# The velocity converges only where h ≤ ε/4.5 and h ≤ 1.3 √(M η₁)
# (docs/studies/convergence.md#convergence-in-h).

# %%
mesh_rows = study("mesh", "numerics.resolution",
                  ["coarse", "medium"] if QUICK else ["coarse", "medium", "fine"],
                  [f"numerics.time_tolerance={1e-1 if QUICK else 1e-2}"])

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
summary = json.loads((OUT / "time" / "runs" / time_rows[0]["point"] / "summary.json").read_text())
print(json.dumps(summary["error"], indent=2))
