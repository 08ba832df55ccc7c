"""Fiber families in the solid, active in tension only: W_aniso = k₁/k₂ (exp(k₂⟨H − 1⟩²) − 1),
H = d₀·C d₀ (forms.solid.FiberFamily). No term of its own: the families enter the solid's
strain energy (`fibrotaxis.problem.materials`)."""

from __future__ import annotations

from fibrotaxis.blocks.keys import FLOAT, REQUIRED, Key, closed_interval, non_negative, positive, unit_vector

from fibrotaxis.blocks.block import Block

#: the keys of one fiber family (the [fibers] table, and each of its `additional` ones)
FAMILY_KEYS = {
    "k1": Key(FLOAT, REQUIRED, non_negative, "fiber stiffness k1 [Pa]"),
    "k2": Key(FLOAT, REQUIRED, positive, "fiber exponent k2 [-]"),
    "beta_deg": Key(FLOAT, None, closed_interval(0.0, 180.0),
                    "fiber angle from +x in the x-y plane [deg] (2D and 3D)"),
    "direction": Key(list, None, unit_vector, "fiber unit vector in the reference configuration"),
    "switch_delta": Key(FLOAT, 0.0, non_negative,
                        "width of the smoothed tension switch in H - 1 (0: sharp, as the paper)"),
}

BLOCK = Block(
    name="fibers",
    doc="fiber families of the solid, active in tension only",
    needs=("solid",),
    sections=("fibers",),
    keys={"fibers": dict(FAMILY_KEYS, additional=Key(
        list, [], None, "further fiber families, each a table with the keys above"))},
)
