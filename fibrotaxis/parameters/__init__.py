"""SI scene → the paper's dimensionless numbers and the scaled inputs of the weak forms, one
typed block each (`FluidParams`, `PhaseFieldParams`, `WettingParams`, `SolidParams`,
`FiberParams`, `GeometryParams`, `InflowParams`, `StepParams`): every unit conversion is here.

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
from fibrotaxis.scene import Scene

from fibrotaxis.parameters.blocks import (EIGHT, Dimensionless, FiberParams, FluidParams, GeometryParams,
                     InflowParams, PhaseFieldParams, Profile, SolidParams, StepParams,
                     WettingParams)

__all__ = ["Dimensionless", "dimensionless", "fiber_direction", "EIGHT", "Profile", "FluidParams",
           "PhaseFieldParams", "WettingParams", "SolidParams", "FiberParams", "GeometryParams",
           "InflowParams", "StepParams"]

def fiber_direction(family: dict, dim: int) -> tuple[float, ...]:
    """Unit fiber vector d in the reference configuration: from beta (in the x–y plane) or given."""
    if family.get("direction") is not None:
        return tuple(float(x) for x in family["direction"])
    b = math.radians(family["beta_deg"])
    return (math.cos(b), math.sin(b)) + (0.0,) * (dim - 2)


def _per_end(values: list):
    """One value, or the (left, right) `Profile` of a linear E profile."""
    return values[0] if len(values) == 1 else Profile(*values)


def _solid(sol: dict, stress: float, rho: float, gravity=None, thickness=None) -> SolidParams:
    """Density ratio, shear and bulk moduli (or Lamé's λ for St. Venant–Kirchhoff) in the stress
    unit, per end of the profile when E varies."""
    nu = sol["nu"]
    Es = (sol["E"],) if sol["E"] is not None else (sol["E_left"], sol["E_right"])
    mu = _per_end([E / (2 * (1 + nu)) / stress for E in Es])
    kappa = lmbda = None
    if sol["material"] == "saint_venant_kirchhoff":
        lmbda = _per_end([E * nu / ((1 + nu) * (1 - 2 * nu)) / stress for E in Es])
    else:
        kappa = _per_end([E / (3 * (1 - 2 * nu)) / stress for E in Es])
    return SolidParams(rho_s=sol["rho_s"] / rho, mu=mu, kappa=kappa, lmbda=lmbda,
                       gravity=gravity, thickness=thickness)


def _fibers(s: Scene, stress: float) -> tuple[FiberParams, ...]:
    """The fiber families, k₁ in the stress unit, with their Υ = k₁ η₁²/(ρ₀ˢ γ²) (a fluid's)."""
    families = s.fiber_families if s.uses("fibers") else []
    sol, f = s["solid"], s["fluid"] if "fluid" in s else None
    out = []
    for fam in families:
        U_fam = fam["k1"] * f["eta1"] ** 2 / (sol["rho_s"] * f["gamma"] ** 2) if f is not None else None
        out.append(FiberParams(k1=fam["k1"] / stress, k2=fam["k2"],
                               direction=fiber_direction(fam, s.dim),
                               switch_delta=fam["switch_delta"], Upsilon=U_fam))
    return tuple(out)


def _phase_field(s: Scene, R: float, Oh: float, eta_hat: float) -> PhaseFieldParams:
    num = s["numerics"]
    Cn = num["eps"] / R
    Pe = R**2 / (num["M"] * s["fluid"]["eta1"])
    return PhaseFieldParams(Oh2=Oh**2, eta_hat=eta_hat, Cn=Cn, Pe=Pe, mobility=1.0 / Pe)


def _wetting(s: Scene) -> WettingParams:
    w = s["wetting"]
    # D_w [Pa s] enters the dynamic wall condition like a viscosity: scaled by eta1
    mobility = w["D_w"] / s["fluid"]["eta1"] if w["D_w"] > 0 else 0.0
    dry = s["surface_stress"]["gamma_sv"] / s["fluid"]["gamma"] if "surface_stress" in s else None
    return WettingParams(cos_theta=math.cos(math.radians(w["theta_deg"])), wall_mobility=mobility,
                         dry_energy=dry)


def _steps(num: dict, time: float) -> StepParams | None:
    if num["steady"]:
        return None
    return StepParams(dt=num["dt"] / time, t_end=num["t_end"] / time)


def _scaled(values, unit: float) -> tuple[float, ...]:
    return tuple(x / unit for x in values)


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
    numbers = {"Re": U_mean * D / (s["fluid"]["eta1"] / rho)} if fluid else {}
    nu = solid = None
    if s.uses("solid"):
        sol = s["solid"]
        nu = sol["nu"]
        solid = _solid(sol, stress, rho, gravity=tuple(x * D / velocity**2 for x in g))
        if fluid:
            numbers["beta"] = sol["rho_s"] / rho
        numbers.update(nu_s=nu, mu_s_Pa=sol["E"] / (2 * (1 + nu)))
        if U_mean > 0:
            numbers["Ae"] = sol["E"] / (rho * U_mean**2)
    units = (f"D = {D:.4g} m, U = {'Ubar' if U_mean > 0 else 'sqrt(|g| D)'} = {velocity:.4g} m/s, "
             f"t0 = D/U = {time:.4g} s, stress {'rho_f' if fluid else 'rho_s'} U^2 = {stress:.4g} Pa")
    return Dimensionless(length=D, time=time, velocity=velocity, stress=stress, Oh=None,
                         eta_hat=None, Cn=None, Pe=None, zeta=None, Upsilon=None, nu=nu, k2=None,
                         geometry=geometry,
                         fluid=FluidParams(viscosity=s["fluid"]["eta1"] / rho / (velocity * D))
                         if fluid else None,
                         solid=solid, inflow=inflow, steps=_steps(s["numerics"], time),
                         numbers=numbers, units=units)


def _droplet_geometry(s: Scene, R: float) -> GeometryParams:
    sizes = s.mesh_sizes()
    return GeometryParams(box=_scaled(s["geometry"]["box"], R),
                          h_interface=sizes["h_interface"] / R, h_far=sizes["h_far"] / R,
                          droplet_x0=s["droplet"]["x0"] / R if "droplet" in s else None,
                          interface_x0=s["interface"]["x0"] / R if "interface" in s else None)


def dimensionless(scene: Scene) -> Dimensionless:
    """Compute the paper's dimensionless numbers and the scaled form inputs of a scene."""
    s = scene
    geo, num = s["geometry"], s["numerics"]
    if geo["kind"] == "turek_hron":
        return channel(scene)
    R = s["droplet"]["R"] if "droplet" in s else geo["box"][1]

    Oh = eta_hat = fluid = None
    if "fluid" in s:
        f = s["fluid"]
        gamma, rho, eta1 = f["gamma"], f["rho"], f["eta1"]
        Oh = eta1 / math.sqrt(rho * gamma * R)
        eta_hat = eta1 / f["eta2"]
        velocity = gamma / eta1
        stress = rho * velocity**2
        fluid = FluidParams(viscosity=Oh**2)
    else:  # solid only: the solid's own scales (shear wave over R); no fluid numbers
        E = s["solid"]["E"] or s["solid"]["E_left"]
        rho, velocity = s["solid"]["rho_s"], math.sqrt(E / s["solid"]["rho_s"])
        stress = rho * velocity**2
    time = R / velocity
    phase = _phase_field(s, R, Oh, eta_hat) if s.uses("cahn_hilliard") else None

    zeta = nu = Upsilon = k2 = solid = None
    fibers: tuple[FiberParams, ...] = ()
    if s.uses("solid"):
        sol = s["solid"]
        nu = sol["nu"]
        Es = (sol["E"],) if sol["E"] is not None else (sol["E_left"], sol["E_right"])
        if "fluid" in s:  # ζ compares capillarity with elasticity: undefined without a fluid
            zetas = tuple(s["fluid"]["gamma"] / (E * R) for E in Es)
            zeta = zetas[0] if len(zetas) == 1 else zetas
            Upsilon = 0.0
        solid = _solid(sol, stress, rho, thickness=geo["solid_thickness"] / R)
        fibers = _fibers(s, stress)
        if fibers:
            Upsilon, k2 = fibers[0].Upsilon, fibers[0].k2

    units = (f"R = {R:.4g} m, t0 = eta1 R/gamma = {time:.4g} s, U = gamma/eta1 = {velocity:.4g} m/s"
             if "fluid" in s else f"R = {R:.4g} m, U = sqrt(E/rho_s) = {velocity:.4g} m/s")
    Cn, Pe = (phase.Cn, phase.Pe) if phase else (None, None)
    inflow = InflowParams(mean_velocity=s["inflow"]["Ca"]) if "inflow" in s else None  # V̄/U = Ca
    return Dimensionless(length=R, time=time, velocity=velocity, stress=stress, Oh=Oh,
                         eta_hat=eta_hat, Cn=Cn, Pe=Pe, zeta=zeta, Upsilon=Upsilon, nu=nu, k2=k2,
                         geometry=_droplet_geometry(s, R), fluid=fluid, phase=phase,
                         wetting=_wetting(s) if "wetting" in s else None, solid=solid,
                         fibers=fibers, inflow=inflow, steps=_steps(num, time), units=units)
