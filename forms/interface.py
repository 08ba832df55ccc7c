"""Integrands on the fluid–solid interface, an interior facet: which side is which."""

from __future__ import annotations


def fluid_side(expr, indicator):
    """`expr` restricted to the fluid cell of each interface facet: χ(+) expr(+) + χ(−) expr(−),
    χ the fluid cells' indicator (1 on fluid cells, 0 on solid ones). The orientation of
    interior facets is arbitrary, so neither '+' nor '−' alone is the fluid side; quantities
    continuous across the facet (c, u) are the same from both, gradients are not."""
    return indicator("+") * expr("+") + indicator("-") * expr("-")
