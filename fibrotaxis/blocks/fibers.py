"""Fiber families in the solid, active in tension only: W_aniso = k₁/k₂ (exp(k₂⟨H − 1⟩²) − 1),
H = d₀·C d₀ (forms.solid.FiberFamily). No term of its own: the families enter the solid's
strain energy (`fibrotaxis.problem.materials`), made from their scaled inputs (`FiberParams`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from fibrotaxis.blocks.keys import (FLOAT, REQUIRED, Key, choice, closed_interval, non_negative,
                                    positive, unit_vector)

from fibrotaxis.blocks.block import Block, Scaled, Scales

#: the fiber energy's factor in units of k1/k2, per `energy` form, as a function of k2
ENERGY_FACTOR = {"printed": lambda k2: 1.0, "hgo": lambda k2: 0.5,
                 "printed_stress": lambda k2: 1.0 / k2}

#: the keys of one fiber family (the [fibers] table, and each of its `additional` ones)
FAMILY_KEYS = {
    "k1": Key(FLOAT, REQUIRED, non_negative, "fiber stiffness k1 [Pa]"),
    "k2": Key(FLOAT, REQUIRED, positive, "fiber exponent k2 [-]"),
    "beta_deg": Key(FLOAT, None, closed_interval(0.0, 180.0),
                    "fiber angle from +x in the x-y plane [deg] (2D and 3D)"),
    "direction": Key(list, None, unit_vector, "fiber unit vector in the reference configuration"),
    "switch_delta": Key(FLOAT, 0.0, non_negative,
                        "width of the smoothed tension switch in H - 1 (0: sharp, as the paper)"),
    "energy": Key(str, "printed", choice(*ENERGY_FACTOR),
                  "the energy's factor: k1/k2 (exp(k2 <H-1>^2) - 1) as the paper prints it; "
                  "k1/(2 k2) (...) of Holzapfel, Gasser & Ogden, on which Nolan et al. 2014 "
                  "build (the same law at half the k1); or k1/k2^2 (...), whose stress is the "
                  "printed P*'s fiber term 4 Upsilon/k2 F exp(...) (H-1) A (the same law at "
                  "k1/k2)"),
}


@dataclass(frozen=True)
class FiberParams:
    """One fiber family: k₁* in the stress unit (the printed form's: HGO's k₁/2), k₂, the unit
    direction d in the reference configuration, the tension switch's width, and its Υ (None
    without a surface tension)."""

    k1: float
    k2: float
    direction: tuple[float, ...]
    switch_delta: float
    Upsilon: float | None


def families(s: dict) -> list[dict]:
    """The fiber families of a validated scene table: [fibers], then its `additional` ones."""
    if "fibers" not in s:
        return []
    f = s["fibers"]
    return [{k: v for k, v in f.items() if k != "additional"}] + list(f["additional"])


def fiber_direction(family: dict, dim: int) -> tuple[float, ...]:
    """Unit fiber vector d in the reference configuration: from beta (in the x–y plane) or given."""
    if family.get("direction") is not None:
        return tuple(float(x) for x in family["direction"])
    b = math.radians(family["beta_deg"])
    return (math.cos(b), math.sin(b)) + (0.0,) * (dim - 2)


def scaled(s: dict, scales: Scales) -> tuple[FiberParams, ...]:
    """The fiber families, k₁ in the stress unit, with their Υ = k₁ η₁²/(ρ₀ˢ γ²) (a fluid's)."""
    sol, dim = s["solid"], len(s["geometry"]["box"])
    f = s["fluid"] if "fluid" in s and s["fluid"]["gamma"] is not None else None
    out = []
    for fam in families(s):
        U_fam = fam["k1"] * f["eta1"] ** 2 / (sol["rho_s"] * f["gamma"] ** 2) if f is not None else None
        k1 = fam["k1"] * ENERGY_FACTOR[fam["energy"]](fam["k2"])
        out.append(FiberParams(k1=k1 / scales.stress, k2=fam["k2"],
                               direction=fiber_direction(fam, dim),
                               switch_delta=fam["switch_delta"], Upsilon=U_fam))
    return tuple(out)


BLOCK = Block(
    name="fibers",
    doc="fiber families of the solid, active in tension only",
    needs=("solid",),
    sections=("fibers",),
    keys={"fibers": dict(FAMILY_KEYS, additional=Key(
        list, [], None, "further fiber families, each a table with the keys above"))},
    scaled=Scaled("fibers", scaled, absent=(), constants=False),
)
