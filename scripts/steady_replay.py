"""The steady-motion stop (`droplet.steady_window`) replayed on finished runs: where would each
have ended, and how far is the velocity it would have reported from the run's own over a later
reference window?

    python scripts/steady_replay.py results/study/fig6b-a [more folders] \
        [--window 0.04] [--windows 3] [--rtol 0.05] [--after 0.02] [--reference 0.1 0.3]

For each run (a sweep's runs/*/, or run folders), the rule of `fibrotaxis.run.steady_motion` is
applied to the time series as it stood after every step. Printed per run: the stop time, the
velocity with its error bar, the reference velocity (x_c's secant over --reference, default the
run's last half), and whether the reference lies within the error bar, one Markdown table.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fibrotaxis.analysis.rundata import RunData
from fibrotaxis.run.steady_motion import SteadyMotion

from contact_line_study import run_folders, secant


def replay(run: RunData, rule: SteadyMotion, reference: tuple[float, float] | None) -> dict:
    """The first step after which `rule` would have ended `run`, its verdict and the run's own
    velocity over `reference` (default its last half)."""
    s = run.series()
    t, x = s.get("t_s", []), s.get("x_c_um", [])
    f = run.folder
    name = f"{f.parent.parent.name}/{f.name}" if f.parent.name == "runs" else f.name
    row = {"run": name, "t_reached_s": float(t[-1]) if len(t) else 0.0}
    if len(t) < 2:
        return row
    lo, hi = reference or (t[-1] / 2, t[-1])
    if hi <= t[-1] * (1 + 1e-9):
        row["v_reference"] = secant(t, x, lo, hi)
        row["reference_s"] = f"{lo:g}-{hi:g}"
    for i in range(2, len(t) + 1):
        verdict = rule.assess(t[:i], x[:i])
        if rule.done(verdict):
            row.update(stop_s=verdict["t_s"], state=verdict["state"],
                       v_stop=verdict["velocity_um_per_s"], v_error=verdict["error_um_per_s"])
            break
    else:
        row.update(state=rule.assess(t, x)["state"])
    if "v_stop" in row and "v_reference" in row:
        off = row["v_stop"] - row["v_reference"]
        row.update(off=off, within=abs(off) <= max(row["v_error"], rule.rest * 1e6))
    return row


def table(rows: list[dict]) -> str:
    def f(row, key, fmt):
        return format(row[key], fmt) if key in row else "—"
    lines = ["| run | reached [s] | verdict | stop [s] | v at the stop [µm/s] | reference | "
             "v there [µm/s] | off | within the bar |", "|" + "---|" * 9]
    for r in rows:
        v = f"{f(r, 'v_stop', '.1f')} ± {f(r, 'v_error', '.1f')}" if "v_stop" in r else "—"
        lines.append(f"| {r['run']} | {r['t_reached_s']:.3g} | {r.get('state', '—')} | "
                     f"{f(r, 'stop_s', '.4g')} | {v} | {r.get('reference_s', '—')} | "
                     f"{f(r, 'v_reference', '.1f')} | {f(r, 'off', '+.1f')} | "
                     f"{r.get('within', '—')} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folders", nargs="+", type=Path)
    p.add_argument("--window", type=float, default=0.04, help="window [s] (default: 7 t0 of "
                   "Fig. 6, t0 = eta1 R / gamma = 5.5 ms, two of its late steps)")
    p.add_argument("--windows", type=int, default=3)
    p.add_argument("--rtol", type=float, default=0.05)
    p.add_argument("--rest", type=float, default=1e-6, help="[m/s]")
    p.add_argument("--after", type=float, default=0.02, help="[s]")
    p.add_argument("--reference", type=float, nargs=2, metavar=("A", "B"),
                   help="the reference window [s] (default: each run's last half)")
    a = p.parse_args(argv)
    rule = SteadyMotion(a.window, a.windows, a.rtol, a.rest, a.after)
    print(table([replay(run, rule, a.reference) for run in run_folders(a.folders)]))


if __name__ == "__main__":
    main()
