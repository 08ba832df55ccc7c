"""The documentation holds together: the claims table of docs/results.md is the one
scripts/paper_claims.py writes from docs/claims/, and every relative Markdown link and every
mention of a docs page (with or without its #anchor) anywhere in the repository reaches an
existing file and heading, by GitHub's anchor rules."""

import importlib.util
import re
import unicodedata
from pathlib import Path

ROOT = Path(__file__).parents[1]
#: folders that are not the project's text (venvs, outputs, caches, build products)
SKIP = re.compile(r"^(\.git|\.venv.*|results|build|dist|__pycache__|\.pytest_cache|\.snakemake"
                  r"|.*\.egg-info)$")
TEXT = {".md", ".py", ".toml", ".yaml", ".yml", ".cfg", ".txt", ".sh", ""}
FENCE = re.compile(r"^\s*(```|~~~)")
LINK = re.compile(r"\[(?:[^\[\]]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
MENTION = re.compile(r"(?<![\w/.])docs/[\w./-]*\.md(?:#[^\s)\]\"'`,;:]+)?")


def _paper_claims():
    spec = importlib.util.spec_from_file_location("paper_claims", ROOT / "scripts" / "paper_claims.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_claims_table_is_the_one_the_script_writes_from_docs_claims():
    pc = _paper_claims()
    page = (ROOT / "docs" / "results.md").read_text()
    table = pc.table(pc.claims_files([ROOT / "docs" / "claims"]))
    assert pc.rewrite(page, table) == page, \
        "docs/results.md's claims block is stale: python scripts/paper_claims.py --write docs/results.md"


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: the rendered text lowercased, every character but letters,
    marks, digits, '_', '-' and spaces dropped, the spaces made hyphens."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)       # a link: its text
    text = re.sub(r"<[^>]+>|[`*]", "", text).strip().lower()
    keep = "".join(ch for ch in text if ch in "-_ " or unicodedata.category(ch)[0] in "LM"
                   or unicodedata.category(ch) == "Nd")
    return keep.replace(" ", "-")


def prose(text: str):
    """The lines of a Markdown text outside fenced code blocks."""
    fenced = False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced:
            yield line


def anchors(page: Path) -> set:
    """A Markdown page's heading anchors, repeated ones numbered as GitHub does."""
    seen, out = {}, set()
    for line in prose(page.read_text()):
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(1))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    return out


def text_files():
    stack = [ROOT]
    while stack:
        for p in sorted(stack.pop().iterdir()):
            if SKIP.match(p.name):
                continue
            if p.is_dir():
                stack.append(p)
            elif p.suffix in TEXT and (p.suffix or p.name == "Makefile" or p.parent.name == ".ci"):
                yield p


def broken(target: Path, anchor: str | None, cache: dict) -> str | None:
    if not target.exists():
        return "no such file"
    if anchor and target.suffix == ".md":
        if target not in cache:
            cache[target] = anchors(target)
        if anchor not in cache[target]:
            return f"no heading #{anchor}"
    return None


def test_every_docs_link_and_mention_resolves():
    cache, bad = {}, []
    for path in text_files():
        text = path.read_text(errors="replace")
        where = path.relative_to(ROOT)
        if path.suffix == ".md":
            for line in prose(text):
                for url in LINK.findall(re.sub(r"`[^`]*`", "", line)):
                    if re.match(r"^[a-z]+:", url):
                        continue                                   # http:, mailto:
                    file, _, anchor = url.partition("#")
                    target = (path.parent / file).resolve() if file else path
                    why = broken(target, anchor or None, cache)
                    if why:
                        bad.append(f"{where}: ({url}) {why}")
        for mention in MENTION.findall(text):
            file, _, anchor = mention.rstrip(".").partition("#")
            why = broken(ROOT / file, anchor or None, cache)
            if why:
                bad.append(f"{where}: {mention} {why}")
    assert not bad, "\n".join(bad)


def test_the_slug_follows_githubs_rules():
    assert slug("Convergence in h at ε = 40 µm, and the time tolerance (2026-12-15)") == \
        "convergence-in-h-at-ε--40-µm-and-the-time-tolerance-2026-12-15"
    assert slug("`make run` and the full 6 s") == "make-run-and-the-full-6-s"
    assert slug("Mesh (`fibrotaxis.meshes`)") == "mesh-fibrotaxismeshes"
    assert slug("Two corrections to the paper's printed P*") == "two-corrections-to-the-papers-printed-p"
