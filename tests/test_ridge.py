"""The small-strain ridge reference (fibrotaxis.verification.ridge) against the closed forms it must meet."""

import math

import numpy as np
import pytest

from fibrotaxis.verification import ridge

H, E = 1.0, 1.0


@pytest.mark.parametrize("nu", [0.25, 0.49])
def test_compliance_limits(nu):
    """Thin layer (k → 0) and half-space (k h ≫ 1) limits of G_yy."""
    thin = H * (1 + nu) * (1 - 2 * nu) / (E * (1 - nu))
    assert ridge.G_yy(1e-6, H, E, nu) == pytest.approx(thin, rel=1e-9)
    assert ridge.G_yy(1e-3, H, E, nu) == pytest.approx(thin, rel=1e-4)
    k = 40.0
    assert ridge.G_yy(k, H, E, nu) == pytest.approx(2 * (1 - nu**2) / (E * k), rel=1e-12)


@pytest.mark.parametrize("nu, c_yy", [(0.25, -0.4774), (0.49, -0.9376)])
def test_a_gaussian_line_force_gives_the_logarithmic_near_field(nu, c_yy):
    """u_y(0) under a Gaussian pull of width w = 0.01 h: (2(1 − ν²)F/(πE)) [ln(h/w) + c_yy +
    (γ_E + ln 2)/2] (accurate to 2e-5 relative at this width)."""
    w, F = 0.01 * H, 1.0
    u0 = ridge.surface_uy(0.0, lambda k: F * np.exp(-0.5 * (k * w) ** 2), H, E, nu,
                          k_max=12 / w, k_points=400_000)[0]
    expected = 2 * (1 - nu**2) * F / (math.pi * E) * (
        math.log(H / w) + c_yy + (0.5772156649 + math.log(2)) / 2)
    assert u0 == pytest.approx(expected, rel=2e-4)


def test_droplet_load_is_balanced_and_peaks_at_the_contact_lines():
    a, w = 4.0, 0.05
    x = np.linspace(-12, 12, 2401)
    uy = ridge.droplet_ridge(x, a, 1.0, w, H, E, 0.49)
    m = ridge.ridge_metrics(x[x > 0], uy[x > 0])
    assert m["x_peak"] == pytest.approx(a, abs=0.02) and m["height"] > 0
    assert abs(uy[-1]) < 2e-3 * m["height"]                 # decays outside (e^{−x/1.34h})
    assert uy[1200] < 0                                     # pressed down under the droplet
    assert np.allclose(uy, uy[::-1])                        # even


def test_plane_strain_equivalent_of_the_2d_solid():
    E3, nu = 1.0, 0.25
    kappa, mu = E3 / (3 * (1 - 2 * nu)), E3 / (2 * (1 + nu))
    Es, nus = ridge.plane_strain_equivalent(kappa, mu)
    assert nus == pytest.approx(0.2) and Es == pytest.approx(0.96)
    z = np.linspace(-12.0, 12.0, 20001)                     # the variance of sech⁴, by quadrature
    w = 1.0 / np.cosh(z) ** 4
    assert ridge.korteweg_width(1.0) == pytest.approx(
        0.5 * math.sqrt(np.trapz(z * z * w, z) / np.trapz(w, z)), rel=1e-6)


@pytest.mark.parametrize("nu", [0.25, 0.49])
def test_the_layer_kernel_reproduces_the_bonded_closed_form(nu):
    """The Navier-equation kernel with the bonded base against the closed form, from the thin
    layer to the half-space: 1e-9 (measured 3.6e-10: the matrix exponential's round-off)."""
    h, E = 50e-6, 30e3
    k = np.geomspace(1e-3 / h, 40 / h, 200)
    assert np.allclose(ridge.G_yy_layer(k, h, E, nu, "bonded"), ridge.G_yy(k, h, E, nu), rtol=1e-9)


@pytest.mark.parametrize("nu", [0.25, 0.49])
def test_the_roller_layer_limits(nu):
    """Long waves: σ_xy vanishes at both faces, so σ_xx cannot vary and the layer is in plane
    stress laterally: û_y/t̂_y → h (1 − ν²)/E (the bonded layer's h/(λ + 2μ) is stiffer);
    short waves: the half-space, whatever the base."""
    h, E = 50e-6, 30e3
    assert ridge.G_yy_layer(1e-4 / h, h, E, nu, "roller")[0] == pytest.approx(h * (1 - nu**2) / E, rel=1e-6)
    short = np.array([20.0, 30.0]) / h
    assert np.allclose(ridge.G_yy_layer(short, h, E, nu, "roller"), 2 * (1 - nu**2) / (E * short), rtol=1e-12)
    with pytest.raises(ValueError, match="base"):
        ridge.G_yy_layer(1 / h, h, E, nu, "glued")


@pytest.mark.parametrize("std, bonded, roller", [(3.4e-6, 1.752, 2.050), (6.8e-6, 1.256, 1.550)])
def test_the_roller_base_raises_the_ridge(std, bonded, roller):
    """A droplet's ridge (E = 30 kPa, ν = 0.49, h = 50 µm, R = 200 µm, θ = 96.24°) on either base
    against the values derived independently with the same method (the project's reference
    notes, 4 digits printed: 1e-3 relative); the centre of the droplet sinks 5× more on the
    roller (-0.29 against -0.06 µm)."""
    h, E, nu, R, theta = 50e-6, 30e3, 0.49, 200e-6, math.radians(96.24)
    x = np.linspace(0, 400e-6, 801)
    ub, ur = (ridge.droplet_ridge(x, R * math.sin(theta), 0.046 * math.sin(theta), std, h, E, nu,
                                  base=b) for b in ridge.BASES)
    assert ub.max() * 1e6 == pytest.approx(bonded, rel=1e-3)
    assert ur.max() * 1e6 == pytest.approx(roller, rel=1e-3)
    assert ur[0] * 1e6 == pytest.approx(-0.29, abs=0.005) and ub[0] * 1e6 == pytest.approx(-0.06, abs=0.005)


def test_a_surface_tension_on_a_floppy_layer_is_a_membrane():
    """On a layer far softer than its surface tension (E → 0) the kernel G/(1 + Υk²G) tends to
    1/(Υk²), a membrane under tension Υ: u_y'' = −t_y/Υ. Under the droplet's load (pulls f at
    ±a, the pressure f/a between them) it is flat outside and a parabola inside, rising by
    (f/Υ)(a/2 − σ/√(2π)) from the centre to the contact lines: a/2 for point pulls, less the
    rounding of the slope's jump by the Gaussian pulls of std σ (−0.8 % at σ = a/100)."""
    a, f, gamma, std = 200e-6, 0.046, 0.046, 2e-6
    x = np.array([0.0, a, 2 * a, 3 * a])
    u = ridge.droplet_ridge(x, a, f, std, 50e-6, 1e-6, 0.3, surface_tension=gamma)
    assert u[1] - u[0] == pytest.approx(f / gamma * (a / 2 - std / math.sqrt(2 * math.pi)), rel=1e-4)
    assert abs(u[3] - u[2]) < 1e-3 * (u[1] - u[0])
    # and on a stiff layer the tension lowers the ridge: E = 30 kPa, Υ = γ, roller base
    args = (np.linspace(0, 2 * a, 401), a, f, ridge.korteweg_width(12e-6), 50e-6, 3e4, 0.49, "roller")
    bare, tense = (ridge.ridge_metrics(args[0], ridge.droplet_ridge(*args, surface_tension=s))
                   for s in (0.0, gamma))
    assert 0.75 < tense["height"] / bare["height"] < 0.85 and tense["fwhm"] > bare["fwhm"]
