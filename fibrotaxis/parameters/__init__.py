"""SI scene → the paper's dimensionless numbers and the scaled inputs of the weak forms. Set
here: the shared scales and numbers (length, time, velocity, stress; Oh, η̂, Cn, Pe, which the
blocks are given as `Scales`; ζ, Υ, the channel's Re, ...) and the scaled geometry, inflow and
steps (`GeometryParams`, `InflowParams`, `StepParams`). Each physics block makes its own typed
inputs, in its file (`Block.scaled`: `FluidParams` of navier_stokes, `PhaseFieldParams` of
cahn_hilliard, `WettingParams`, `SolidParams`, the `FiberParams` of each family);
:func:`block_inputs` assembles them into the `Dimensionless` description. Pure Python: it
imports the scene and the blocks (the stages below it), never dolfinx.

Units (paper, "Dimensionless governing equations"): length R (droplet radius; the tube radius
for the capillary tube), time η₁R/γ, mass ρR³. Hence velocity U = γ/η₁ and stress ρU².

The eight numbers::

    Oh = η₁ / sqrt(ρ γ R)     η̂ = η₁ / η₂      Cn = ε / R      Pe = R² / (M η₁)
    ζ  = γ / (E R)            Υ = k₁ η₁² / (ρ₀ˢ γ²)            ν,  k₂

In these units the dimensionless fluid stress is σ* = −p + 2 Oh² G(c) ∇ˢv − (3/2) Cn Oh² ∇c⊗∇c,
so the dimensionless surface tension is Oh², and the Cahn–Hilliard mobility is 1/Pe. The
solid moduli are given in the same stress unit ρU² (one unit for fluid and solid, so that the
traction balance needs no factor)::

    μ* = Oh² / (2 ζ (1 + ν))      κ* = Oh² / (3 ζ (1 − 2ν))      k₁* = Υ ρ₀ˢ/ρ     ρₛ* = ρ₀ˢ/ρ

(the paper's P* divides by ρ₀ˢU² instead: P* = P/(ρₛ* ρU²); both give the same solution).

The Turek–Hron channel (geometry kind ``turek_hron``) is scaled as the benchmark is posed:
length D = 2r (the cylinder's diameter), velocity Ū (the mean inflow), stress ρ_f Ū², time D/Ū.
The forms then see the viscosity 1/Re (Re = Ū D/ν_f), the solid density β = ρ_s/ρ_f and the
moduli in ρ_f Ū² (Ae = E/(ρ_f Ū²)), gravity as g D/Ū². A solid loaded by gravity alone
(CSM, Ū = 0) takes the velocity √(|g| D) instead, and a solid without a fluid (CSM3) the
stress unit ρ_s U².

Pure Python: no dolfinx.
"""

from __future__ import annotations

import math

from fibrotaxis.blocks import BLOCKS, Scales
from fibrotaxis.blocks.cahn_hilliard import PhaseFieldParams
from fibrotaxis.blocks.fibers import FiberParams
from fibrotaxis.blocks.navier_stokes import FluidParams
from fibrotaxis.blocks.solid import Profile, SolidParams
from fibrotaxis.blocks.wetting import WettingParams
from fibrotaxis.scene import Scene

from fibrotaxis.parameters.description import (EIGHT, Dimensionless, GeometryParams, InflowParams,
                                               StepParams)

__all__ = ["Dimensionless", "dimensionless", "block_inputs", "EIGHT", "Scales", "Profile",
           "FluidParams", "PhaseFieldParams", "WettingParams", "SolidParams", "FiberParams",
           "GeometryParams", "InflowParams", "StepParams"]


def block_inputs(s: Scene, scales: Scales) -> dict:
    """Every registered block's scaled inputs by their name, in the registry's order: made by
    the block from the scene's table and the shared scales when the scene uses it, else the
    block's `absent` value."""
    return {b.scaled.name: b.scaled.make(s.data, scales) if s.uses(name) else b.scaled.absent
            for name, b in BLOCKS.items() if b.scaled is not None}


def _steps(num: dict, time: float) -> StepParams | None:
    if num["steady"]:
        return None
    return StepParams(dt=num["dt"] / time, t_end=num["t_end"] / time)


def _scaled(values, unit: float) -> tuple[float, ...]:
    return tuple(x / unit for x in values)


def _channel_numbers(s: Scene, rho: float, D: float, U_mean: float) -> tuple[dict, float | None]:
    """The channel's characteristic numbers (Re, β, ν_s, μ_s, Ae as the scene has them) and ν."""
    fluid = s.uses("navier_stokes")
    numbers = {"Re": U_mean * D / (s["fluid"]["eta1"] / rho)} if fluid else {}
    if not s.uses("solid"):
        return numbers, None
    sol = s["solid"]
    nu = sol["nu"]
    if fluid:
        numbers["beta"] = sol["rho_s"] / rho
    numbers.update(nu_s=nu, mu_s_Pa=sol["E"] / (2 * (1 + nu)))
    if U_mean > 0:
        numbers["Ae"] = sol["E"] / (rho * U_mean**2)
    return numbers, nu


def channel(scene: Scene) -> Dimensionless:
    """The Turek–Hron channel's scales and numbers (see the module's docstring)."""
    s, geo = scene, scene["geometry"]
    fluid = s.uses("navier_stokes")
    # without a fluid (CSM3) the solid's density sets the stress unit
    rho = s["fluid"]["rho"] if fluid else s["solid"]["rho_s"]
    D = 2 * geo["cylinder_radius"]
    U_mean = s["inflow"]["mean_velocity"]
    g = s["solid"]["gravity"] if s.uses("solid") and s["solid"]["gravity"] else [0.0, 0.0]
    velocity = U_mean if U_mean > 0 else math.sqrt(math.hypot(*g) * D)
    time, stress = D / velocity, rho * velocity**2
    sizes = s.mesh_sizes()
    geometry = GeometryParams(box=_scaled(geo["box"], D), h_interface=sizes["h_interface"] / D,
                              h_far=sizes["h_far"] / D,
                              cylinder_centre=_scaled(geo["cylinder_centre"], D),
                              cylinder_radius=geo["cylinder_radius"] / D,
                              flag_size=_scaled(geo["flag_size"], D))
    inflow = InflowParams(mean_velocity=U_mean / velocity, ramp=s["inflow"]["ramp_s"] / time)
    numbers, nu = _channel_numbers(s, rho, D, U_mean)
    units = (f"D = {D:.4g} m, U = {'Ubar' if U_mean > 0 else 'sqrt(|g| D)'} = {velocity:.4g} m/s, "
             f"t0 = D/U = {time:.4g} s, stress {'rho_f' if fluid else 'rho_s'} U^2 = {stress:.4g} Pa")
    scales = Scales(length=D, time=time, velocity=velocity, stress=stress, density=rho,
                    gravity=tuple(g))
    return Dimensionless(length=D, time=time, velocity=velocity, stress=stress, Oh=None,
                         eta_hat=None, Cn=None, Pe=None, zeta=None, Upsilon=None, nu=nu, k2=None,
                         geometry=geometry, inputs=block_inputs(s, scales), inflow=inflow,
                         steps=_steps(s["numerics"], time), numbers=numbers, units=units)


def _droplet_geometry(s: Scene, R: float) -> GeometryParams:
    sizes = s.mesh_sizes()
    return GeometryParams(box=_scaled(s["geometry"]["box"], R),
                          h_interface=sizes["h_interface"] / R, h_far=sizes["h_far"] / R,
                          droplet_x0=s["droplet"]["x0"] / R if "droplet" in s else None,
                          interface_x0=s["interface"]["x0"] / R if "interface" in s else None)


def _droplet_scales(s: Scene, R: float) -> Scales:
    """Length R, time R/U, mass ρR³ (U = γ/η₁ with a fluid), and the fluid's numbers."""
    Oh = eta_hat = Cn = Pe = None
    if "fluid" in s:
        f = s["fluid"]
        gamma, rho, eta1 = f["gamma"], f["rho"], f["eta1"]
        Oh = eta1 / math.sqrt(rho * gamma * R)
        eta_hat = eta1 / f["eta2"]
        velocity = gamma / eta1
    else:  # solid only: the solid's own scales (shear wave over R); no fluid numbers
        E = s["solid"]["E"] or s["solid"]["E_left"]
        rho, velocity = s["solid"]["rho_s"], math.sqrt(E / s["solid"]["rho_s"])
    if s.uses("cahn_hilliard"):
        num = s["numerics"]
        Cn = num["eps"] / R
        Pe = R**2 / (num["M"] * s["fluid"]["eta1"])
    return Scales(length=R, time=R / velocity, velocity=velocity, stress=rho * velocity**2,
                  density=rho, Oh=Oh, eta_hat=eta_hat, Cn=Cn, Pe=Pe)


def _solid_numbers(s: Scene, R: float, fibers: tuple) -> tuple:
    """ζ = γ/(E R) (per end of an E profile), ν, Υ and k₂ of the first fiber family."""
    if not s.uses("solid"):
        return None, None, None, None
    sol = s["solid"]
    zeta = Upsilon = k2 = None
    Es = (sol["E"],) if sol["E"] is not None else (sol["E_left"], sol["E_right"])
    if "fluid" in s:  # ζ compares capillarity with elasticity: undefined without a fluid
        zetas = tuple(s["fluid"]["gamma"] / (E * R) for E in Es)
        zeta = zetas[0] if len(zetas) == 1 else zetas
        Upsilon = 0.0
    if fibers:
        Upsilon, k2 = fibers[0].Upsilon, fibers[0].k2
    return zeta, sol["nu"], Upsilon, k2


def dimensionless(scene: Scene) -> Dimensionless:
    """Compute the paper's dimensionless numbers and the scaled form inputs of a scene."""
    s = scene
    if s["geometry"]["kind"] == "turek_hron":
        return channel(scene)
    R = s["droplet"]["R"] if "droplet" in s else s["geometry"]["box"][1]
    scales = _droplet_scales(s, R)
    inputs = block_inputs(s, scales)
    zeta, nu, Upsilon, k2 = _solid_numbers(s, R, inputs["fibers"])
    time, velocity = scales.time, scales.velocity
    units = (f"R = {R:.4g} m, t0 = eta1 R/gamma = {time:.4g} s, U = gamma/eta1 = {velocity:.4g} m/s"
             if "fluid" in s else f"R = {R:.4g} m, U = sqrt(E/rho_s) = {velocity:.4g} m/s")
    inflow = InflowParams(mean_velocity=s["inflow"]["Ca"]) if "inflow" in s else None  # V̄/U = Ca
    return Dimensionless(length=R, time=time, velocity=velocity, stress=scales.stress,
                         Oh=scales.Oh, eta_hat=scales.eta_hat, Cn=scales.Cn, Pe=scales.Pe,
                         zeta=zeta, Upsilon=Upsilon, nu=nu, k2=k2,
                         geometry=_droplet_geometry(s, R), inputs=inputs, inflow=inflow,
                         steps=_steps(s["numerics"], time), units=units)
