"""A scene's dimensionless description: its scales, the paper's eight numbers, the scaled
geometry, inflow and steps, and the scaled inputs of each physics block (declared by the block,
`fibrotaxis.blocks`: lengths in the length unit, times in the time unit, stresses in the stress
unit). Pure Python."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

__all__ = ["Dimensionless", "EIGHT", "GeometryParams", "InflowParams", "StepParams"]

#: the eight numbers the paper characterises the coupled problem with
EIGHT = ("Oh", "eta_hat", "Cn", "Pe", "zeta", "Upsilon", "nu", "k2")


@dataclass(frozen=True)
class GeometryParams:
    """Lengths in the length unit; None where the scene has no such object."""

    box: tuple[float, ...]
    h_interface: float
    h_far: float
    droplet_x0: float | None = None
    interface_x0: float | None = None
    cylinder_centre: tuple[float, ...] | None = None
    cylinder_radius: float | None = None
    flag_size: tuple[float, ...] | None = None


@dataclass(frozen=True)
class InflowParams:
    """The inflow's mean velocity (tube: Ca = V̄/U; channel: Ū/U) and the channel's start-up
    ramp in time units (0.0: none)."""

    mean_velocity: float
    ramp: float = 0.0


@dataclass(frozen=True)
class StepParams:
    """Time step and end time in the time unit (absent for a steady scene)."""

    dt: float
    t_end: float


@dataclass(frozen=True)
class Dimensionless:
    """The dimensionless description of a scene (None where a block is absent). A block's
    scaled inputs are attributes by their name (d.wetting.cos_theta, d.fibers[0].k1)."""

    # scales [SI]
    length: float
    time: float
    velocity: float
    stress: float
    # the eight numbers; zeta is (left, right) for a linear E profile
    Oh: float | None
    eta_hat: float | None
    Cn: float | None
    Pe: float | None
    zeta: float | tuple[float, float] | None
    Upsilon: float | None
    nu: float | None
    k2: float | None
    # scaled inputs of the forms (lengths in R, times in η₁R/γ, stresses in ρU²)
    geometry: GeometryParams | None = None
    #: every registered block's scaled inputs by their name (`Block.scaled`), in the registry's
    #: order: those of a block the scene does not use are its `absent` value
    inputs: dict = field(default_factory=dict)
    inflow: InflowParams | None = None
    steps: StepParams | None = None
    # a scene's own characteristic numbers besides the paper's eight (the channel's Re, ...)
    numbers: dict = field(default_factory=dict)
    units: str = ""

    def __getattr__(self, name):
        """A block's scaled inputs by their name (called for names that are not fields)."""
        try:
            return self.__dict__["inputs"][name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__!r} has no attribute {name!r}") from None

    def eight(self) -> dict:
        return {k: getattr(self, k) for k in EIGHT}

    def as_dict(self) -> dict:
        """JSON-ready: the blocks' inputs beside the geometry's, nested dicts, tuples as lists."""
        out = {}
        for key, value in asdict(self).items():
            if key == "inputs":
                out.update(value)
            else:
                out[key] = value
        return _lists(out)

    def describe(self) -> str:
        """Human-readable table, in the paper's notation."""
        names = {"Oh": "Oh", "eta_hat": "η̂ (eta_hat)", "Cn": "Cn", "Pe": "Pe", "zeta": "ζ (zeta)",
                 "Upsilon": "Υ (Upsilon)", "nu": "ν (nu)", "k2": "k2"}
        if self.numbers:
            rows = [f"  {k:<16} {_fmt(v)}" for k, v in self.numbers.items()]
        else:
            rows = [f"  {names[k]:<16} {_fmt(v)}" for k, v in self.eight().items()]
        rows.append(f"  scales: {self.units}")
        inputs = [(f"{label}.{f.name}", getattr(params, f.name))
                  for label, params in self._blocks() for f in fields(params)
                  if getattr(params, f.name) is not None]
        width = max([16] + [len(k) for k, _ in inputs])
        rows += [f"  {k:<{width}} {_fmt(v)}" for k, v in inputs]
        return "\n".join(rows)

    def _blocks(self):
        """(label, params) of each block of inputs present, families (a tuple) as fibers[i]."""
        blocks = {"geometry": self.geometry, **self.inputs, "inflow": self.inflow,
                  "steps": self.steps}
        for name, value in blocks.items():
            if isinstance(value, tuple):
                yield from ((f"{name}[{i}]", fam) for i, fam in enumerate(value))
            elif value is not None:
                yield name, value


def _lists(v):
    if isinstance(v, dict):
        return {k: _lists(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_lists(x) for x in v]
    return v


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return f"{v:.6g}" if isinstance(v, float) else str(v)
