"""Generalized-α for first-order systems (Jansen, Whiting & Hulbert, CMAME 190, 2000).

A semi-discrete system R(y, ẏ) = 0 is advanced from t_n to t_{n+1} by solving

    R(y_{n+α_f}, ẏ_{n+α_m}) = 0,
    y_{n+α_f} = y_n + α_f (y_{n+1} − y_n),    ẏ_{n+α_m} = ẏ_n + α_m (ẏ_{n+1} − ẏ_n),
    y_{n+1} = y_n + Δt ẏ_n + γ Δt (ẏ_{n+1} − ẏ_n)

for y_{n+1}, with ẏ_{n+1} eliminated through the last line. From the spectral radius at
infinity ρ∞ ∈ [0, 1]:

    α_m = (3 − ρ∞) / (2 (1 + ρ∞)),   α_f = 1 / (1 + ρ∞),   γ = 1/2 + α_m − α_f,

second order for every ρ∞; ρ∞ = 1 is the (energy-conserving) midpoint rule, and
α_m = α_f = γ = 1 is backward Euler.

Tracked quantities (`track`): a derived quantity q(y) (e.g. the ALE mass density J c) whose
rate enters a residual is advanced by the scheme's own update, q̇_{n+1} = (q_{n+1} − q_n −
Δt q̇_n)/(γΔt) + q̇_n with q_{n+1} = q(y_{n+1}), and its stage rate q̇_n + α_m (q̇_{n+1} − q̇_n)
used. Then a conservation law ∫ q̇ = 0 tested at the stage holds for ∫ q exactly from step to
step (the chain rule J ċ + J̇ c at the stage is not an exact discrete derivative of J c). q_n and
q̇_n live on a quadrature space, so the integrals are the quadrature's sums.

Local error estimate (for step-size control, fibrotaxis.time.stepping): the difference between the
solution y_{n+1} and the quadratic extrapolation ŷ_{n+1} of the three last states y_{n−2},
y_{n−1}, y_n (variable steps). Both are accurate to O(Δt³) locally, so y_{n+1} − ŷ_{n+1} is an
O(Δt³) estimate (Milne's device, up to a constant). Extrapolating the rates instead (Adams–
Bashforth) gives only O(Δt²): ẏ_n of generalized-α is a first-order approximation of y′(t_n)
(tests/test_stepping.py). With fewer states (the first two steps) the extrapolation
is by y_n + Δt ẏ_n, then linear (order 2): a non-equilibrium start's first steps stay small.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np
import ufl
from ufl.algorithms.apply_algebra_lowering import apply_algebra_lowering
from ufl.algorithms.apply_derivatives import apply_derivatives
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from fibrotaxis import compat
from fibrotaxis.solve import is_mixed

__all__ = ["GeneralizedAlpha", "jwh_parameters"]


#: the scheme's fem.Constants (a step's size and parameters)
_CONSTANTS = ("dt", "alpha_m", "alpha_f", "gamma")


def jwh_parameters(rho_inf: float) -> tuple[float, float, float]:
    """(α_m, α_f, γ) of the first-order generalized-α method for spectral radius ρ∞."""
    if not 0.0 <= rho_inf <= 1.0:
        raise ValueError(f"rho_inf = {rho_inf} must be in [0, 1]")
    alpha_m = (3.0 - rho_inf) / (2.0 * (1.0 + rho_inf))
    alpha_f = 1.0 / (1.0 + rho_inf)
    return alpha_m, alpha_f, 0.5 + alpha_m - alpha_f


class GeneralizedAlpha:
    """State (y_n, ẏ_n), the stage values as UFL expressions of the unknown y_{n+1}, and the
    post-solve update.

    Parameters
    ----------
    y
        the unknown y_{n+1} (a dolfinx Function, mixed or not); holds y_n between steps
    dt, rho_inf
        time step and spectral radius at infinity (both `fem.Constant`s inside: changing them
        never recompiles a form)
    algebraic
        for a mixed space, one flag per sub-space: True for fields taken at t_{n+1}
    """

    def __init__(self, y: fem.Function, dt: float, rho_inf: float = 0.5,
                 algebraic: Sequence[bool] | None = None, t0: float = 0.0):
        V = y.function_space
        mesh = V.mesh
        self.y = y
        self.y_n = fem.Function(V, name="y_n")
        self.ydot_n = fem.Function(V, name="ydot_n")
        self.y_n.x.array[:] = y.x.array
        scalar = PETSc.ScalarType
        self.dt = fem.Constant(mesh, scalar(dt))
        self.alpha_m = fem.Constant(mesh, scalar(1.0))
        self.alpha_f = fem.Constant(mesh, scalar(1.0))
        self.gamma = fem.Constant(mesh, scalar(1.0))
        self.set_rho_inf(rho_inf)
        n_sub = V.num_sub_spaces if is_mixed(V) else 0
        self.algebraic = tuple(algebraic) if algebraic is not None else (False,) * max(n_sub, 1)
        if n_sub and len(self.algebraic) != n_sub:
            raise ValueError(f"algebraic has {len(self.algebraic)} flags for {n_sub} sub-spaces")
        self.t = t0
        self.history = []        # (y_{n−1}, Δt_{n−1}), (y_{n−2}, Δt_{n−2}) for the estimate
        self._blocks = None
        self.tracked = []        # (q(y) UFL expression, q_n, q̇_n, scratch) Functions

    # --- parameters ----------------------------------------------------------------------------
    def set_rho_inf(self, rho_inf: float) -> None:
        self.rho_inf = rho_inf
        am, af, g = jwh_parameters(rho_inf)
        self.alpha_m.value, self.alpha_f.value, self.gamma.value = am, af, g

    def set_backward_euler(self) -> None:
        self.rho_inf = None
        self.alpha_m.value = self.alpha_f.value = self.gamma.value = 1.0

    def set_dt(self, dt: float) -> None:
        self.dt.value = dt

    # --- stage values --------------------------------------------------------------------------
    def ydot(self):
        """ẏ_{n+1} as a UFL expression of the unknown y_{n+1}."""
        return (self.y - self.y_n - self.dt * self.ydot_n) / (self.gamma * self.dt) + self.ydot_n

    def stage(self):
        """(y_{n+α_f}, ẏ_{n+α_m}), split into sub-space components for a mixed space."""
        if not is_mixed(self.y.function_space):
            y_af = self.y if self.algebraic[0] else self.y_n + self.alpha_f * (self.y - self.y_n)
            return y_af, self.ydot_n + self.alpha_m * (self.ydot() - self.ydot_n)
        ys, yds = [], []
        for yi, yni, ydni, alg in zip(ufl.split(self.y), ufl.split(self.y_n),
                                      ufl.split(self.ydot_n), self.algebraic):
            ydot_i = (yi - yni - self.dt * ydni) / (self.gamma * self.dt) + ydni
            ys.append(yi if alg else yni + self.alpha_f * (yi - yni))
            yds.append(ydni + self.alpha_m * (ydot_i - ydni))
        return tuple(ys), tuple(yds)

    @property
    def rate_factor(self):
        """∂ẏ_{n+α_m}/∂y over ∂y_{n+α_f}/∂y, α_m/(α_f γ Δt) (UFL, following Δt): how much more
        a differential field's rate weighs in the Jacobian than its stage value."""
        return self.alpha_m / (self.alpha_f * self.gamma * self.dt)

    def end_values(self):
        """y_{n+1} (the unknown), split into sub-space components for a mixed space."""
        return ufl.split(self.y) if is_mixed(self.y.function_space) else self.y

    def track(self, q, space):
        """Stage rate q̇_{n+α_m} (UFL) of the quantity q (a UFL expression of `end_values()`),
        advanced consistently with the scheme (module doc); `space` holds q_n, q̇_n (a
        quadrature space). Call `reset_tracked()` once the initial state is set."""
        q_n, qdot_n, scratch = (fem.Function(space) for _ in range(3))
        self.tracked.append((q, q_n, qdot_n, scratch))
        qdot = (q - q_n - self.dt * qdot_n) / (self.gamma * self.dt) + qdot_n
        return qdot_n + self.alpha_m * (qdot - qdot_n)

    def reset_tracked(self, rates: bool = False) -> None:
        """q_n ← q(y) (call with y holding y_n), and q̇_n ← 0 (a state at rest), or with `rates`
        q̇_n ← q′(y) ẏ_n, the chain rule (a state carried over from another mesh)."""
        for q, q_n, qdot_n, _ in self.tracked:
            compat.interpolate_quadrature(q_n, q)
            if rates:
                # lowered first: UFL differentiates det, inv, ... only as their components
                rate = apply_derivatives(ufl.derivative(apply_algebra_lowering(q), self.y,
                                                        self.ydot_n))
                compat.interpolate_quadrature(qdot_n, rate)
            else:
                qdot_n.x.array[:] = 0.0

    # --- state --------------------------------------------------------------------------------
    def state(self) -> dict:
        """Everything the next step depends on, copied: the time, the step size and the
        scheme's parameters, y_n, ẏ_n, the error estimate's history and the tracked q_n, q̇_n
        (local arrays, ghosts included)."""
        return {"t": self.t, "rho_inf": self.rho_inf,
                "constants": {name: float(getattr(self, name).value) for name in _CONSTANTS},
                "y_n": self.y_n.x.array.copy(), "ydot_n": self.ydot_n.x.array.copy(),
                "history": [(y.copy(), h) for y, h in self.history],
                "tracked": [(q_n.x.array.copy(), qdot_n.x.array.copy())
                            for _, q_n, qdot_n, _ in self.tracked]}

    def set_state(self, state: dict, fields: bool = True) -> None:
        """Take `state` (from `state()`): the scalars, and with `fields` the arrays (on the same
        mesh and layout); then y ← y_n."""
        self.t, self.rho_inf = state["t"], state["rho_inf"]
        for name, value in state["constants"].items():
            getattr(self, name).value = value
        if fields:
            self.y_n.x.array[:], self.ydot_n.x.array[:] = state["y_n"], state["ydot_n"]
            self.history = [(y.copy(), h) for y, h in state["history"]]
            for (_, q_n, qdot_n, _), (q, qdot) in zip(self.tracked, state["tracked"], strict=True):
                q_n.x.array[:], qdot_n.x.array[:] = q, qdot
        self.restore()

    def residual(self, R: Callable):
        """The discrete residual: `R(y, ydot)` evaluated at the stage values."""
        return R(*self.stage())

    # --- stepping ------------------------------------------------------------------------------
    def advance(self) -> None:
        """Accept y_{n+1}: ẏ_{n+1} from the update formula, then shift n+1 → n (vector ops)."""
        dt, g = float(self.dt.value), float(self.gamma.value)
        y, yn, ydn = self.y.x.array, self.y_n.x.array, self.ydot_n.x.array
        self.history = [(yn.copy(), dt)] + self.history[:1]
        for q, q_n, qdot_n, q_next in self.tracked:
            compat.interpolate_quadrature(q_next, q)
            a, b = qdot_n.x.array, q_n.x.array
            a[:] = (q_next.x.array - b - dt * a) / (g * dt) + a
            b[:] = q_next.x.array
        ydn[:] = (y - yn - dt * ydn) / (g * dt) + ydn
        yn[:] = y
        self.t += dt

    def restore(self) -> None:
        """Back to the state at t_n (before a solve, or after a failed one): y_{n+1} ← y_n."""
        self.y.x.array[:] = self.y_n.x.array

    def commit(self) -> None:
        """Accept y as the state without a time step (a steady solve): y_n ← y, rates and t
        unchanged."""
        self.y_n.x.array[:] = self.y.x.array

    # --- error estimate ------------------------------------------------------------------------
    def local_error(self) -> tuple[list[tuple[float, float]], int]:
        """After an attempt: per differential sub-space (the whole space if not mixed), the
        max-norms (‖y_{n+1} − ŷ_{n+1}‖∞, ‖y_n‖∞) over all ranks, and the estimate's order."""
        h = float(self.dt.value)
        y, yn = self.y.x.array, self.y_n.x.array
        if not self.history:
            predicted, order = yn + h * self.ydot_n.x.array, 2
        elif len(self.history) == 1:
            (y1, h1), = self.history
            predicted, order = yn + h / h1 * (yn - y1), 2
        else:
            (y1, h1), (y2, h2) = self.history    # Lagrange weights at t_n + h
            w2 = h * (h + h1) / (h2 * (h1 + h2))
            w1 = -h * (h + h1 + h2) / (h1 * h2)
            w0 = (h + h1 + h2) * (h + h1) / ((h1 + h2) * h1)
            predicted, order = w0 * yn + w1 * y1 + w2 * y2, 3
        if self.rho_inf is None:
            order = 2                                       # backward Euler is first order
        comm = self.y.function_space.mesh.comm
        local = [(np.abs(y[b] - predicted[b]).max(initial=0.0), np.abs(yn[b]).max(initial=0.0))
                 for b in self._differential_blocks()]
        return [tuple(comm.allreduce(v, op=MPI.MAX) for v in pair) for pair in local], order

    def _differential_blocks(self) -> list[np.ndarray]:
        """Owned dof indices of each differential sub-space (algebraic ones have no error of
        their own: they follow the differential ones)."""
        if self._blocks is None:
            V = self.y.function_space
            owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
            if not is_mixed(V):
                self._blocks = [np.arange(owned)]
            else:
                subs = [V.sub(i).collapse()[1] for i in range(V.num_sub_spaces)]
                self._blocks = [np.asarray(d)[np.asarray(d) < owned]
                                for d, alg in zip(subs, self.algebraic) if not alg]
        return self._blocks
