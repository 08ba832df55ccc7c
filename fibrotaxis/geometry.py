"""The geometry of droplets and mesh sizes, pure Python (no dolfinx, no gmsh).

Shared by the scene rules (does the droplet fit the box, does the mesh resolve the interface)
and the meshing (where to refine), so that both compute the same caps and sizes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Cap", "cap_extent", "cap_on_plane", "cap_size", "relaxed_radius", "relaxation_caps",
           "mesh_sizes", "resolved_length", "RESOLUTIONS", "MIN_POINTS_PER_EPS", "BAND_IN_EPS",
           "TRANSITION_IN_H_FAR", "BAND_IN_FLAG_THICKNESS", "THETA0_WITHOUT_WETTING_DEG",
           "RELAXATION_SAMPLES"]

#: interface widths per mesh size at the interface, per preset (refinement ratio 1.5, then
#: 4/3): the droplet's velocity converges from "finest" on (docs/studies/convergence.md#convergence-in-h)
RESOLUTIONS = {"coarse": 2.0, "medium": 3.0, "fine": 4.5, "finest": 6.0}
#: the rule enforced for any mesh: h_interface <= eps / MIN_POINTS_PER_EPS. The 10 %–90 % width
#: of the equilibrium profile c = (1 + tanh(2 x / eps)) / 2 is 1.1 eps, so this keeps at least
#: two elements across it; the "medium" preset is the usual h <= eps/3.
MIN_POINTS_PER_EPS = 2.0
#: width of the h_interface band on either side of an interface, in units of eps: the
#: equilibrium profile goes from c = 0.05 to 0.95 over 1.47 eps, so +-1.5 eps holds it whole.
BAND_IN_EPS = 1.5
#: the size grows from h_interface to h_far over this many h_far (a gentle grading)
TRANSITION_IN_H_FAR = 2.0
#: the channel's h_interface band around the cylinder and the flag, in flag thicknesses: it
#: holds the boundary layers (thickness ~ D/sqrt(Re) = 0.2 D at Re = 20, i.e. one thickness)
BAND_IN_FLAG_THICKNESS = 1.0
#: the initial cap angle of a droplet without a wetting block: its wall condition is then
#: grad c . n = 0, a 90° contact angle, so the cap starts at rest
THETA0_WITHOUT_WETTING_DEG = 90.0
#: angles sampled from theta0 to theta when choosing the relaxation caps: at most 0.25° apart
#: (180°/720), so consecutive samples are far closer than the band the caps are spaced by
RELAXATION_SAMPLES = 721


@dataclass(frozen=True)
class Cap:
    """A droplet's initial circle (sphere in 3D): centre and radius."""
    centre: tuple[float, ...]
    radius: float


def cap_extent(R: float, theta_deg: float, x0: float, base: float) -> tuple[float, float, float]:
    """x range and top of a circular cap of radius R meeting the line y = base at angle theta."""
    th = math.radians(theta_deg)
    half = R if th > math.pi / 2 else R * math.sin(th)
    return x0 - half, x0 + half, base + R * (1 - math.cos(th))


def cap_on_plane(R: float, theta_deg: float, x0: float, base: float, rest=()) -> Cap:
    """The cap of radius R meeting the plane y = base at angle theta, centred above x0 (and at
    the further coordinates `rest` in 3D)."""
    return Cap((x0, base - R * math.cos(math.radians(theta_deg))) + tuple(rest), R)


def cap_size(theta_deg: float, dim: int) -> float:
    """Area (2D) or volume (3D) of a circular cap of unit radius meeting a plane at theta."""
    th = math.radians(theta_deg)
    if dim == 2:
        return th - math.sin(th) * math.cos(th)
    return math.pi * (1 - math.cos(th)) ** 2 * (2 + math.cos(th)) / 3


def relaxed_radius(R: float, theta0_deg: float, theta_deg: float, dim: int) -> float:
    """Radius of the cap at theta with the area (volume) of the cap of radius R at theta0."""
    return R * (cap_size(theta0_deg, dim) / cap_size(theta_deg, dim)) ** (1.0 / dim)


def relaxation_caps(cap: Cap, base: float, theta0_deg: float, theta_deg: float,
                    spacing: float) -> tuple[Cap, ...]:
    """The caps of `cap`'s area (volume in 3D) on the plane y = base at the angles from theta0
    to theta (included), each within `spacing` of the previous one: a droplet started at theta0
    relaxes through them, and a mesh refined around them all keeps its interface resolved (on
    an h_far mesh it is distorted and pins). Hausdorff distance of two circles <= |Δcentre| + |ΔR|."""
    dim = len(cap.centre)

    def at(phi):
        R = relaxed_radius(cap.radius, theta0_deg, phi, dim)
        return cap_on_plane(R, phi, cap.centre[0], base, cap.centre[2:])

    gap = lambda a, b: math.dist(a.centre, b.centre) + abs(a.radius - b.radius)  # noqa: E731
    out, last = [], cap
    previous = cap
    for phi in np.linspace(theta0_deg, theta_deg, RELAXATION_SAMPLES)[1:]:
        c = at(phi)
        if gap(c, last) > spacing:
            out.append(previous)
            last = previous
        previous = c
    out.append(previous)          # the equilibrium cap
    return tuple(out)


def resolved_length(s: dict) -> tuple[str, float]:
    """The length the mesh presets divide [m], and its name."""
    if s["geometry"]["kind"] == "turek_hron":
        return "flag thickness", s["geometry"]["flag_size"][1]
    return "eps", s["numerics"]["eps"]


def mesh_sizes(s: dict) -> dict[str, float]:
    """Mesh sizes [m] at the interfaces and far away, from the preset or the explicit keys.

    The preset divides the length the mesh must resolve: the interface width eps with a phase
    field; in the turek_hron channel the flag thickness (coarse: 2 elements across it). Far
    away the size is `numerics.far_size_ratio` times that, unless `numerics.h_far` is given;
    along the solid surface under the droplet's path it is `numerics.h_contact_line`."""
    num = s["numerics"]
    h_int = num["h_interface"] or resolved_length(s)[1] / RESOLUTIONS[num["resolution"]]
    h_far = num["h_far"] or min(num["far_size_ratio"] * h_int, max(s["geometry"]["box"]) / 8)
    return {"h_interface": h_int, "h_far": max(h_far, h_int),
            "h_contact_line": num["h_contact_line"] or h_int}
