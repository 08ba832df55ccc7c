"""The paper's claims against ours, one table: gathers the `claims.json` every figure script
writes into its output folder (the quantity, our value with its error bar, the paper's with the
tolerance it was judged by, whether they agree, the setting the numbers come from and the
command that remakes them).

    python scripts/paper_claims.py [FOLDER_OR_FILE ...]      (default: results/)
    python scripts/paper_claims.py --write docs/results.md   (default: docs/claims/)

Prints a Markdown table. With --write, rewrites the block between the page's
`<!-- claims:begin -->` and `<!-- claims:end -->` markers instead: docs/results.md keeps the
table of docs/claims/ (one figure script's claims.json per figure, copied there by hand from
a finished run), and tests/test_docs.py checks that the two agree.
"""

import argparse
import json
from pathlib import Path

VERDICT = {True: "agrees", False: "**differs**", None: "—"}
BEGIN, END = "<!-- claims:begin -->", "<!-- claims:end -->"


def describe(s: dict) -> str:
    """The setting a figure's numbers come from, from the keys it has."""
    parts = [f"ε = {s['eps_um']:g} µm" if "eps_um" in s else None, s.get("resolution"),
             "following" if s.get("follow_interface") else None,
             f"to {s['t_end_s']:.3g} s" if "t_end_s" in s else None,
             f"{s['dofs']} dofs" if "dofs" in s else None, s.get("note")]
    return ", ".join(p for p in parts if p)


def claims_files(paths: list[Path]) -> list[Path]:
    """Every claims file under the folders (their `claims.json` at any depth, and any JSON file
    right in them that holds claims, as docs/claims/<figure>.json), figures before the
    validations."""
    found = set()
    for path in paths:
        if path.is_file():
            found.add(path)
            continue
        found |= set(path.rglob("claims.json"))
        found |= {f for f in path.glob("*.json") if "claims" in json.loads(f.read_text())}
    return sorted(found, key=lambda f: (not _figure(json.loads(f.read_text())).startswith("fig"), f))


def _figure(data: dict) -> str:
    return data["title"].split(" ", 1)[0]


def _cell(text) -> str:
    return str(text).replace("|", "\\|")


def table(files: list[Path]) -> str:
    """The Markdown table of the claims in `files`, and the count of verdicts. A figure's
    setting and command are on its first row; files written before `error` and `command`
    were recorded read as without them."""
    lines = ["| figure | claim | ours ± error bar | paper | verdict | setting | command |",
             "|---|---|---|---|---|---|---|"]
    counts = {True: 0, False: 0, None: 0}
    for path in files:
        data = json.loads(path.read_text())
        setting, command = describe(data["setting"]), data.get("command", "")
        for c in data["claims"]:
            counts[c["agrees"]] += 1
            ours = f"{c['ours']} ± {c['error']}" if c.get("error") else c["ours"]
            lines.append(f"| {_figure(data)} | {_cell(c['quantity'])} | {_cell(ours)} | "
                         f"{_cell(c['paper'])} | {VERDICT[c['agrees']]} | {_cell(setting)} | "
                         + (f"`{_cell(command)}` |" if command else "|"))
            setting, command = "", ""
    lines.append(f"\n{counts[True]} agree, {counts[False]} differ, {counts[None]} not judged "
                 f"({len(files)} figure(s))")
    return "\n".join(lines)


def rewrite(page: str, block: str) -> str:
    """`page` with the text between its claims markers replaced by `block`."""
    head, begin, rest = page.partition(BEGIN)
    _, end, tail = rest.partition(END)
    if not begin or not end:
        raise SystemExit(f"the page has no {BEGIN} ... {END} block")
    return f"{head}{BEGIN}\n{block}\n{END}{tail}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("paths", nargs="*", type=Path, metavar="FOLDER_OR_FILE")
    p.add_argument("--write", type=Path, metavar="PAGE",
                   help="rewrite the claims block of this Markdown page (default input: docs/claims/)")
    args = p.parse_args(argv)
    paths = args.paths or [Path("docs/claims" if args.write else "results")]
    files = claims_files(paths)
    if not files:
        print(f"no claims.json under {', '.join(map(str, paths))}: run the figure scripts first")
        return 1
    if args.write:
        args.write.write_text(rewrite(args.write.read_text(), table(files)))
        print(f"{args.write}: the claims of {len(files)} figure(s) from {', '.join(map(str, paths))}")
    else:
        print(table(files))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
