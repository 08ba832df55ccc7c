"""What the figure scripts (`scripts/fig*.py`) share: their command line, the `--quick` setting,
the plan of runs behind a figure (run through Snakemake, finished runs reused), and the
side-by-side print of our numbers against the paper's (`PAPER`)."""

from __future__ import annotations

import argparse
import json
from decimal import Decimal
import math
import shlex
import sys
from pathlib import Path

from fibrotaxis.flags import Parser, positive, positive_int
from fibrotaxis.run.output import say
from fibrotaxis.scene import RESOLUTIONS, SceneError
from fibrotaxis.studies.sweep import Plan, SweepBusy, gather, snakemake

__all__ = ["PAPER", "QUICK", "parser", "output_folder", "plan", "execute", "execute_one",
           "compare", "ratio_percent", "printed_agrees", "printed_tolerance"]

#: what the paper reports in its text and captions (Bhopalam, Bueno & Gomez), per figure
PAPER = {
    "fig2_3d": {"numbers": {"Oh": "14.67", "eta_hat": "7.6e4", "Cn": "0.125", "Pe": "906.52",
                            "zeta": "0.058", "Upsilon": "3.77e4"},
                "direction": "+x", "ridges": "larger deformation on the left triple line",
                "symmetry": "symmetric about the x-y mid-plane"},
    "fig3": {"direction": "+x", "alpha_variation_percent": 1.0,
             "time_to_right_end_s": 6.0,
             "ridges": "left triple point displaced much more than the right"},
    "fig4_durotaxis": {"direction": "+x", "velocity": "decreases with time",
                       "ridges": "both triple points' displacements shrink"},
    "fig5": {"direction": "+x", "ridges": "right triple point displaced more than the left"},
    "fig6a": {"max_near": "theta ~ beta and theta ~ beta + 90", "zero_at_beta": (0, 90, 180),
              "zero_at_theta": 90, "antisymmetry": "v(theta, 180 - beta) = -v(theta, beta)"},
    "fig6b": {"v_at_k1_0_um_per_s": 0.0, "rise_1_to_6_kPa_percent": 200.0,
              "plateau_um_per_s": 280.0},
    "fig6c": {"drop_0.102_to_0.068_percent": -46.0, "stationary_at_zeta": 0.0026,
              "ridge_ratio_percent": {0.068: 1300.0, 0.0026: 40.0}},
    # the validations (Appendix): Table 1, Ca -> (Ca_cl, Ca_tip), each within 2.3 % of Ca
    "capillary_tube": {"table1": {3e-3: (3.01e-3, 3.07e-3), 6e-3: (6.02e-3, 6.04e-3),
                                  1.2e-2: (1.19e-2, 1.21e-2)}, "within_percent": 2.0},
    "static_wetting": {"ridges": "u_y against x - x_c agrees with the experiment"},
}

#: `--quick`: the cheapest setting at which every figure's pipeline runs end to end (CI smoke
#: runs; nothing drawn at it is resolved: the contact lines pin on this mesh)
QUICK = {"set": ["numerics.eps=40e-6", "numerics.resolution=coarse",
                 "numerics.follow_interface=false", "numerics.time_stepping=fixed",
                 "numerics.dt=5e-3", "outputs.every=1", "outputs.pictures=false"],
         "t_end": 0.02}


def parser(figure: str, doc: str, follow: bool = True) -> argparse.ArgumentParser:
    """The figure scripts' common options. `follow`: the default mesh's fine band follows the
    droplet (scenes on a symmetric mesh cannot)."""
    p = Parser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--resolution", default="fine", choices=list(RESOLUTIONS),
                   help="mesh preset (default fine: h = eps/4.5, where Fig. 3's velocity "
                        "converges at the paper's eps; Fig. 6's does not: "
                        "docs/studies/contact-lines.md)")
    p.add_argument("--eps", type=positive("m"), help="interface width [m] (default: the paper's)")
    p.add_argument("--t-end", type=positive("s"), help="end time [s] (default: the paper's)")
    p.add_argument("--out", type=Path, help=f"output folder (default results/{figure})")
    p.add_argument("--quick", action="store_true",
                   help="a tiny unresolved setting that runs the pipeline in seconds (CI)")
    p.add_argument("--jobs", type=positive_int("cores"), default=1,
                   help="cores for the runs (Snakemake --cores)")
    p.add_argument("--ranks", type=positive_int("MPI ranks"), default=1, help="MPI ranks per run")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="any further scene override (repeatable)")
    p.add_argument("--with", dest="add", action="append", default=[], metavar="BLOCK",
                   help="add a physics block to the scene, e.g. surface_stress (repeatable; "
                        "the default --out gets +BLOCK)")
    p.add_argument("--without", dest="remove", action="append", default=[], metavar="BLOCK",
                   help="leave a physics block out (repeatable; the default --out gets -BLOCK)")
    p.add_argument("--grid", dest="grid", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="sweep these values of KEY instead of the scene's grid (repeatable: "
                        "their product), e.g. --grid fibers.k1=1e3,6e3")
    p.set_defaults(follow=follow, figure=figure)
    return p


def output_folder(args) -> Path:
    """--out, or results/<figure> marked with the blocks added and left out: another model's
    runs never land in (and never replace) the paper's model's."""
    if args.out is None:
        marks = "".join(f"+{b}" for b in args.add) + "".join(f"-{b}" for b in args.remove)
        args.out = Path("results") / f"{args.figure}{marks}"
    return args.out


def plan(args, scene: str, grid: dict | None = None, quick_grid: dict | None = None) -> Plan:
    """The runs behind a figure: `scene` at each point of `grid` (None: the scene's own sweep,
    or one run), with the command line's settings; `quick_grid` replaces the grid at --quick.
    A plan that cannot run stops here, before any run, as `fibrotaxis run` does: one line,
    exit status 2."""
    try:
        return _plan(args, scene, grid, quick_grid)
    except SceneError as err:
        print(f"{Path(sys.argv[0]).name}: error: {err}", file=sys.stderr)
        sys.exit(2)


def _plan(args, scene: str, grid: dict | None, quick_grid: dict | None) -> Plan:
    if args.grid:
        grid = _grid(args.grid)
    if args.quick:
        sets, t_end = list(QUICK["set"]), QUICK["t_end"]
        grid = quick_grid if quick_grid is not None and not args.grid else grid
    else:
        sets = [f"numerics.resolution={args.resolution}"]
        if args.follow:
            sets.append("numerics.follow_interface=true")
        t_end = None
    if args.eps is not None:
        sets.append(f"numerics.eps={args.eps!r}")
    if args.t_end is not None:
        t_end = args.t_end
    return Plan(scene=scene, out=output_folder(args), set=sets + list(args.overrides),
                add=args.add, remove=args.remove, grid=grid, t_end=t_end, ranks=args.ranks)


def _grid(items: list[str]) -> dict:
    """--grid KEY=V1,V2 options as a sweep grid (values read as TOML, bare words as strings)."""
    from fibrotaxis.scene import parse_override
    grid = {}
    for item in items:
        key, _, values = item.partition("=")
        if not key or not values or "" in values.split(","):
            raise SceneError(f"--grid {item!r}: expected KEY=V1,V2,... (e.g. --grid fibers.k1=1e3,6e3)")
        grid[key] = [parse_override(f"{key}={v}")[1] for v in values.split(",")]
    return grid


def execute(p: Plan, jobs: int) -> list[dict]:
    """Run what is missing of the plan (Snakemake; finished runs are reused; a point that fails
    does not stop the others), then gather: one row per point. A run that stops early is a
    result (its row says why); a point that crashed is reported, with its log."""
    say(f"{len(p.points)} run(s) of {p.scene} in {p.out}/runs (finished ones are reused; "
        f"each logs to {p.out}/logs/<point>.log)")
    try:
        status = snakemake(p, jobs)
    except SweepBusy as err:
        raise SystemExit(str(err)) from None
    rows = gather(p)
    if status != 0:
        crashed = [r["point"] for r in rows if r["status"] in ("running or killed", "not run")]
        say(f"warning: Snakemake exit status {status} (its message is above)"
            + (f"; without a summary: {', '.join(crashed)} (logs in {p.out}/logs)" if crashed else
               "; every point has its summary: what is drawn is complete"))
    for row in rows:
        if row["status"] != "completed":
            say(f"  {row['point']}: {row['status']}")
    return rows


def execute_one(p: Plan, jobs: int):
    """`execute` of a plan of one point: its run (a RunData with its summary), or SystemExit
    naming the run's log when it left none (a crash or a kill: rerunning resumes it)."""
    execute(p, jobs)
    (name,) = p.points
    run = p.runs().get(name)
    if run is None or run.summary is None:
        raise SystemExit(f"{p.scene}: the run left no summary (its log: {p.out}/logs/{name}.log); "
                         f"the same command again resumes it from its last checkpoint")
    return run


def printed_tolerance(text: str) -> float:
    """One unit of the last digit the paper prints in `text`, or 1e-3 relative, whichever is
    larger (the captions round loosely: Oh recomputes to 14.663 where they print 14.67)."""
    unit = float(Decimal(1).scaleb(Decimal(text).as_tuple().exponent))
    return max(unit, 1e-3 * abs(float(text)))


def printed_agrees(value: float, printed: str) -> bool:
    """Whether `value` is a number the paper prints as `printed` (`printed_tolerance`)."""
    return abs(value - float(printed)) <= printed_tolerance(printed)


def ratio_percent(a: float, b: float) -> float:
    """How much a exceeds b, in percent (the paper's "% more")."""
    return (a / b - 1.0) * 100.0 if b else math.nan


def compare(title: str, lines: list[tuple], out: Path | None = None, run=None,
            setting: dict | None = None, command: str | None = None) -> list[dict]:
    """Print (quantity, ours, paper[, agrees[, error]]) rows as one aligned table; `agrees` is
    True, False or None (nothing to judge), `error` our value's error bar as text ("": none
    known). With `out`, also `out/claims.json`: the title, the setting the numbers come from
    (`run`: a RunData of the figure, or `setting`: some of eps_um, resolution, t_end_s, dofs),
    the command that remakes them (default: this process's command line) and the rows, which
    scripts/paper_claims.py gathers into one table (docs/claims/ keeps docs/results.md's)."""
    rows = [_claim(*line) for line in lines]
    width = max(len(r["quantity"]) for r in rows)
    verdict = {True: "agrees", False: "DIFFERS", None: ""}
    say(f"\n{title}")
    say(f"  {'':<{width}}  {'ours':>14}  {'':7}  paper")
    for r in rows:
        ours = f"{r['ours']} ± {r['error']}" if r["error"] else r["ours"]
        say(f"  {r['quantity']:<{width}}  {ours:>14}  {verdict[r['agrees']]:7}  {r['paper']}")
    unresolved = run.scene["scene"].get("unresolved") if run is not None else None
    if unresolved:
        say(f"  note: {unresolved}")
    if out is not None:
        setting = dict(setting or {})
        if run is not None:
            num = run.scene["numerics"]
            setting = {"eps_um": num["eps"] * 1e6, "resolution": num["resolution"],
                       "follow_interface": num.get("follow_interface", False),
                       "t_end_s": run.summary["t_end_s"], "dofs": run.summary["dofs"],
                       "status": run.status, **({"note": unresolved} if unresolved else {})}
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "claims.json").write_text(json.dumps(
            {"title": title, "setting": setting, "command": command or _command_line(),
             "claims": rows}, indent=2) + "\n")
    return rows


def _claim(quantity: str, ours: str, paper: str, agrees=None, error: str = "") -> dict:
    """One row of `compare` as claims.json keeps it."""
    return {"quantity": quantity, "ours": ours, "error": error, "paper": paper,
            "agrees": None if agrees is None else bool(agrees)}


def _command_line() -> str:
    """This process's command line as typed again from the repository's root."""
    script = Path(sys.argv[0])
    try:
        script = script.resolve().relative_to(Path(__file__).resolve().parents[2])
    except ValueError:  # a script outside the repository: as it was given
        pass
    return shlex.join(["python", str(script), *sys.argv[1:]])
