"""The mixed space of a scene's fields, addressed by name: ``Y = fields.split(y); Y.c, Y.mu``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Sequence

import numpy as np
import ufl
from dolfinx import fem

from fibrotaxis import compat
from fibrotaxis.blocks import Field
from fibrotaxis.solve import owned

__all__ = ["Named", "Fields", "collapse"]


def collapse(W, sub, part):
    """(V, dofs): the sub-space `sub` of the mixed space W as a space of its own, and dofs[j] the
    dof of W that V's dof j is. `part(y)` is the sub-space's part of a Function y on W (UFL).

    dolfinx's `sub.collapse()` is right up to degree 2. From degree 3 on (two dofs on an edge)
    its space is not conforming (dolfinx 0.5.2 and 0.9.0): it keeps the mixed space's edge dof
    order, which the mixed element's kernels transform cell by cell, under an element whose
    dofmap is expected to be permuted already, so a function copied through it jumps across
    every edge whose orientation differs between its cells (tests/test_problem.py). There the
    pairing is read off the mixed function itself: y holds its own dof numbers, and `part(y)`
    interpolated into V (the kernels of an Expression transform as the forms' do) gives at
    each dof of V the number of the dof of W that is 1 there."""
    V0, dofs0 = sub.collapse()
    dofs0 = np.asarray(dofs0, dtype=np.int32)
    if compat.element_degree(V0) < 3:
        return V0, dofs0
    V = compat.own_space(V0)
    numbers = fem.Function(W)
    numbers.x.array[dofs0] = dofs0
    paired = fem.Function(V)
    compat.interpolate_expression(paired, part(numbers))
    dofs = np.rint(paired.x.array).astype(np.int32)
    owned_V = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    owned_W = W.dofmap.index_map.size_local * W.dofmap.index_map_bs
    if (np.abs(paired.x.array - dofs).max(initial=0.0) > 1e-6
            or not np.array_equal(np.sort(dofs), np.sort(dofs0))
            or not np.array_equal(dofs < owned_W, np.arange(len(dofs)) < owned_V)):
        raise RuntimeError("collapse: the sub-space's dofs do not pair one to one with its own "
                           "space's, owned with owned")
    return V, dofs


def unrolled(V, blocks: np.ndarray) -> np.ndarray:
    """The dofs (x.array indices) of V's blocks (nodes)."""
    bs = V.dofmap.index_map_bs
    return (np.asarray(blocks)[:, None] * bs + np.arange(bs)).ravel().astype(np.int32)


class Named(Mapping):
    """Values by field name, also as attributes (``Y.v``); read only."""

    def __init__(self, names: Sequence[str], values: Sequence):
        object.__setattr__(self, "_values", dict(zip(names, values, strict=True)))

    def __getattr__(self, name):
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(f"no field {name!r} (fields: {', '.join(self._values)})") from None

    def __setattr__(self, name, value):
        raise AttributeError("Named is read only")

    def __getitem__(self, name):
        return self._values[name]

    def __iter__(self):
        return iter(self._values)

    def __len__(self):
        return len(self._values)


class Fields:
    """The fields of the blocks a scene uses, on one mixed space over the whole mesh."""

    def __init__(self, mesh, fields: Sequence[Field]):
        self.mesh = mesh
        self.fields = tuple(fields)
        self.names = tuple(f.name for f in self.fields)
        d = mesh.geometry.dim
        self.W = compat.mixed_space(mesh, [(f.family, f.degree, (d,) if f.vector else ())
                                           for f in self.fields])
        self._collapsed = {}

    def __contains__(self, name: str) -> bool:
        return name in self.names

    @property
    def algebraic(self) -> tuple[bool, ...]:
        """Per field, in order: taken at t_{n+1} by the integrator."""
        return tuple(f.algebraic for f in self.fields)

    @property
    def differential(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields if not f.algebraic)

    def sub(self, name: str, component: int | None = None):
        """The sub-space of a field, or of one component of a vector field."""
        sub = self.W.sub(self.names.index(name))
        return sub if component is None else sub.sub(component)

    def collapsed(self, name: str, component: int | None = None):
        """(the field's own space, its dofs in the mixed space) of a field or one component of
        it (cached; `collapse`)."""
        key = (name, component)
        if key not in self._collapsed:
            i = self.names.index(name)
            part = (lambda y: ufl.split(y)[i]) if component is None else \
                (lambda y: ufl.split(y)[i][component])
            self._collapsed[key] = collapse(self.W, self.sub(name, component), part)
        return self._collapsed[key]

    def locate(self, name: str, dim: int, entities, component: int | None = None) -> list:
        """[mixed-space dofs, own-space dofs] of a field (or component) on mesh entities of
        dimension `dim`, unrolled: the pairs of a Dirichlet condition whose value is a Function
        on the own space."""
        V, to_mixed = self.collapsed(name, component)
        own = unrolled(V, fem.locate_dofs_topological(V, dim, entities))
        return [to_mixed[own], own]

    def split(self, function) -> Named:
        """The components of a mixed Function (or UFL expression of one), by name."""
        return Named(self.names, ufl.split(function))

    def named(self, values: Sequence) -> Named:
        """Per-field values given in the space's order (e.g. the integrator's stage values)."""
        return Named(self.names, values)

    def tests(self) -> Named:
        return Named(self.names, ufl.TestFunctions(self.W))

    def own_arguments(self) -> tuple[Named, Named]:
        """(tests, trials) of each field on its own (collapsed) space: forms of one field's
        block assembled at its size, not the mixed space's."""
        spaces = [self.collapsed(name)[0] for name in self.names]
        return (Named(self.names, [ufl.TestFunction(V) for V in spaces]),
                Named(self.names, [ufl.TrialFunction(V) for V in spaces]))

    def components(self) -> dict[str, int]:
        """The number of components of each field (d for a vector field, else 1): in the
        mixed space a node's components are consecutive dofs."""
        d = self.mesh.geometry.dim
        return {f.name: d if f.vector else 1 for f in self.fields}

    def owned_dofs(self) -> dict[str, np.ndarray]:
        """Owned local dof indices of each field in the order of its own space's (the Newton
        solver's per-field norms and the blocks assembled on a field's own space)."""
        return {name: owned(self.W, self.collapsed(name)[1]) for name in self.names}

