"""Time marching: a geometric start-up ramp to the scene's Δt and retry-on-failure. Generic: it
needs a stepper with `ga` (GeneralizedAlpha) and `step()` returning a NewtonResult.

A non-equilibrium start (a cap at the wrong angle, an impulsively started inflow) does not
converge with the full Δt; the ramp starts at `start_fraction` Δt and doubles. A failed step is
redone from the restored state at t_n with half the step, at most `max_halvings` times; then the
march stops with a clear reason and the last good state kept.
"""

from __future__ import annotations

from dataclasses import dataclass, field


class StepFailure(RuntimeError):
    """A step failed even at the smallest allowed Δt; the model holds the last good state."""


@dataclass
class MarchReport:
    steps: int = 0
    rejected: int = 0
    newton_iterations: int = 0
    status: str = "completed"
    dts: list = field(default_factory=list)


def march(stepper, t_end: float, dt: float, on_step=None, start_fraction: float = 0.01,
          max_halvings: int = 6) -> MarchReport:
    """Advance to t_end (dimensionless). `on_step(stepper, result)` after every accepted step."""
    ga = stepper.ga
    report = MarchReport()
    current = min(dt * start_fraction, dt)
    while ga.t < t_end * (1 - 1e-12):
        h = min(current, t_end - ga.t)
        for attempt in range(max_halvings + 1):
            ga.set_dt(h)
            result = stepper.step()
            report.newton_iterations += result.iterations
            if result.converged:
                break
            report.rejected += 1
            h /= 2
        else:
            report.status = (f"stopped at t = {ga.t:.6g}: Newton failed {max_halvings + 1} times "
                             f"down to dt = {2 * h:.3g} ({result.reason}); last good state kept")
            raise StepFailure(report.status)
        report.steps += 1
        report.dts.append(h)
        if on_step is not None:
            on_step(stepper, result)
        current = min(2 * h, dt) if h >= current else h  # ramp up; after a failure keep h
    return report
