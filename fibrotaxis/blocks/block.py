"""What a physics block declares, and what its residual term is given.

A block's term is a function ``term(ctx) -> ufl.Form`` of the problem's :class:`Context`
(`fibrotaxis.problem.residual` builds it): everything a term may use, by name, never by
position::

    ctx.Y, ctx.Yd      the stage values and rates of the fields (ctx.Y.v, ctx.Yd.c, ...)
    ctx.test           the test functions of the fields (ctx.test.v, ...)
    ctx.end            the unknown end values y_{n+1} (for tracked quantities)
    ctx.ale            the fluid's ALE map (moving with u when the scene has a solid)
    ctx.k              the blocks' scaled inputs as Constants, by their name (ctx.k.phase.Cn,
                       ctx.k.wetting.cos_theta; see `Scaled`)
    ctx.dx_fluid, ctx.dx_solid   cell measures
    ctx.wall           the wetted wall: boundary facets (rigid) or the fluid–solid interface
    ctx.open_boundary  the tube's inlet and outlet (None elsewhere)
    ctx.outlet         the channel's outlet (None elsewhere)
    ctx.normal         the reference facet normal
    ctx.fluid_side     restriction of an interface integrand to its fluid cell
    ctx.material       the solid's strain energy (matrix and fiber families)
    ctx.rate_of(q)     the integrator's stage rate of a quantity q of ctx.end (None if steady)
    ctx.rate_factor    ∂(stage rate)/∂(stage value) of a differential field, α_m/(α_f γ Δt)
                       (None if steady)
    ctx.value_factor   ∂(stage value)/∂(end value) of a differential field, α_f (None if
                       steady)
    ctx.mesh, ctx.h_interface   the mesh and its size at the interfaces (lengths in R)
    ctx.dimless        the scene's numbers and scales (fibrotaxis.parameters), the blocks'
                       scaled inputs as numbers (ctx.dimless.wetting.form)
    ctx.constant(v)    a Constant of v on the mesh (a number or a vector)
    ctx.uses(block), ctx.scene, ctx.axisymmetric, ctx.deformable

Besides its term a block declares its rules, checked on the validated scene table, and its
scaled inputs, made from that table and the shared :class:`Scales`: both take the table as an
argument, as the blocks sit below the scene and the parameters (which call them).

Pure Python and UFL: no dolfinx (the scene validation reads these declarations).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

__all__ = ["Block", "Complement", "Field", "Scaled", "Scales"]


@dataclass(frozen=True)
class Field:
    """One field of the mixed space."""
    name: str
    family: str
    degree: int
    vector: bool        # one component per space dimension, else scalar
    algebraic: bool     # taken at t_{n+1} by the integrator (no rate of its own)


@dataclass(frozen=True)
class Complement:
    """An approximation of a field's Schur complement S = A₁₁ − A₁₀ A₀₀⁻¹ A₀₁, the field's
    block once the fields of a first group (among them all of `after`) are eliminated, by
    bilinear forms on the field's own space (the preconditioner of `numerics.fieldsplit_schur`):

    - kind "inverses": S⁻¹ ≈ Σᵢ Aᵢ⁻¹, the sum of the forms' inverses;
    - kind "added": S ≈ A₁₁ + A, the Jacobian's own block of the field plus the one form."""
    forms: tuple
    after: tuple[str, ...]
    kind: str = "inverses"

    def __post_init__(self):
        if self.kind not in ("inverses", "added") or (self.kind == "added" and len(self.forms) != 1):
            raise ValueError(f"a Complement of kind {self.kind!r} with {len(self.forms)} forms")


@dataclass(frozen=True)
class Scales:
    """The shared scales a block's inputs are scaled with (`fibrotaxis.parameters` sets them):
    the length, time, velocity and stress units [SI], the density of the mass unit ρL³, the
    gravity the scaling sees [m/s²] (the channel's; None in the droplet units) and the paper's
    numbers Oh, η̂ = η₁/η₂, Cn, Pe (None where the scene has none: the channel has no Oh)."""
    length: float
    time: float
    velocity: float
    stress: float
    density: float
    gravity: tuple[float, ...] | None = None
    Oh: float | None = None
    eta_hat: float | None = None
    Cn: float | None = None
    Pe: float | None = None


@dataclass(frozen=True)
class Scaled:
    """A block's scaled inputs: the typed dimensionless numbers its term uses."""
    #: the name they go by: ctx.dimless.<name> and, as Constants, ctx.k.<name>
    name: str
    #: make(scene, scales) -> a frozen dataclass of them (a tuple of such, one per family),
    #: from the validated scene table (a dict) and the shared `Scales`
    make: Callable
    #: the value of a scene without the block
    absent: Any = None
    #: ctx.k.<name> holds them, every number a Constant (fibrotaxis.problem.constants); False:
    #: the problem makes its own (the solid's and the fibers' moduli enter its material)
    constants: bool = True


@dataclass(frozen=True)
class Block:
    """A physics block a scene may list in `scene.physics`."""
    name: str
    doc: str
    needs: tuple[str, ...] = ()
    #: the scene sections the block reads: present in a scene exactly when the block is used
    sections: tuple[str, ...] = ()
    #: the keys of the sections the block owns: {section: {key: fibrotaxis.blocks.keys.Key}}
    keys: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: its cross-key rules, rule(scene) -> None, or the one line naming the key, the value and
    #: what is allowed: scene the validated table (a dict, defaults filled in), of which a rule
    #: reads its block's sections, those of the blocks it needs and `scene.physics`. Checked
    #: in order when the scene uses the block, after the scene's own rules (fibrotaxis.scene)
    rules: tuple[Callable, ...] = ()
    #: its scaled inputs (None: it has none)
    scaled: Scaled | None = None
    fields: tuple[Field, ...] = ()
    #: its term of the residual, term(ctx) -> ufl.Form; None for a block that only modifies
    #: another one (the fibers enter the solid's strain energy)
    term: Callable | None = None
    #: approximations of the Schur complements of its fields, schur(ctx, test, trial) ->
    #: {field: Complement}, test and trial by field on the field's own space (the
    #: preconditioner of `numerics.fieldsplit_schur`)
    schur: Callable | None = None
