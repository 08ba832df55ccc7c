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
# # Your own scene: a wetting droplet on a stiffer layer with fibers at 30°
#
# A scene is a TOML file: SI units, angles in degrees, one section per physics block it uses
# (docs/scenes.md lists every key, its default and its range). We write one from scratch,
# see what a wrong key or value gives, and run it briefly.

# %%
import os
from pathlib import Path

from fibrotaxis import compat  # noqa: F401  (VTK before dolfinx)
import fibrotaxis
from fibrotaxis.scene import SceneError

QUICK = os.environ.get("FIBROTAXIS_NOTEBOOK_QUICK") == "1"
OUT = Path(os.environ.get("FIBROTAXIS_NOTEBOOK_OUT", "results/notebooks")) / "own_scene"
OUT.mkdir(parents=True, exist_ok=True)

TOML = """
[scene]
name = "wetting_on_stiffer"
description = "a wetting droplet (75 deg) on a 10 kPa layer with fibers at 30 deg"
physics = ["navier_stokes", "cahn_hilliard", "wetting", "solid", "fibers", "mesh_motion"]

[fluid]            # glycerol in air
gamma = 0.046
rho = 1260.0
eta1 = 1.412
eta2 = 1.85e-5

[wetting]
theta_deg = 75.0

[solid]
rho_s = 1000.0
E = 10e3
nu = 0.25

[fibers]
k1 = 50e3
k2 = 7.0
beta_deg = 30.0

[geometry]
box = [1000e-6, 500e-6]
solid_thickness = 50e-6

[droplet]
R = 160e-6
x0 = 500e-6

[numerics]
eps = 40e-6
M = 2e-11
dt = 5e-3
t_end = 0.02
"""
path = OUT / "wetting_on_stiffer.toml"
path.write_text(TOML)
scene = fibrotaxis.load_scene(path)
print(fibrotaxis.dimensionless(scene).describe())

# %% [markdown]
# ## Wrong input is refused before any compute
# Each error names the key, the value and the allowed range (or the closest valid key).

# %%
for overrides in ({"wetting.theta_degs": 75.0},        # a misspelt key
                  {"fluid.eta1": -1.0},                # a negative viscosity
                  {"wetting.theta_deg": 180.0},        # a contact angle outside (0, 180)
                  {"numerics.h_interface": 30e-6}):    # a mesh too coarse for the interface
    try:
        fibrotaxis.load_scene(path, overrides)
    except SceneError as err:
        print(f"{overrides}: {err}")

# %% [markdown]
# ## Run it
# At ε = 40 µm the medium mesh (h = ε/3) lets the contact lines move; the coarse one (CI) does
# not. Fibers at 30° and θ = 75°: by Fig. 6A's map the droplet moves, and its direction is
# what the ridges decide.

# %%
settings = {"numerics.resolution": "coarse" if QUICK else "medium",
            "numerics.time_stepping": "fixed" if QUICK else "adaptive",
            "numerics.time_tolerance": 3e-2, "outputs.pictures": not QUICK}
summary = fibrotaxis.run_scene(fibrotaxis.load_scene(path, settings), OUT / "run",
                               0.01 if QUICK else 0.02, progress=False)
print(summary["status"], f"velocity {summary['velocity_um_per_s']:+.3g} um/s;",
      "dimensionless:", {k: round(v, 4) for k, v in summary["dimensionless"].items()})
