"""fibrotaxis: droplets moving on soft, fiber-reinforced solids (FEniCSx).

The public API, what figure scripts and notebooks use (each loaded on first use, so that
``fibrotaxis.load_scene`` needs no dolfinx)::

    s = fibrotaxis.load_scene("fig3", {"numerics.eps": 40e-6})   # validated, SI units
    summary = fibrotaxis.run_scene(s, "results/fig3")           # the whole run, its folder
    problem = fibrotaxis.build_problem(s)                       # or step by step:
    fibrotaxis.problem.set_initial_state(problem)               #   docs/numerics.md
"""

from importlib import import_module

__version__ = "0.1.0"

#: public name -> (module, attribute)
_API = {"load_scene": ("fibrotaxis.scene", "load"),
        "build_problem": ("fibrotaxis.problem", "build"),
        "run_scene": ("fibrotaxis.run.driver", "run_scene"),
        "dimensionless": ("fibrotaxis.parameters", "dimensionless")}

#: sub-packages reachable as attributes without an import of their own
_MODULES = ("scene", "problem", "observables", "parameters", "stepping")

__all__ = ["__version__", *_API, *_MODULES]


def __getattr__(name):
    if name in _API:
        module, attribute = _API[name]
        return getattr(import_module(module), attribute)
    if name in _MODULES:
        return import_module(f"fibrotaxis.{name}")
    raise AttributeError(f"module 'fibrotaxis' has no attribute {name!r}")
