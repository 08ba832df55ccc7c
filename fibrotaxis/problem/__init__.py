"""A scene's discrete problem: the mixed space of its blocks' fields (`spaces`), the residual
they compose (`residual`), the boundary conditions of its geometry kind (`boundary`), its
initial state (`initial`), and its transfer to another mesh (`transfer`); the mesh of a scene
(`mesh`) and the solid's material as constants (`materials`). It composes the stages below it
(blocks, scene, parameters, analysis's observables, time, solve, forms, meshes); `run` and
above drive it.

    problem = build(scene)                  # mesh, space, residual, conditions
    set_initial_state(problem)
    solver = newton_solver(problem)
    march(problem.ga, solver, t_end, time_policy(problem), on_step, problem.set_time)
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from fibrotaxis.blocks import BLOCKS
from fibrotaxis.problem.mesh import build_mesh
from fibrotaxis.parameters import dimensionless
from fibrotaxis.scene.rules import field_groups, schur_container, schur_groups
from fibrotaxis.solve import (AMG_COARSENING, NewtonOptions, NewtonSolver, fieldsplit_options,
                              split_name)
from fibrotaxis.time.stepping import policy_from_numerics
from fibrotaxis.solve.tolerances import LINEAR_RTOL

from fibrotaxis.problem.initial import interface_profile, set_initial_state
from fibrotaxis.problem.problem import Problem
from fibrotaxis.problem.transfer import transfer

__all__ = ["Problem", "build", "transfer", "set_initial_state", "interface_profile", "newton_solver",
           "newton_options", "time_policy", "error_scales"]

#: seconds FFCx may wait for another process compiling the same form
JIT_TIMEOUT_S = 120


def build(scene, comm=MPI.COMM_WORLD, dimless=None) -> Problem:
    """The scene's problem on its mesh (built on rank 0 of `comm`, distributed)."""
    dimless = dimless or dimensionless(scene)
    return Problem(scene, build_mesh(scene, dimless.length, comm), dimless)


def newton_options(scene, complements=None) -> NewtonOptions:
    """The scene's numerics.newton_* keys (the paper's tolerances by default) and its linear
    solver: LU, or GMRES (to `tolerances.LINEAR_RTOL`, or Newton's rtol if tighter) over
    numerics.fieldsplit's blocks of fields (default: each physics block's fields together),
    blocks split as Schur complements by numerics.fieldsplit_schur, the complement of a
    field the blocks approximate (`complements`: field → its `fibrotaxis.blocks.Complement`)
    preconditioned by the approximation, where the fields eliminated first include those it
    assumes."""
    numerics = scene["numerics"]
    options = NewtonOptions(rtol=numerics["newton_rtol"], atol=numerics["newton_atol"],
                            stol=numerics["newton_stol"], max_it=numerics["newton_max_it"],
                            reuse_lu=numerics["newton_reuse_lu"],
                            max_residual_growth=numerics["newton_max_growth"] or None)
    options.petsc["snes_linesearch_type"] = numerics["newton_linesearch"]
    if numerics["linear_solver"] == "fieldsplit":
        groups = numerics["fieldsplit"] or field_groups(scene.physics)
        options.fieldsplit = groups
        entries = [schur_groups(e) for e in numerics["fieldsplit_schur"] or []]
        # an entry is named as the fieldsplit block, or the group of another entry, it splits
        options.fieldsplit_schur = {split_name(schur_container(entry, groups, entries)): entry
                                    for entry in entries}
        complements = complements or {}
        options.fieldsplit_user = {
            name: complements[second[0]].kind
            for name, (first, second) in options.fieldsplit_schur.items()
            if len(second) == 1 and second[0] in complements
            and set(complements[second[0]].after) <= set(first)}
        del options.petsc["pc_factor_mat_solver_type"]
        vectors = [f.name for name, b in BLOCKS.items() if scene.uses(name) for f in b.fields
                   if f.vector]
        coarsening = numerics["amg_coarsening"]
        if coarsening == "auto":
            coarsening = "hmis" if scene.dim == 3 else "falgout"
        options.petsc.update(fieldsplit_options([split_name(g) for g in groups],
                                                numerics["fieldsplit_type"],
                                                options.fieldsplit_schur,
                                                options.fieldsplit_user, vectors,
                                                min(LINEAR_RTOL, numerics["newton_rtol"]),
                                                AMG_COARSENING[coarsening]))
    return options


def newton_solver(problem: Problem, options: NewtonOptions | None = None) -> NewtonSolver:
    """Newton on the problem's residual and conditions, converged per field by name; a
    Schur complement the blocks approximate (`Problem.schur_approximations`) preconditioned
    by the approximation."""
    approximations = problem.schur_approximations()
    return NewtonSolver(problem.residual, problem.y, problem.bcs,
                        fields=problem.fields.owned_dofs(),
                        options=options or newton_options(problem.scene, approximations),
                        form_compiler=problem.form_options, jit={"timeout": JIT_TIMEOUT_S},
                        schur_forms={name: c.forms for name, c in approximations.items()},
                        components=problem.fields.components())


def error_scales(problem: Problem) -> tuple:
    """The natural scale of each differential field (in the space's order) for the time-error
    norm (fibrotaxis.time.stepping.Adaptive), None for a field not judged. With a phase field only
    c is judged (scale 1, its range): the droplet's motion is in c, and v and u are slaved to
    it on time scales far below the motion's (the velocity's start-up transient, the air's
    capillary oscillations, the solid's elastic waves), which generalized-α with ρ∞ < 1 damps
    instead of resolving (docs/numerics.md). Without a phase field v (velocity unit) and u
    (elastocapillary length ζ, or 1) are judged."""
    zeta = problem.dimless.zeta
    slaved = "c" in problem.fields
    scale = {"c": 1.0, "v": None if slaved else 1.0,
             "u": None if slaved else (min(np.atleast_1d(zeta)) if zeta is not None else 1.0)}
    return tuple(scale[name] for name in problem.fields.differential)


def time_policy(problem: Problem):
    """The scene's time stepping (fixed or adaptive), in dimensionless time."""
    return policy_from_numerics(problem.scene["numerics"], problem.dimless.time,
                                error_scales(problem))
