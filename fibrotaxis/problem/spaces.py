"""The mixed space of a scene's fields, addressed by name: ``Y = fields.split(y); Y.c, Y.mu``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Sequence

import numpy as np
import ufl

from fibrotaxis import compat
from fibrotaxis.blocks import Field
from fibrotaxis.solve import owned

__all__ = ["Named", "Fields"]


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

    def sub(self, name: str):
        """The sub-space of a field (for Dirichlet conditions)."""
        return self.W.sub(self.names.index(name))

    def collapsed(self, name: str):
        """(collapsed space, its dofs in the mixed space) of a field (cached)."""
        if name not in self._collapsed:
            self._collapsed[name] = self.sub(name).collapse()
        return self._collapsed[name]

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

