"""The house: the package's stages import only downward (docs/numerics.md, "Who drives whom"),
and no module or function outgrows the size a reader can hold."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [p for d in ("fibrotaxis", "forms", "meshes") for p in sorted((ROOT / d).rglob("*.py"))]

#: the stages, lowest first: a module may import its own stage and the ones before it. "" is the
#: package root, whose __init__ imports nothing eagerly (its API loads on first use).
STAGES = (("", "compat", "geometry", "flags", "scenes"), ("forms", "meshes"), ("solve",), ("time",), ("blocks",),
          ("scene",), ("parameters",), ("analysis",), ("problem",), ("run",),
          ("studies", "verification"), ("cli",))
RANK = {name: i for i, names in enumerate(STAGES) for name in names}
MAX_MODULE_LINES, MAX_FUNCTION_LINES = 350, 60


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[0] != "fibrotaxis":        # forms/ and meshes/ install as fibrotaxis.forms, .meshes
        parts.insert(0, "fibrotaxis")
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def stage(module: str) -> int:
    parts = module.split(".")
    return RANK[parts[1] if len(parts) > 1 else ""]


def imported(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, module) of every fibrotaxis import, those inside functions included."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("fibrotaxis"):
            assert node.level == 0, "imports are absolute"
            names = [f"fibrotaxis.{a.name}" for a in node.names] if node.module == "fibrotaxis" \
                else [node.module]
            out += [(node.lineno, n) for n in names]
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("fibrotaxis")]
    return out


def test_every_module_belongs_to_a_stage():
    unknown = {module_name(p) for p in SOURCES
               if module_name(p).split(".")[1:2] and module_name(p).split(".")[1] not in RANK}
    assert not unknown, f"modules outside the stages of STAGES: {sorted(unknown)}"


def test_no_import_runs_back_up_a_stage():
    upward = []
    for path in SOURCES:
        source = module_name(path)
        for line, target in imported(ast.parse(path.read_text())):
            if target.split(".")[1:2] and target.split(".")[1] in RANK \
                    and stage(target) > stage(source):
                upward.append(f"{path.relative_to(ROOT)}:{line} imports {target}")
    assert not upward, "imports up a stage:\n" + "\n".join(upward)


def test_the_stage_check_sees_an_upward_import():
    tree = ast.parse("def f():\n    from fibrotaxis.run import driver\n")
    (line, target), = imported(tree)
    assert (line, target) == (2, "fibrotaxis.run") and stage(target) > stage("fibrotaxis.time.x")


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_modules_and_functions_stay_small(path):
    text = path.read_text()
    assert len(text.splitlines()) <= MAX_MODULE_LINES, "split the module by concern"
    long = [f"{n.name} ({n.end_lineno - n.lineno + 1} lines)" for n in ast.walk(ast.parse(text))
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            and n.end_lineno - n.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines: {long}"
