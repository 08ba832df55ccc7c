"""A validated scene's mesh: its builder spec in the paper's length unit R (the droplet radius;
the tube radius for the tube), one function per geometry kind, and the mesh built from it.

The driver side of `fibrotaxis.meshes`, whose builders know specs only.
"""

from __future__ import annotations

import dataclasses

from mpi4py import MPI

from fibrotaxis.geometry import (BAND_IN_EPS, BAND_IN_FLAG_THICKNESS, TRANSITION_IN_H_FAR, Cap,
                       cap_extent, cap_on_plane, relaxation_caps)
from fibrotaxis.meshes import ChannelSpec, LayerSpec, MeshData, TubeSpec, build

__all__ = ["mesh_spec", "build_mesh", "follow_spec", "droplet_band"]


def build_mesh(scene, length_unit: float, comm=MPI.COMM_WORLD) -> MeshData:
    """Build the scene's mesh (on rank 0 of `comm`, distributed), lengths in `length_unit`."""
    return build(mesh_spec(scene, length_unit), comm)


def mesh_spec(scene, length_unit: float):
    """The builder spec of a scene, lengths divided by `length_unit` (R)."""
    return _SPECS[scene["geometry"]["kind"]](scene, 1.0 / length_unit)


def follow_spec(scene, length_unit: float, points):
    """The scene's layer spec refined around `points` (in R, reference coordinates: the
    droplet's present interface and inside) instead of its initial cap: the mesh of a remesh."""
    return dataclasses.replace(mesh_spec(scene, length_unit), caps=(), swept=(),
                               interface=tuple(map(tuple, points)))


def droplet_band(scene, s: float = 1.0) -> float:
    """The h_interface band around the droplet, scaled by s: the profile's (BAND_IN_EPS eps),
    widened by the remesh margin when the refinement follows the interface."""
    num = scene["numerics"]
    margin = num["remesh_margin"] * num["eps"] * s if num["follow_interface"] else 0.0
    return _eps_band(scene, s) + margin


def _sizes(scene, s: float) -> tuple[float, float]:
    """h_interface and h_far, scaled by s."""
    sizes = scene.mesh_sizes()
    return sizes["h_interface"] * s, sizes["h_far"] * s


def _eps_band(scene, s: float) -> float:
    """The h_interface band on either side of a phase-field interface, scaled by s."""
    return BAND_IN_EPS * (scene["numerics"]["eps"] * s)


def _channel_spec(scene, s: float) -> ChannelSpec:
    geo, (h, H) = scene["geometry"], _sizes(scene, s)
    length, thickness = (x * s for x in geo["flag_size"])
    return ChannelSpec(length=geo["box"][0] * s, height=geo["box"][1] * s,
                       centre=tuple(x * s for x in geo["cylinder_centre"]),
                       radius=geo["cylinder_radius"] * s, flag_length=length,
                       flag_thickness=thickness, h_near=h, h_far=H,
                       band=BAND_IN_FLAG_THICKNESS * thickness,
                       transition=TRANSITION_IN_H_FAR * H, solid=scene.uses("solid"))


def _tube_spec(scene, s: float) -> TubeSpec:
    (length, radius), (h, H) = (x * s for x in scene["geometry"]["box"]), _sizes(scene, s)
    band = _eps_band(scene, s)
    x_from = scene["interface"]["x0"] * s - band if "interface" in scene else 0.0
    return TubeSpec(length=length, radius=radius, h_interface=h, h_far=H, x_from=x_from,
                    transition=TRANSITION_IN_H_FAR * H)


def _layer_spec(scene, s: float) -> LayerSpec:
    geo, (h, H) = scene["geometry"], _sizes(scene, s)
    box = tuple(x * s for x in geo["box"])
    t = (geo["solid_thickness"] or 0.0) * s
    band = _eps_band(scene, s)
    caps, swept, regions = _droplet_refinement(scene, s, box, t, band)
    return LayerSpec(box=box, solid_thickness=t, h_interface=h, h_far=H, band=band,
                     droplet_band=droplet_band(scene, s) if "droplet" in scene else band,
                     transition=TRANSITION_IN_H_FAR * H, caps=caps, swept=swept,
                     filled=scene["numerics"]["follow_interface"],
                     regions=regions, sized_regions=_contact_line_strip(scene, s, box, t, band),
                     symmetric=geo["symmetric_mesh"], half=geo["half_domain"])


def _contact_line_strip(scene, s: float, box, t: float, band: float):
    """The strip along the solid surface, `band` to either side, refined to
    numerics.h_contact_line where the contact lines and the ridge tips go: over the droplet's
    path (kept through the remeshes that follow the interface), or its initial base without a
    path, widened by the band; in 3D over the droplet's z extent."""
    h_cl = scene["numerics"]["h_contact_line"]
    if h_cl is None:
        return ()
    d = scene["droplet"]
    if d["path"]:
        a, b = (x * s for x in d["path"])
    else:
        a, b, _ = cap_extent(d["R"] * s, d["theta0_deg"], d["x0"] * s, t)
    lo, hi = (a - band, t - band), (b + band, t + band)
    if len(box) == 3:
        z, R = box[2] / 2, d["R"] * s
        lo, hi = lo + (z - R - band,), hi + (z + R + band,)
    return ((lo, hi, h_cl * s),)


def _droplet_refinement(scene, s: float, box, t: float, band: float):
    """The layer's refinement for the droplet (none without one): its initial cap, the caps it
    relaxes through (when it starts away from its contact angle), the box of its path."""
    if "droplet" not in scene:
        return (), (), ()
    d = scene["droplet"]
    R, z = d["R"] * s, ((box[2] / 2,) if len(box) == 3 else ())
    if d["y0"] is not None:
        cap = Cap((d["x0"] * s, t + d["y0"] * s) + z, R)
    else:
        cap = cap_on_plane(R, d["theta0_deg"], d["x0"] * s, t, z)
    swept = ()
    if "wetting" in scene and scene["wetting"]["theta_deg"] != d["theta0_deg"]:
        swept = relaxation_caps(cap, t, d["theta0_deg"], scene["wetting"]["theta_deg"], band)
    if not d["path"] or scene["numerics"]["follow_interface"]:
        return (cap,), swept, ()
    a, b = (x * s for x in d["path"])
    lo, hi = (a, t - band), (b, cap.centre[1] + R + band)
    if len(box) == 3:  # the cap's z extent
        lo, hi = lo + (cap.centre[2] - R - band,), hi + (cap.centre[2] + R + band,)
    return (cap,), swept, ((lo, hi),)


_SPECS = {"layer": _layer_spec, "tube": _tube_spec, "turek_hron": _channel_spec}
