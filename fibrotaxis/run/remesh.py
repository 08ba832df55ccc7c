"""A fine band that follows the droplet (`numerics.follow_interface`): instead of refining the
whole region the droplet may travel through (`droplet.path`), the mesh is h_interface fine only
within 1.5 ε + margin of where the interface was when the mesh was made and inside the liquid
(whose flow carries the droplet's dissipation), and the problem is
rebuilt on a new mesh, its state carried over (`problem.transfer`, mass restored), once the
interface has moved more than the margin from there. The profile (c from 0.05 to 0.95 over
±1.5 ε, geometry.BAND_IN_EPS) thus always lies in h_interface cells.

The interface is the c = 1/2 level set of the accepted state in reference coordinates (the
mesh is the reference configuration; the fields are carried in it), on the fluid side.
"""

from __future__ import annotations

import numpy as np

from fibrotaxis.analysis import diagnostics as D
from fibrotaxis.problem import mesh as meshing
from fibrotaxis.meshes import build as build_mesh
from fibrotaxis.problem import transfer

__all__ = ["InterfaceFollower", "interface_points", "liquid_points", "distance_to_refinement"]


def interface_points(problem) -> np.ndarray:
    """The c = 1/2 points of the accepted state on the fluid side (reference coordinates, R)."""
    points = D.level_set_points(problem.field("c"), 0.5)
    surface = problem.meshdata.spec.solid_thickness
    return points[points[:, 1] >= surface * (1 - 1e-12)]


def liquid_points(problem) -> np.ndarray:
    """The nodes of c where c > 1/2 (reference coordinates, R), gathered on every rank."""
    c = problem.field("c")
    V = c.function_space
    n = V.dofmap.index_map.size_local
    x = V.tabulate_dof_coordinates()[:n, :problem.mesh.geometry.dim]
    return np.vstack(problem.mesh.comm.allgather(x[c.x.array[:n] > 0.5]))


def distance_to_refinement(spec, points: np.ndarray) -> np.ndarray:
    """Per point, its distance to what the layer spec's droplet band is centred on: its caps'
    circles (discs when `filled`) and its interface points."""
    d = np.full(len(points), np.inf)
    for cap in spec.caps + spec.swept:
        gap = np.linalg.norm(points - np.array(cap.centre), axis=1) - cap.radius
        d = np.minimum(d, np.maximum(gap, 0.0) if spec.filled else np.abs(gap))
    if spec.interface:
        anchor = np.asarray(spec.interface)
        for chunk in np.array_split(np.arange(len(points)), max(1, len(points) // 512)):
            gaps = np.linalg.norm(points[chunk, None, :] - anchor[None, :, :], axis=2)
            d[chunk] = np.minimum(d[chunk], gaps.min(axis=1))
    return d


class InterfaceFollower:
    """Decides after each accepted step whether the interface has left its band, and remeshes.

    `events` lists the remeshes: the (dimensionless) time, how far the interface had moved
    (in ε) and the dofs before and after."""

    def __init__(self, problem):
        self.margin = problem.scene["numerics"]["remesh_margin"]   # in eps
        self.length_unit = problem.dimless.length
        self.events: list[dict] = []

    def moved(self, problem) -> float:
        """How far the interface has moved from where the mesh was refined, in ε."""
        points = interface_points(problem)
        if len(points) == 0:
            return 0.0
        return float(distance_to_refinement(problem.meshdata.spec, points).max()
                     / problem.dimless.Cn)

    def due(self, problem) -> bool:
        return self.moved(problem) > self.margin

    def remesh(self, problem):
        """The problem rebuilt on a mesh refined around the present interface."""
        moved = self.moved(problem)
        # the inside too: the liquid's flow, whose dissipation sets the droplet's speed, stays
        # as resolved as in the path box
        points = np.vstack([interface_points(problem), liquid_points(problem)])
        # in an order of their own, not the ranks': gmsh's mesh depends on it, and a run on
        # N ranks must not depend on how its mesh was partitioned
        points = points[np.lexsort(points.T[::-1])]
        spec = meshing.follow_spec(problem.scene, self.length_unit, points)
        relaxation = problem.scene["numerics"]["remesh_relaxation"] / problem.dimless.time
        new = transfer(problem, build_mesh(spec, problem.mesh.comm), relaxation)
        self.events.append({"t": problem.ga.t, "moved_eps": moved,
                            "dofs_before": problem.dofs, "dofs_after": new.dofs})
        return new
