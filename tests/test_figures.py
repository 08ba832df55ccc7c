"""The figures drawn from run folders (fibrotaxis.analysis: rundata, figure_data, figures,
pictures): on a synthetic folder whose droplet is an exact circular cap on a bumped surface,
the drawn polygon has the cap's area, the contact lines are found where the cap meets the
surface, the smoothing recovers known velocities, and every figure and `fibrotaxis plot` write
their pictures; a stopped run's folder draws what it holds and says what it could not, without
an exception or a warning."""

import csv
import math

import numpy as np
import pytest
import tomli_w

from fibrotaxis.analysis import figure_data as D, figures as F
from fibrotaxis.analysis.pictures import plot_run
from fibrotaxis.analysis.rundata import RunData, moving_average, windowed_slope
from fibrotaxis.cli import main as cli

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
    poly = D.outline_polygon(outline, surface)
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
    # 400 chords of a 160 µm circle: the polygon's area falls short by ~(2π/400)²/6 relative;
    # the surface bumps under the base add < 0.1 %
    assert area == pytest.approx(_cap_area(), rel=2e-3)
    xl, xr = D.contact_points(outline, surface)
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



def _write_sets(path, header: str, sets) -> None:
    """(t, points) pairs as a point-set CSV (header only when there are none)."""
    rows = [np.column_stack([np.full(len(p), t), p]) for t, p in sets]
    np.savetxt(path, np.vstack(rows) if rows else np.empty((0, header.count(",") + 1)),
               delimiter=",", header=header, comments="", fmt="%.8g")


def _stopped_copy(folder, out, rows: int, profiles: int, droplet: str, status: str | None):
    """`folder` cut down to a stopped run's: its first `rows` steps and `profiles` field
    outputs, the droplet's outline "whole" or "gone" (only the points under the wetted base
    left), and the summary of `status` (None: killed, no
    summary, the last row cut short)."""
    out.mkdir()
    (out / "scene.toml").write_text((folder / "scene.toml").read_text())
    lines = (folder / "timeseries.csv").read_text().splitlines()
    cut = [] if status is not None else [lines[rows + 1][:9]]
    (out / "timeseries.csv").write_text("\n".join(lines[:rows + 1] + cut) + "\n")
    run = RunData(folder)
    _write_sets(out / "interface.csv", "t_s,X_um,x_um,y_um,uy_um", run.point_sets("interface")[:profiles])
    keep = {"whole": lambda p: p[:, 1] > 0, "gone": lambda p: p[:, 1] < H}[droplet]
    _write_sets(out / "droplet.csv", "t_s,x_um,y_um",
                [(t, p[keep(p)]) for t, p in run.point_sets("droplet")[:profiles]])
    if status is not None:
        (out / "summary.json").write_text(f'{{"status": "{status}"}}')
    return out


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("rows, profiles, droplet, status, drawn, notes", [
    (0, 0, "whole", "stopped: Newton failed at the first step", [], []),
    (1, 1, "whole", "stopped: Newton failed", ["history.png", "droplet.png"],
     ["the velocity", "$v_d$"]),
    (40, 2, "whole", "stopped: the solid collapsed", ["history.png", "droplet.png"], []),
    (40, 2, "gone", "completed", ["history.png", "droplet.png"],
     ["the droplet", "(A) left ridge, u ×10", "(A) right ridge, u ×10",
      "the droplet", "(B) left ridge, u ×10", "(B) right ridge, u ×10"]),
    (40, 0, "whole", None, ["history.png"], []),
])
def test_a_stopped_run_draws_what_it_holds(folder, tmp_path, monkeypatch, rows, profiles,
                                           droplet, status, drawn, notes):
    said = []
    monkeypatch.setattr(F, "not_drawn", lambda ax, what, reason, **_: said.append((what, reason)))
    out = _stopped_copy(folder, tmp_path / "run", rows, profiles, droplet, status)
    assert [p.name for p in plot_run(out)] == drawn
    assert [what for what, _ in said] == notes and all(reason for _, reason in said)
    assert RunData(out).steps == rows


@pytest.mark.filterwarnings("error")
def test_the_figures_of_a_run_without_profiles_say_so(folder, tmp_path, monkeypatch):
    said = []
    monkeypatch.setattr(F, "not_drawn", lambda ax, what, reason, **_: said.append(what))
    run = RunData(_stopped_copy(folder, tmp_path / "run", 10, 0, "whole", "stopped: wall limit"))
    F.mechanism_figure(run, tmp_path / "m.png")
    F.durotaxis_figure(run, tmp_path / "d.png")
    F.ridges_figure([("a", run)], tmp_path / "r.png")
    assert said == ["(A) the layer and the droplet", "(B) the layer and the droplet", "$u_y$",
                    "(A) the layer and the droplet", "$u_y$", "a: the ridges", "a: the ridges"]


def test_a_refused_run_has_nothing_to_draw(folder, tmp_path, capsys):
    out = tmp_path / "refused"
    out.mkdir()
    (out / "scene.toml").write_text((folder / "scene.toml").read_text())
    assert plot_run(out) == [] and RunData(out).series() == {}
    assert cli(["plot", str(out)]) == 0
    assert "nothing to draw" in capsys.readouterr().out


@pytest.mark.filterwarnings("error")
def test_a_channel_run_draws_its_history(tmp_path):
    (tmp_path / "scene.toml").write_text(tomli_w.dumps(
        {"scene": {"name": "fsi2", "physics": ["navier_stokes", "solid"]},
         "geometry": {"kind": "turek_hron", "box": [2.5, 0.41]}, "numerics": {"steady": False}}))
    header = "t_s,ux_A_m,uy_A_m,drag_N_per_m,lift_N_per_m\n"
    (tmp_path / "timeseries.csv").write_text(header)
    assert plot_run(tmp_path) == []                      # stopped before its first step
    t = np.linspace(0, 1, 50)
    D.write_csv(tmp_path / "timeseries.csv", {"t_s": t, "ux_A_m": 0 * t, "uy_A_m": np.sin(t),
                                              "drag_N_per_m": 1 + t, "lift_N_per_m": t})
    assert [p.name for p in plot_run(tmp_path)] == ["history.png"]
