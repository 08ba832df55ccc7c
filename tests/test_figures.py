"""The figures drawn from run folders (fibrotaxis.analysis.figures, fibrotaxis.analysis.rundata): on a synthetic
folder whose droplet is an exact circular cap on a bumped surface, the drawn polygon has the
cap's area, the contact lines are found where the cap meets the surface, the smoothing
recovers known velocities, and every figure and `fibrotaxis plot` write their pictures."""

import csv
import math

import numpy as np
import pytest
import tomli_w

from fibrotaxis.analysis import figures as F
from fibrotaxis.cli import main as cli
from fibrotaxis.analysis.rundata import RunData, moving_average, windowed_slope

H, L, EPS = 50.0, 1000.0, 20.0           # µm
R, THETA, XC = 160.0, math.radians(105), 300.0
V = 80.0                                 # µm/s, the synthetic droplet's speed


def _cap(n: int, x_centre: float) -> np.ndarray:
    """n points on the cap of radius R meeting y = H at angle THETA (liquid side)."""
    yc = H - R * math.cos(THETA)
    half = math.pi - THETA                 # polar half-angle of the wetted part, from below
    phi = np.linspace(-math.pi / 2 + half, 3 * math.pi / 2 - half, n)
    return np.column_stack([x_centre + R * np.cos(phi), yc + R * np.sin(phi)])


def _cap_area() -> float:
    return R**2 * (THETA - math.sin(THETA) * math.cos(THETA))


def _surface(t: float) -> np.ndarray:
    """Rows X, x, y, u_y: flat at H with two small ridges at the contact lines."""
    X = np.linspace(0, L, 801)
    half_base = R * math.sin(THETA)
    xc = XC + V * t
    uy = 2.0 * np.exp(-((X - xc + half_base) / 8) ** 2) + 1.0 * np.exp(-((X - xc - half_base) / 8) ** 2)
    return np.column_stack([X, X, H + uy, uy])


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("synthetic")
    scene = {"scene": {"name": "fig3", "physics": ["navier_stokes", "cahn_hilliard", "wetting",
                                                   "solid", "fibers", "mesh_motion"]},
             "wetting": {"theta_deg": 105.0}, "fibers": {"beta_deg": 60.0, "additional": []},
             "geometry": {"kind": "layer", "box": [L * 1e-6, 500e-6], "solid_thickness": H * 1e-6},
             "numerics": {"eps": EPS * 1e-6, "steady": False}}
    (out / "scene.toml").write_text(tomli_w.dumps(scene))
    t = np.linspace(0, 1, 101)
    with open(out / "timeseries.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "x_c_um", "v_um_per_s", "alpha_L_deg", "alpha_R_deg", "uy_L_um", "uy_R_um"])
        for ti in t:
            w.writerow([ti, XC + V * ti, V, 103 + 0.5 * np.sin(40 * ti), 106.0, 2.0, 1.0])
    with open(out / "interface.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "X_um", "x_um", "y_um", "uy_um"])
        for ti in (0.0, 0.5, 1.0):
            w.writerows([ti, *row] for row in _surface(ti))
    with open(out / "droplet.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "x_um", "y_um"])
        rng = np.random.default_rng(0)
        for ti in (0.0, 0.5, 1.0):
            points = rng.permutation(_cap(400, XC + V * ti))
            # the level set also crosses the first solid cells under the wetted base
            base = np.column_stack([np.linspace(XC - 100, XC + 100, 20) + V * ti, np.full(20, H - 3)])
            w.writerows([ti, *row] for row in np.vstack([points, base]))
    (out / "summary.json").write_text('{"status": "completed"}')
    return out


def test_the_drawn_droplet_is_the_cap(folder):
    run = RunData(folder)
    (_, outline), (_, surface) = run.point_sets("droplet")[0], run.point_sets("interface")[0]
    poly = F.outline_polygon(outline, surface)
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
    # 400 chords of a 160 µm circle: the polygon's area falls short by ~(2π/400)²/6 relative;
    # the surface bumps under the base add < 0.1 %
    assert area == pytest.approx(_cap_area(), rel=2e-3)
    xl, xr = F.contact_points(outline, surface)
    half_base = R * math.sin(THETA)
    spacing = 2 * R * math.pi / 400
    assert xl == pytest.approx(XC - half_base, abs=spacing) and xr == pytest.approx(XC + half_base, abs=spacing)


def test_point_sets_come_back_in_time_order(folder):
    run = RunData(folder)
    assert [t for t, _ in run.point_sets("interface")] == [0.0, 0.5, 1.0]
    assert run.point_sets("nothing") == [] and run.fibers() == [60.0] and run.completed


def test_smoothing_recovers_known_rates():
    t = np.sort(np.random.default_rng(1).uniform(0, 1, 200))
    assert np.allclose(windowed_slope(t, 3.0 + 7.0 * t, 0.1)[5:-5], 7.0, rtol=1e-10)
    assert np.allclose(moving_average(t, 2.0 * np.ones_like(t), 0.1), 2.0)
    y = np.where(t < 0.5, 0.0, np.nan)                 # NaNs (no contact line found) left out
    assert np.nanmax(moving_average(t, y, 0.2)) == 0.0


def test_every_figure_and_fibrotaxis_plot_draw(folder, tmp_path, capsys):
    run = RunData(folder)
    F.mechanism_figure(run, tmp_path / "m.png")
    F.durotaxis_figure(run, tmp_path / "d.png")
    F.ridges_figure([("a", run), ("b", run)], tmp_path / "r.png")
    F.velocity_diagram(np.array([45.0, 90, 135, 90]), np.array([0.0, 60, 120, 180]),
                       np.array([0.0, 50, -50, 0]), tmp_path / "v.png", failed=[(120.0, 90.0)])
    F.sweep_curve(np.array([1.0, 2, 3]), np.array([1.0, 2, 3]), tmp_path / "s.png", "x", "t", logx=True)
    for name in ("m", "d", "r", "v", "s"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000, name
    assert cli(["plot", str(folder)]) == 0
    assert "history.png, droplet.png" in capsys.readouterr().out
    assert cli(["plot", str(tmp_path)]) == 2           # not a run folder: a clear error
