"""A run that ends when its answer is known: the droplet's velocity over the last few windows of
time agrees within a tolerance (steady motion), or stays below a floor (at rest).

The velocity of a window is the centroid's travel across it over its length, the centroid x_c
interpolated linearly between the accepted steps (as `record.mean_velocity`), so that the
verdict does not depend on where the steps fall. Its error bar is half the spread of the
windows' velocities: the motion's own unsteadiness over the time judged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SteadyMotion"]

#: accepted steps that must end in each window for it to be judged
MIN_STEPS = 2


@dataclass(frozen=True)
class SteadyMotion:
    """The rule of `droplet.steady_*` (SI units): `windows` successive windows of `window` s,
    all after `after` s, whose velocities differ from their mean by at most `rtol` of it, or
    are all below `rest` m/s."""

    window: float
    windows: int = 3
    rtol: float = 0.05
    rest: float = 1e-6
    after: float = 0.0

    @classmethod
    def from_scene(cls, scene) -> SteadyMotion | None:
        """The scene's rule, or None (`droplet.steady_window` unset: run to t_end)."""
        d = scene["droplet"] if "droplet" in scene else {}
        if d.get("steady_window") is None:
            return None
        return cls(d["steady_window"], d["steady_windows"], d["steady_rtol"], d["steady_rest"],
                   d["steady_after"])

    def assess(self, t_s, x_um) -> dict:
        """The verdict on the series (t [s], x_c [µm]) as it stands: `state` "steady", "at
        rest", "unsteady", "too short" (fewer than `windows` whole windows after `after`) or
        "too few steps" (a window holds fewer than MIN_STEPS step ends: the steps are longer
        than the windows), and for the judged the velocity (the windows' mean) with its error
        bar [µm/s]."""
        t, x = np.asarray(t_s, float), np.asarray(x_um, float)
        out = {"state": "too short", "window_s": self.window, "t_s": float(t[-1]) if len(t) else 0.0}
        start = t[-1] - self.windows * self.window if len(t) else -np.inf
        if len(t) < 2 or start < max(self.after, t[0]) - 1e-12 * self.window:
            return out
        edges = start + self.window * np.arange(self.windows + 1)
        # a window within one step would see that step's straight line: uniform by construction
        steps_in = np.diff(np.searchsorted(t, edges, side="right"))
        if steps_in.min() < MIN_STEPS:
            return dict(out, state="too few steps")
        v = np.diff(np.interp(edges, t, x)) / self.window
        mean, spread = float(v.mean()), float(v.max() - v.min()) / 2
        if np.all(np.abs(v) < self.rest * 1e6):
            state = "at rest"
        else:
            state = "steady" if np.max(np.abs(v - mean)) <= self.rtol * abs(mean) else "unsteady"
        return dict(out, state=state, velocity_um_per_s=mean, error_um_per_s=spread,
                    windows_um_per_s=[float(w) for w in v])

    @staticmethod
    def done(verdict: dict) -> bool:
        return verdict["state"] in ("steady", "at rest")

    def reason(self, verdict: dict) -> str:
        """Why the run ended, for summary.json's `ended`."""
        what = ("the droplet is at rest" if verdict["state"] == "at rest" else
                "the droplet's velocity is steady")
        windows = ", ".join(f"{w:.4g}" for w in verdict["windows_um_per_s"])
        return (f"{what} at t = {verdict['t_s']:.6g} s: {self.windows} windows of "
                f"{self.window:g} s moved at {windows} um/s, v = "
                f"{verdict['velocity_um_per_s']:.4g} +- {verdict['error_um_per_s']:.2g} um/s "
                f"(droplet.steady_rtol = {self.rtol:g}, steady_rest = {self.rest:g} m/s)")
