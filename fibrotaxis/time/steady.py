"""Steady states by Newton with continuation in the load. Generic: it drives a Newton solver on
an integrator's unknown (`GeneralizedAlpha`, whose rates stay zero: the steady residual) and a
`set_load(λ)` callback (the loads scaled by λ ∈ (0, 1]).

The full load is tried first. When Newton fails, the increment from the last converged load is
halved (at most `max_halvings` times in a row); after a success it doubles again, capped by what
is left to 1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fibrotaxis.time.stepping import StepFailure, attempt


@dataclass
class ContinuationReport:
    steps: int = 0
    rejected: int = 0
    newton_iterations: int = 0
    loads: list = field(default_factory=list)


def continuation(ga, solver, set_load, on_step=None, max_halvings: int = 8) -> ContinuationReport:
    """Reach λ = 1 by Newton from the last converged state; accept each converged solve as the
    state (`ga.commit()`). `on_step(result, load)` after every accepted solve."""
    report = ContinuationReport()
    load, increment, halvings = 0.0, 1.0, 0
    while load < 1.0:
        target = min(1.0, load + increment)
        set_load(target)
        result = attempt(ga, solver)
        report.newton_iterations += result.iterations
        if not result.converged:
            report.rejected += 1
            halvings += 1
            if halvings > max_halvings:
                set_load(load)
                raise StepFailure(f"steady solve stopped at load {load:.4g}: Newton failed "
                                  f"{halvings} times down to the increment {increment:.3g} "
                                  f"({result.reason}); last converged state kept")
            increment /= 2
            continue
        ga.commit()
        load, halvings = target, 0
        report.steps += 1
        report.loads.append(load)
        if on_step is not None:
            on_step(result, load)
        increment = 2 * increment
    return report
