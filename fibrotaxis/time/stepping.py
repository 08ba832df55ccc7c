"""Time marching with retry-on-failure, at fixed steps or error-controlled ones. Generic: it
drives an integrator (`GeneralizedAlpha`: stages, updates, the error estimate) and a nonlinear
solver (anything with `solve() -> NewtonResult` on the integrator's unknown), and calls
`set_time(t)` (time-dependent data at t_{n+1}) before each attempt when given one; it knows no
physics. One loop serves both step policies.

Fixed steps (`FixedSteps`): a geometric start-up ramp from `start_fraction` Δt, doubling to Δt
(a non-equilibrium start does not converge with the full step).

Adaptive steps (`Adaptive`): after each converged attempt the integrator's local error estimate
(`GeneralizedAlpha.local_error`: y_{n+1} − ŷ_{n+1}, order q = 3) is measured per differential
field relative to that field's size S, its largest max-norm over the accepted states so far,
but not less than the field's natural scale A (given by the stepper's model, e.g. the capillary
velocity for v, the elastocapillary length for u):

    err = max_fields ‖y_{n+1} − ŷ_{n+1}‖∞ / (tol max(S, A))

The floor A matters at a start from rest: there ẏ_0 = 0 is not the true rate, the first
estimates of a field growing from zero are O(1) relative to its (O(Δt)) size whatever Δt, and
only a scale it will grow to makes them meaningful. Without scales a field still at zero is not
judged until it has a size; a field whose scale is None is never judged (the model's choice:
a fast variable slaved to the slow ones, whose transients the integrator damps).

The step is accepted when err ≤ tol, and the next one is chosen by a PI controller
(Gustafsson 1991): Δt_{n+1} = Δt_n · s · (tol/err_n)^{0.7/q} (err_{n−1}/err_n)^{0.4/q}, the
factor bounded to [1/5, 2], and to ≤ `slow_newton`/its after a solve of its ≥ `slow_newton`
Newton iterations (no growth at `slow_newton`, a shrink beyond). A rejected step is redone
from the restored state at t_n with Δt · max(1/5, s (tol/err)^{1/p}), p the order the error
showed the last time two attempts of one step could be compared (a rejected one and the next,
p = log(err₀/err₁)/log(Δt₀/Δt₁), within [`MIN_ORDER`, q]; q until then): in the coupled runs
the estimate of c falls like Δt^1.2–1.4 where the tolerance limits the step, not like Δt³, and
a redo sized for q was rejected again, 2–3 times in a row.

Either way a failed Newton solve (or a converged one whose state a `guard` rejects) is redone
from the restored state at t_n with half the step; the march stops with `StepFailure` (the
model keeping the last good state) when the step would fall below its minimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: the lowest error order a retry assumes (an estimate that hardly shrinks with Δt, as after a
#: remesh, is cut by up to the shrink bound at once)
MIN_ORDER = 0.5


class StepFailure(RuntimeError):
    """A step failed even at the smallest allowed Δt; the model holds the last good state."""


@dataclass
class Step:
    """An accepted step, as `on_step` sees it."""
    dt: float
    error: float        # err relative to the tolerance (nan at fixed steps)
    rejections: int     # attempts redone before it
    next_dt: float = math.nan   # the step the policy chose next (its state already updated)
    #: Newton iterations spent in the attempts redone before it (the accepted one's aside)
    rejected_iterations: int = 0


@dataclass
class MarchReport:
    steps: int = 0
    rejected: int = 0              # attempts redone: Newton failures + error rejections
    newton_failures: int = 0
    newton_iterations: int = 0     # over every attempt, rejected ones included
    status: str = "completed"
    dts: list = field(default_factory=list)


@dataclass
class FixedSteps:
    """Δt fixed, reached by doubling from start_fraction Δt; halved on a Newton failure (and
    kept there), at most `max_halvings` times below the step being tried."""

    dt: float
    #: the first step, as a fraction of Δt: a start from rest (the cap out of its equilibrium
    #: with the solid flat) does not converge with the full step
    start_fraction: float = 0.01
    max_halvings: int = 6
    adaptive = False

    def __post_init__(self):
        self.current = min(self.dt * self.start_fraction, self.dt)
        self.dt_floor = self.current / 2**self.max_halvings

    def first(self) -> float:
        return self.current

    def accepted(self, h, err, newton_its) -> float:
        self.current = min(2 * h, self.dt) if h >= self.current else h  # ramp; keep a cut h
        self.dt_floor = self.current / 2**self.max_halvings
        return self.current

    def failed(self, h) -> float:
        return h / 2


@dataclass
class Adaptive:
    """PI step-size control on the generalized-α local error estimate (see the module doc)."""

    dt0: float
    tol: float = 1e-3
    dt_min: float | None = None   # default dt0 / 10⁶ (a start from rest may need it)
    dt_max: float = math.inf
    safety: float = 0.9
    grow: float = 2.0
    shrink: float = 0.2
    slow_newton: int = 8          # no growth after a solve this slow, shrink after a slower one
    scales: tuple | None = None   # natural scale A of each differential field (default 0)
    adaptive = True

    def __post_init__(self):
        if self.dt_min is None:
            self.dt_min = self.dt0 * 1e-6
        if not 0 < self.tol < 1:
            raise ValueError(f"time tolerance {self.tol} must be in (0, 1)")
        if not 0 < self.dt_min <= self.dt0 <= self.dt_max:
            raise ValueError(f"need dt_min <= dt0 <= dt_max, got {self.dt_min:g}, {self.dt0:g}, "
                             f"{self.dt_max:g}")
        self.sizes = None
        self.err_prev = None
        self.rejection = None   # (Δt, err) of the step's last rejected attempt
        self.observed = None    # the order the error showed, as in the module doc

    def first(self) -> float:
        return self.dt0

    def error(self, local) -> float:
        """err of a converged attempt from GeneralizedAlpha.local_error()'s per-field norms."""
        blocks, self.order = local
        seen = self.sizes or [a or 0.0 for a in self.scales or [0.0] * len(blocks)]
        self.sizes = [max(size, s) for (_, size), s in zip(blocks, seen)]
        judged = [e / s for (e, _), s, a in zip(blocks, self.sizes, self.scales or self.sizes)
                  if s > 0 and a is not None]
        return max(judged, default=0.0) / self.tol

    def _observe(self, h, err) -> None:
        """The order from the step's last rejected attempt and this one (at a shorter Δt)."""
        if self.rejection is not None:
            h0, err0 = self.rejection
            if h < h0 and err > 0:
                p = math.log(err0 / err) / math.log(h0 / h)
                self.observed = min(max(p, MIN_ORDER), self.order)
        self.rejection = None

    def accepted(self, h, err, newton_its) -> float:
        self._observe(h, err)
        q = self.order
        e = max(err, 1e-10)
        factor = self.safety * e ** (-0.7 / q)
        if self.err_prev is not None:
            factor *= (self.err_prev / e) ** (0.4 / q)
        self.err_prev = e
        factor = min(max(factor, self.shrink), self.grow)
        if newton_its >= self.slow_newton:
            # Newton's iterations per unit time are lowest at moderate steps: a slow solve caps
            # the next step, in proportion to its excess over `slow_newton`
            factor = min(factor, max(self.slow_newton / newton_its, self.shrink))
        return min(max(h * factor, self.dt_min), self.dt_max)

    def rejected(self, h, err) -> float:
        self._observe(h, err)
        self.rejection = (h, err)
        order = self.observed or self.order
        return h * max(self.shrink, self.safety * err ** (-1.0 / order))

    def failed(self, h) -> float:
        return h / 2

    @property
    def dt_floor(self) -> float:
        return self.dt_min


def attempt(ga, solver):
    """Solve for y_{n+1} from the constant predictor y_n; y_n, ẏ_n untouched. On failure (or a
    non-finite state) y is restored to y_n and `result.converged` is False."""
    ga.restore()
    result = solver.solve()
    if not (result.converged and np.all(np.isfinite(ga.y.x.array))):
        result.converged = False
        ga.restore()
    return result


def step(ga, solver):
    """One step of the current Δt: attempt it, and advance if it converged."""
    result = attempt(ga, solver)
    if result.converged:
        ga.advance()
    return result


def march(ga, solver, t_end: float, policy, on_step=None, set_time=None,
          dt_next: float | None = None, guard=None, on_reject=None) -> MarchReport:
    """Advance `ga` to t_end (dimensionless) with `policy` (FixedSteps or Adaptive), solving
    each step with `solver`; `set_time(t_{n+1})` before each attempt; `on_step(result, Step)`
    after every accepted step, which may return a new (integrator, solver) pair to go on with:
    the same model rebuilt at the same time and state, e.g. on another mesh. `dt_next`: the
    first step to try (default the policy's first; a restart's is its `Step.next_dt`).
    `guard()`: None, or why a converged attempt's state is not admissible (an inverted cell, a
    field out of range: `fibrotaxis.time.guards`); such an attempt is redone like a failed solve.
    `on_reject(why)` after every attempt redone, the last (failing) step's included."""
    report = MarchReport()
    h = policy.first() if dt_next is None else dt_next
    while ga.t < t_end * (1 - 1e-12):
        rejections = rejected_iterations = 0
        while True:
            h = min(h, t_end - ga.t)
            ga.set_dt(h)
            if set_time is not None:
                set_time(ga.t + h)
            result = attempt(ga, solver)
            report.newton_iterations += result.iterations
            if result.converged and guard is not None:
                rejected = guard()
                if rejected:
                    result.converged, result.reason = False, rejected
                    ga.restore()
            if result.converged:
                err = policy.error(ga.local_error()) if policy.adaptive else math.nan
                if not err > 1.0:              # accepted (nan: not tested)
                    break
                ga.restore()
                h_next, why = policy.rejected(h, err), f"error estimate {err:.3g} x tol"
            else:
                report.newton_failures += 1
                h_next, why = policy.failed(h), result.reason
            rejections += 1
            rejected_iterations += result.iterations
            report.rejected += 1
            if on_reject is not None:
                on_reject(why)
            if h_next < policy.dt_floor:
                report.status = (f"stopped at t = {ga.t:.6g}: the step would fall below "
                                 f"dt_min = {policy.dt_floor:.3g} ({why}; model time units); "
                                 "last good state kept")
                raise StepFailure(report.status)
            h = h_next
        ga.advance()
        report.steps += 1
        report.dts.append(h)
        h_next = policy.accepted(h, err, result.iterations)
        if on_step is not None:
            rebuilt = on_step(result, Step(h, err, rejections, h_next, rejected_iterations))
            if rebuilt is not None:   # the model was rebuilt (e.g. on a new mesh): go on with it
                ga, solver = rebuilt
        h = h_next
    return report


def policy_from_numerics(numerics: dict, time_unit: float, scales=None):
    """The scene's numerics.* time-stepping keys (seconds) → a policy in dimensionless time;
    `scales`: the natural scale of each differential field (Adaptive.scales)."""
    dt = numerics["dt"] / time_unit
    if numerics["time_stepping"] == "fixed":
        return FixedSteps(dt)
    scaled = lambda key: None if numerics[key] is None else numerics[key] / time_unit  # noqa: E731
    dt_max = numerics["dt_max"] if numerics["dt_max"] is not None else numerics["t_end"] / 10
    return Adaptive(dt0=dt, tol=numerics["time_tolerance"], dt_min=scaled("dt_min"),
                    dt_max=max(dt_max / time_unit, dt), scales=scales)
