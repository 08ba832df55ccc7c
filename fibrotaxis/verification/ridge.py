"""Small-strain reference for the wetting ridge: the exact surface displacement of a plane-strain,
compressible, isotropic layer 0 ≤ y ≤ h on a rigid base, loaded on its top by a vertical
traction t_y(x) (positive pulls up). Bonded base (u = 0 at y = 0), transfer function (û(k) =
∫ u e^{−ikx} dx, s = |k| h, c = 3 − 4ν, q = (1 + c²)/2, D = c cosh 2s + 2s² + q):

    û_y = G_yy t̂_y,   G_yy = 2(1 − ν²)/(E|k|) · (c sinh 2s − 2s)/D(s),

thin-layer limit G_yy → h (1 + ν)(1 − 2ν)/(E (1 − ν)) as k → 0, half-space 2(1 − ν²)/(E|k|).
Roller base (u_y = 0 and no shear at y = 0, the paper's static-wetting set-up):
`G_yy_layer(..., base="roller")`, from the Navier equations across the layer (no closed form
kept); it carries a higher ridge than the bonded layer under the same load.

A uniform surface tension Υ of the solid (the `surface_stress` block where γ_SV = γ_SL, i.e.
θ = 90°) adds to the load the normal traction Υ u_y'' of the curved surface (small slopes):
û_y = G t̂_y − Υ k² G û_y, so the kernel becomes G/(1 + Υ k² G) (`surface_tension`).

A droplet at rest loads the layer with two vertical pulls γ sin θ at its contact lines x = ±a
(spread over the diffuse interface) and the Laplace pressure γ/R under it, which balances them.
The pulls are Gaussians whose variance is that of the Korteweg stress across the interface
(|∇c|² ∝ sech⁴(2ξ/ε) for the profile c = (1 + tanh(2ξ/ε))/2).

The model's 2D solid has bulk κ and shear μ (fibrotaxis.forms.solid with d = 2), which is plane
strain of E* = 2μ(1 + ν*), ν* = (1 − μ/κ)/2 (`plane_strain_equivalent`), not of the scene's
(E, ν): for ν = 0.49, E* = 1.000 E, ν* = 0.48993; for ν = 0.25, E* = 0.96 E, ν* = 0.2.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["G_yy", "G_yy_layer", "BASES", "plane_strain_equivalent", "korteweg_width",
           "surface_uy", "droplet_ridge", "ridge_metrics", "scene_base", "scene_reference"]

#: the base conditions at y = 0: bonded (u = 0), roller (u_y = 0, σ_xy = 0)
BASES = ("bonded", "roller")
#: beyond |k| h = this the base is invisible at the surface (e^{-2|k|h} < 1e-21): half-space
HALF_SPACE_KH = 25.0


def plane_strain_equivalent(kappa: float, mu: float) -> tuple[float, float]:
    """(E*, ν*) of the plane-strain material with 2D bulk λ + μ = κ and shear μ."""
    nu = 0.5 * (1.0 - mu / kappa)
    return 2.0 * mu * (1.0 + nu), nu


def G_yy(k, h: float, E: float, nu: float):
    """Vertical surface compliance û_y / t̂_y of the bonded layer (k > 0; overflow-free)."""
    k = np.asarray(k, dtype=float)
    s = k * h
    c = 3.0 - 4.0 * nu
    q = (1.0 + c * c) / 2.0
    e = np.exp(-2.0 * s)
    # numerator and D divided by e^{2s}/2: c sinh 2s → c (1 − e²)/… evaluated stably
    num = c * (1.0 - e * e) - 4.0 * s * e
    den = c * (1.0 + e * e) + (4.0 * s * s + 2.0 * q) * e
    out = 2.0 * (1.0 - nu**2) / (E * np.maximum(k, 1e-300)) * num / den
    # below s = 1e-5 the limit (its relative correction is ~15 s² at ν = 0.49)
    thin = h * (1.0 + nu) * (1.0 - 2.0 * nu) / (E * (1.0 - nu))
    return np.where(s < 1e-5, thin, out)


def G_yy_layer(k, h: float, E: float, nu: float, base: str = "bonded"):
    """û_y / t̂_y at the surface for either base (k > 0), from the Navier equations of
    û(y) e^{ikx}: w = (Û, V̂, Û′, V̂′), w′ = M(k) w with
        Û″ = [(λ + 2μ) k² Û − (λ + μ) i k V̂′] / μ,  V̂″ = [μ k² V̂ − (λ + μ) i k Û′] / (λ + 2μ),
    w(h) = exp(M h) w(0) from the base's two free unknowns (bonded: Û′, V̂′; roller: Û, V̂′),
    and the top tractions t̂_x = μ (Û′ + i k V̂) = 0, t̂_y = (λ + 2μ) V̂′ + λ i k Û = 1."""
    from scipy.linalg import expm
    if base not in BASES:
        raise ValueError(f"base must be one of {BASES}, not {base!r}")
    k = np.atleast_1d(np.asarray(k, dtype=float))
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    out = 2.0 * (1.0 - nu**2) / (E * k)                       # the half-space, for large kh
    deep = k * h < HALF_SPACE_KH
    kk = k[deep].astype(complex)
    M = np.zeros((kk.size, 4, 4), dtype=complex)
    M[:, 0, 2] = M[:, 1, 3] = 1.0
    M[:, 2, 0] = (lam + 2 * mu) * kk**2 / mu
    M[:, 2, 3] = -(lam + mu) * 1j * kk / mu
    M[:, 3, 1] = mu * kk**2 / (lam + 2 * mu)
    M[:, 3, 2] = -(lam + mu) * 1j * kk / (lam + 2 * mu)
    P = expm(M * h)
    free = [2, 3] if base == "bonded" else [0, 3]            # the base's unknown components
    top = P[:, :, free]                                       # w(h) per unit free unknown
    tx = mu * (top[:, 2, :] + 1j * kk[:, None] * top[:, 1, :])
    ty = (lam + 2 * mu) * top[:, 3, :] + lam * 1j * kk[:, None] * top[:, 0, :]
    T = np.stack([tx, ty], axis=1)                            # tractions per unit unknown
    rhs = np.broadcast_to(np.array([0.0, 1.0], dtype=complex), (kk.size, 2))
    a = np.linalg.solve(T, rhs[..., None])[..., 0]      # a stack of 2-vectors (numpy 1 and 2)
    out[deep] = np.einsum("nj,nj->n", top[:, 1, :], a).real
    return out


def korteweg_width(eps: float) -> float:
    """Standard deviation of |∇c|² ∝ sech⁴(2ξ/ε) across the interface:
    (ε/2) √(∫z² sech⁴z dz / ∫sech⁴z dz) = (ε/2) √((π² − 6)/12)."""
    return eps / 2.0 * math.sqrt((math.pi**2 - 6.0) / 12.0)


def surface_uy(x, load_hat, h: float, E: float, nu: float, k_max: float,
               k_points: int = 200_000, base: str = "bonded", surface_tension: float = 0.0):
    """u_y(x) = (1/π) ∫₀^∞ G(k) t̂_y(k) cos(kx) dk for an even load with transform
    `load_hat(k)` that vanishes beyond k_max and stays finite at k → 0; G = G_yy/(1 + Υ k² G_yy)
    with the solid's uniform surface tension Υ = `surface_tension`. The roller kernel, smooth
    in k, is evaluated on 4000 points and interpolated (k G_yy, to 1e-9)."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    k = np.linspace(k_max / k_points, k_max, k_points)
    if base == "bonded":
        G = G_yy(k, h, E, nu)
    else:
        coarse = np.geomspace(k[0], k[-1], 4000)
        G = np.interp(np.log(k), np.log(coarse), coarse * G_yy_layer(coarse, h, E, nu, base)) / k
    G = G / (1.0 + surface_tension * k**2 * G)
    integrand = G * load_hat(k)
    dk = k[1] - k[0]
    out = np.empty_like(x)
    for i in range(0, len(x), 64):          # by blocks of x: bounded memory
        block = x[i:i + 64]
        out[i:i + 64] = np.cos(np.outer(block, k)) @ integrand * dk / math.pi
    return out


def droplet_ridge(x, a: float, force: float, width: float, h: float, E: float, nu: float,
                  base: str = "bonded", surface_tension: float = 0.0):
    """u_y(x) under pulls `force` (Gaussians of std `width`) at ±a and the balancing uniform
    pressure force/a on |x| < a, on a layer with the given base and surface tension."""
    def load_hat(k):
        return force * (2.0 * np.cos(k * a) * np.exp(-0.5 * (k * width) ** 2)
                        - 2.0 * np.sin(k * a) / (k * a))
    return surface_uy(x, load_hat, h, E, nu, k_max=12.0 / width, base=base,
                      surface_tension=surface_tension)


def ridge_metrics(x, uy) -> dict:
    """Height (max u_y), its position, and the width at half height of the ridge around it
    (the half-height crossings interpolated linearly between the samples)."""
    x, uy = np.asarray(x), np.asarray(uy)
    i = int(np.argmax(uy))
    half = uy[i] / 2.0
    left = i
    while left > 0 and uy[left] > half:
        left -= 1
    right = i
    while right < len(uy) - 1 and uy[right] > half:
        right += 1

    def crossing(a, b):     # between samples a and b, one above half and one at or below it
        return x[a] + (half - uy[a]) / (uy[b] - uy[a]) * (x[b] - x[a]) if uy[b] != uy[a] else x[a]

    return {"height": float(uy[i]), "x_peak": float(x[i]),
            "fwhm": float(crossing(right - 1, right) - crossing(left, left + 1))}


def scene_base(s) -> str:
    """The reference's base for a droplet scene: its bottom condition."""
    return "bonded" if s["boundary"]["bottom"] == "clamped" else "roller"


def scene_reference(s, x, base: str | None = None):
    """u_y(x − x_c) of a droplet scene `s` (a validated Scene) at rest: pulls γ sin θ at
    ±R sin θ spread like its Korteweg stress, the Laplace pressure between them, the plane-strain
    (E*, ν*) of the model's 2D solid, its layer thickness, its base (or `base`), and γ_SV as the
    surface tension with the surface_stress block (uniform only at θ = 90°, where γ_SL = γ_SV:
    elsewhere the jump γ cos θ at the contact lines is left out)."""
    fl, so, w = s["fluid"], s["solid"], s["wetting"]
    E, nu = so["E"], so["nu"]
    E_star, nu_star = plane_strain_equivalent(E / (3 * (1 - 2 * nu)), E / (2 * (1 + nu)))
    theta = math.radians(w["theta_deg"])
    R = s["droplet"]["R"]
    tension = s["surface_stress"]["gamma_sv"] if "surface_stress" in s else 0.0
    return droplet_ridge(x, R * math.sin(theta), fl["gamma"] * math.sin(theta),
                         korteweg_width(s["numerics"]["eps"]), s["geometry"]["solid_thickness"],
                         E_star, nu_star, base or scene_base(s), tension)
