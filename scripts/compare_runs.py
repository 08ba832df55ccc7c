"""Compare run folders number by number: is a change "behaviour unchanged"?

    .venv/bin/python scripts/compare_runs.py BEFORE AFTER [--rel 1e-10] [--out DIR]

BEFORE and AFTER are folders holding run folders at any depth (e.g. two pytest --basetemp
trees of the CI suite, or two results/ folders). Every summary.json and timeseries.csv found
is paired with its counterpart by the run folder's name and its scene (scene.toml, compared as
data; a run whose scene gained a key since is paired by its name alone, and the key is
reported), and every value is compared; wall-clock times and versions are left out. Prints the
largest relative difference and each value above --rel or different (with --out, also as
DIR/differences.json); exit status 1 if any.
"""

import argparse
import csv
import hashlib
import json
import math
import sys
import tomllib
from pathlib import Path

#: keys that differ from run to run whatever the numerics
UNCOMPARED = {"wall_s", "versions"}


def runs(root: Path) -> dict[str, dict[str, Path]]:
    """Every summary.json and timeseries.csv under root: by run (its folder's name without the
    trailing counter, and the file's name), then by the hash of its scene (scene.toml as data)."""
    out: dict[str, dict[str, Path]] = {}
    for path in sorted(root.rglob("*")):
        if path.name not in ("summary.json", "timeseries.csv"):
            continue
        toml = path.parent / "scene.toml"
        scene = json.dumps(tomllib.loads(toml.read_text()), sort_keys=True) if toml.exists() else ""
        run = f"{path.parent.name.rstrip('0123456789')}/{path.name}"
        out.setdefault(run, {}).setdefault(hashlib.md5(scene.encode()).hexdigest()[:8], path)
    return out


def pairs(a: dict, b: dict) -> tuple[list, list]:
    """(paired (run, before, after), unpaired names): the same run with the same scene, or, when
    a run has one scene on each side that differ (a key added since), those two."""
    paired, unpaired = [], []
    for run in sorted(set(a) | set(b)):
        x, y = a.get(run, {}), b.get(run, {})
        paired += [(run, x[tag], y[tag]) for tag in sorted(set(x) & set(y))]
        rest_x, rest_y = sorted(set(x) - set(y)), sorted(set(y) - set(x))
        if len(rest_x) == len(rest_y) == 1:
            paired.append((run, x[rest_x[0]], y[rest_y[0]]))
        else:
            unpaired += [f"{run}[{tag}]" for tag in rest_x + rest_y]
    return paired, unpaired


def numbers(x, prefix=""):
    """(dotted key, value) of every leaf of a JSON document."""
    if isinstance(x, dict):
        for k, v in x.items():
            if k not in UNCOMPARED:
                yield from numbers(v, f"{prefix}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from numbers(v, f"{prefix}[{i}]")
    else:
        yield prefix, float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else x


def values(path: Path) -> dict:
    if path.name == "summary.json":
        return dict(numbers(json.loads(path.read_text())))
    with open(path) as f:
        rows = list(csv.DictReader(f))
    out = {f"row {i}.{k}": float(v) for i, row in enumerate(rows) for k, v in row.items()
           if k not in UNCOMPARED}
    out["rows"] = float(len(rows))
    return out


def differences(a: dict, b: dict, rel: float):
    """(largest relative difference, [(key, a, b) above rel or not equal])."""
    worst, bad = 0.0, []
    for key in sorted(set(a) | set(b)):
        u, v = a.get(key), b.get(key)
        if isinstance(u, float) and isinstance(v, float):
            if math.isnan(u) and math.isnan(v) or u == v:
                continue
            d = abs(u - v) / max(abs(u), abs(v))
            worst = max(worst, d)
            if d > rel:
                bad.append((key, u, v))
        elif u != v:
            bad.append((key, u, v))
    return worst, bad


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--rel", type=float, default=1e-10, help="relative tolerance")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    paired, unpaired = pairs(runs(args.before), runs(args.after))
    print(f"{len(paired)} pairs of files")
    for name in unpaired:
        print(f"  unpaired: {name}")
    worst, count, failures = 0.0, 0, []
    for key, before, after in paired:
        x, y = values(before), values(after)
        count += len(x)
        w, bad = differences(x, y, args.rel)
        worst = max(worst, w)
        failures += [(key, *item) for item in bad]
    print(f"{count} values compared; largest relative difference {worst:.3g}; "
          f"{len(failures)} above {args.rel:g}")
    for item in failures[:40]:
        print("  ", *item)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "differences.json").write_text(json.dumps(
            {"pairs": len(paired), "unpaired": unpaired, "values": count, "largest": worst,
             "rel": args.rel, "above": [list(item) for item in failures]}, indent=2) + "\n")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
