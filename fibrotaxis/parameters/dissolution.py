"""The spontaneous shrinkage of a Cahn–Hilliard droplet (Yue, Zhou & Feng, J. Comput. Phys. 223,
2007): how much liquid a droplet gives up to the gas of its closed box before it is at rest, and
the size below which it dissolves entirely. Said before any compute, from the scene alone.

With the free energy of `forms.phasefield` (units γ/R: F = ∫ (3/4) Cn |∇c|² + (12/Cn) c²(1 − c)²),
a cap of radius r at rest has the chemical potential of its Laplace pressure, μ = (d − 1)/r, and
both bulk phases sit shifted from 0 and 1 by δ = μ / f''(0) = (d − 1) Cn / (24 r) (f''(0) =
f''(1) = 24/Cn). The phase field conserves ∫ c, so the cap that started with the volume V₀ (the
gas at c = 0) ends at the radius r that balances

    V₀ = a_d(θ) r^d + V δ(r),      V the box's fluid volume, a_d(θ) r^d the cap's volume,

with a₂(θ) = θ − sin θ cos θ and a₃(θ) = (π/3)(2 + cos θ)(1 − cos θ)². The right side has its
least value at r* = (B / (d a))^(1/(d+1)), B = V (d − 1) Cn / 24: a droplet whose V₀ is below it
has no rest state and dissolves. The loss grows with Cn and with the box, and in 3D (curvature
2/r, volume r³) far faster than in 2D. Sharp-interface, leading order in Cn; measured against the
runs in docs/studies/3d.md#fig-2-on-two-ranks-here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

__all__ = ["Shrinkage", "shrinkage", "warning"]

#: the equilibrium loss of liquid volume above which a run is warned (a droplet that loses a
#: tenth of its volume changes its footprint by 3–5 % in radius: more than the velocity's
#: convergence tolerances, docs/numerics.md)
WARN_LOSS = 0.10


def cap_area(theta: float, d: int) -> float:
    """a_d(θ): the volume (area in 2D) of a cap of unit radius and contact angle θ [rad]."""
    if d == 2:
        return theta - math.sin(theta) * math.cos(theta)
    return math.pi / 3 * (2 + math.cos(theta)) * (1 - math.cos(theta)) ** 2


@dataclass(frozen=True)
class Shrinkage:
    """The droplet at rest in its box: radius r (units R; None: it dissolves), the fraction of
    the liquid volume lost, and the largest Cn at which a rest state still exists."""
    radius: float | None
    loss: float
    critical_Cn: float

    @property
    def dissolves(self) -> bool:
        return self.radius is None


def balance(V0: float, a: float, B: float, d: int) -> float | None:
    """The larger root r of a r^d + B/r = V₀ (the stable rest state), or None."""
    r_star = (B / (d * a)) ** (1 / (d + 1))
    g = lambda r: a * r**d + B / r - V0                  # noqa: E731
    if g(r_star) > 0:
        return None
    return brentq(g, r_star, (V0 / a) ** (1 / d))


def shrinkage(scene) -> Shrinkage | None:
    """The rest state of the scene's droplet (None for a scene without one)."""
    if "droplet" not in scene or not scene.uses("cahn_hilliard"):
        return None
    geo, drop = scene["geometry"], scene["droplet"]
    d, R = len(geo["box"]), drop["R"]
    theta = math.radians(scene["wetting"]["theta_deg"]) if scene.uses("wetting") else math.pi / 2
    theta0 = math.radians(drop["theta0_deg"]) if drop["theta0_deg"] is not None else theta
    fluid = [geo["box"][0], geo["box"][1] - (geo["solid_thickness"] or 0.0), *geo["box"][2:]]
    V = math.prod(x / R for x in fluid)
    V0, a = cap_area(theta0, d), cap_area(theta, d)
    per_Cn = V * (d - 1) / 24                            # B / Cn
    Cn = scene["numerics"]["eps"] / R
    r = balance(V0, a, per_Cn * Cn, d)
    # the largest Cn with a rest state: where V₀ equals the least value of a r^d + B/r
    B_critical = (d / (d + 1) * V0 * (d * a) ** (-1 / (d + 1))) ** ((d + 1) / d)
    critical = B_critical / per_Cn
    return Shrinkage(r, 1.0 if r is None else 1 - a * r**d / V0, critical)


def warning(scene) -> str | None:
    """A warning, said before any compute, when the scene's droplet dissolves or loses more than
    WARN_LOSS of its volume before it is at rest."""
    s = shrinkage(scene)
    if s is None or s.loss < WARN_LOSS:
        return None
    eps_c = s.critical_Cn * scene["droplet"]["R"]
    what = (f"dissolves entirely: its box has no rest state for it above eps = {eps_c * 1e6:.3g} um"
            if s.dissolves else f"loses {100 * s.loss:.0f} % of its liquid volume to the gas "
            f"before it is at rest (radius {s.radius:.3f} R)")
    return (f"warning: at eps = {scene['numerics']['eps'] * 1e6:.3g} um (Cn = "
            f"{scene['numerics']['eps'] / scene['droplet']['R']:.3g}) the droplet {what}: the "
            f"Cahn-Hilliard shrinkage (fibrotaxis.parameters.dissolution); a smaller eps or box reduces it")
