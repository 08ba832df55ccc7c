"""Time marching (fibrotaxis.time.stepping) on the damped oscillator of fibrotaxis.verification: the
local error estimate, the adaptive controller against the exact solution, and rejection/restore
(a forced Newton failure is retried from t_n and changes the answer only within the tolerance)."""

import math

import numpy as np
import pytest

from fibrotaxis import verification as V
from fibrotaxis.time.stepping import Adaptive, FixedSteps, StepFailure, attempt, march, step

T = 10.0


def _run(policy, solver=None, on_step=None):
    osc = V.Oscillator(0.01, 0.5)
    if solver is not None:
        osc.solver = solver(osc.solver)
    report = march(osc.ga, osc.solver, T, policy, on_step)
    return osc, report, abs(osc.value(0) - osc.exact_x(T))


class FailingOnce:
    """The oscillator's Newton solver, failing (as a diverged solve would) on call `at`."""

    def __init__(self, solver, at=5):
        self.solver, self.at, self.calls = solver, at, 0

    def solve(self):
        self.calls += 1
        result = self.solver.solve()
        if self.calls == self.at:
            result.converged, result.reason = False, "forced failure"
        return result


def test_local_error_estimate_is_third_order():
    """y_{n+1} − ŷ_{n+1} (AB2 predictor) at t = 1 for Δt and Δt/2: ratio 2³."""
    estimates = []
    for dt in (0.02, 0.01):
        osc = V.Oscillator(dt, 0.5)
        for _ in range(round(1.0 / dt)):
            step(osc.ga, osc.solver)
        attempt(osc.ga, osc.solver)
        blocks, order = osc.ga.local_error()
        assert order == 3
        estimates.append(blocks[0][0])                      # the x field's estimate
    assert math.log2(estimates[0] / estimates[1]) == pytest.approx(3.0, abs=0.15)


def test_adaptive_error_follows_the_tolerance():
    """Global error at T = 10 against tol (measured: 1.9, 4.4, 9.5 × tol with 89, 182, 388
    steps): a controller on the local error per step (order-3 estimate) of a second-order
    method gives steps ∝ tol^(-1/3) and a global error ∝ tol^(2/3)."""
    tols, steps, errors = (1e-2, 1e-3, 1e-4), [], []
    for tol in tols:
        _, report, err = _run(Adaptive(dt0=1e-3, tol=tol))
        assert report.status == "completed"
        steps.append(report.steps)
        errors.append(err)
    slope = lambda v: math.log10(v[2] / v[0]) / math.log10(tols[2] / tols[0])  # noqa: E731
    assert slope(errors) == pytest.approx(2 / 3, abs=0.1)
    assert slope(steps) == pytest.approx(-1 / 3, abs=0.07)
    assert all(e < 15 * tol for e, tol in zip(errors, tols))


def test_the_step_grows_from_a_small_start():
    """From Δt₀ = 1e-4 the controller grows the step (at most 2× per step) to the scale the
    tolerance allows (~0.1 here), and the step sequence shows it."""
    _, report, _ = _run(Adaptive(dt0=1e-4, tol=1e-3))
    dts = np.array(report.dts)
    assert dts.max() > 300 * dts[0]
    assert np.all(dts[1:] <= 2.0 * dts[:-1] * (1 + 1e-12))


@pytest.mark.parametrize("policy", [lambda: Adaptive(dt0=1e-3, tol=1e-3),
                                    lambda: FixedSteps(0.02, start_fraction=1.0)],
                         ids=["adaptive", "fixed"])
def test_a_forced_newton_failure_is_retried_from_the_restored_state(policy):
    """The failed attempt is redone from t_n with half the step: one rejection (its Newton
    iterations counted with the step it preceded), and the final state equals the never-failed run's to within the time discretisation error (which both
    runs make: < 1e-2 here)."""
    smooth, _, err = _run(policy())
    steps = []
    retried, report, err_retried = _run(policy(), FailingOnce,
                                        lambda result, step: steps.append((result, step)))
    assert report.newton_failures == 1 and report.rejected >= 1
    # the steps' count of the redone attempts' iterations closes the march's total
    redone = sum(step.rejected_iterations for _, step in steps)
    assert redone > 0
    assert redone + sum(result.iterations for result, _ in steps) == report.newton_iterations
    assert report.status == "completed"
    difference = abs(retried.value(0) - smooth.value(0))
    assert 0.0 < difference < max(err, err_retried) * 2


def test_a_solver_that_always_fails_stops_cleanly_keeping_the_last_good_state():
    class Broken(FailingOnce):
        def solve(self):
            self.calls += 1
            result = self.solver.solve()
            if self.calls > 3:
                result.converged, result.reason = False, "broken"
            return result

    osc = V.Oscillator(0.01, 0.5)
    osc.solver = Broken(osc.solver)
    with pytest.raises(StepFailure, match="stopped at t = .*last good state kept"):
        march(osc.ga, osc.solver, T, Adaptive(dt0=1e-3, tol=1e-3, dt_min=1e-6))
    assert osc.ga.t > 0 and np.isfinite(osc.value(0))
    assert np.array_equal(osc.ga.y.x.array, osc.ga.y_n.x.array)   # restored, not half-updated


@pytest.mark.parametrize("kwargs", [dict(tol=0.0), dict(tol=1.5), dict(dt_min=1.0),
                                    dict(dt_max=1e-4)])
def test_bad_controller_settings_are_refused(kwargs):
    with pytest.raises(ValueError):
        Adaptive(**dict(dict(dt0=1e-3), **kwargs))


@pytest.mark.parametrize("its, factor", [(4, 2.0), (7, 2.0), (8, 1.0), (12, 8 / 12), (16, 0.5),
                                         (80, 0.2)])
def test_a_slow_newton_solve_caps_the_next_step(its, factor):
    """An error far below the tolerance would double the step; a solve of `slow_newton` (8)
    iterations holds it, a slower one shrinks it by 8/its (not below the shrink bound 1/5)."""
    policy = Adaptive(dt0=1e-3, tol=1e-2)
    policy.order = 3
    assert policy.accepted(1e-3, 1e-6, its) == pytest.approx(1e-3 * factor, rel=1e-12)


def _attempts(order: float, learn: bool) -> list[int]:
    """Attempts per step when the error estimate (in units of the tolerance) is C Δt^order,
    C = 4 tripled every fifth step (an event the step must shrink for); `learn` False forgets
    the observed order before each retry (the rule that assumed q = 3 throughout)."""
    policy = Adaptive(dt0=1e-3, tol=1e-2)
    policy.order = 3
    h, attempts = 1.0, []
    for k in range(30):
        C, n = 4.0 * 3 ** (k // 5), 1
        while (err := C * h**order) > 1:
            if not learn:
                policy.observed = None
            h, n = policy.rejected(h, err), n + 1
        attempts.append(n)
        h = policy.accepted(h, err, 3)
    return attempts


def test_a_retry_uses_the_order_the_error_showed():
    """With an error of order 1.3 (the coupled runs' estimate of c where the tolerance limits
    the step), a redo sized for q = 3 is rejected again: 3 attempts at every event. Sized for
    the order the first event's two rejections showed, every later event takes 2. With an
    error of order 3 the rule changes nothing."""
    assert _attempts(1.3, learn=False)[5::5] == [3] * 5
    assert _attempts(1.3, learn=True)[5::5] == [2] * 5
    assert _attempts(3.0, learn=True) == _attempts(3.0, learn=False)
    assert sum(_attempts(3.0, learn=True)[5::5]) == 10
