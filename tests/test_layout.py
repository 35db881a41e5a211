"""The package's layout: each folder is a layer, and imports only go down.

Read from the code's own imports (every ``import`` anywhere in a module, inside functions
too, except under ``if TYPE_CHECKING:``), as ``ast`` sees them:

- no import loop between modules;
- a module imports only modules of its own layer folder or of a layer below it;
- the two layers on one row do not import each other: ``world`` and ``planners`` (the
  information boundary: planners never reach the truth, the world never runs a planner's
  code but through the protocol), ``planning`` and ``field``, ``checks``, ``io`` and ``env``;
- nothing inside the layers imports the facade (``sedmag/__init__.py``, the entry point,
  the documented re-exports ``sedmag.errors`` and ``sedmag.bounds``, the 0.2 import
  paths of ``sedmag._compat``);
- no module is over 600 lines unless its docstring says why ("over 600 lines because").

The tests run the same check on a copy of the package with one upward import or one loop
added, and watch it fail.
"""

from __future__ import annotations

import ast
import shutil
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "sedmag"

#: The layers, bottom first; the names on one row are siblings that must not import
#: each other.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("core",),
    ("physics",),
    ("planning", "field"),
    ("protocol",),
    ("world", "planners"),
    ("checks", "io", "env"),
    ("study",),
    ("cli",),
)

#: Modules above every layer: they may import anything, and no layer may import them.
FACADE = {"sedmag", "sedmag.__main__", "sedmag._entry", "sedmag._compat", "sedmag.errors",
          "sedmag.bounds"}

MAX_LINES = 600
LONG_REASON = "over 600 lines because"


def _modules(root: Path) -> dict[str, Path]:
    out = {}
    for f in root.rglob("*.py"):
        parts = (root.name, *f.relative_to(root).with_suffix("").parts)
        out[".".join(parts).removesuffix(".__init__")] = f
    return out


def _imports(module: str, path: Path, known: set[str]) -> set[str]:
    """The known modules that ``module`` imports (outside ``if TYPE_CHECKING:``)."""
    tree = ast.parse(path.read_text())
    skip = {id(x) for n in ast.walk(tree)
            if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test)
            for b in n.body for x in ast.walk(b)}
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    targets: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            targets.add(base)
            targets.update(f"{base}.{a.name}" for a in node.names)
    return {t for t in targets if t in known and t != module
            and not (path.name == "__init__.py" and t.startswith(module + "."))}


def _layer(module: str) -> str | None:
    """The layer folder (or top-level module) of ``module``; None for the facade."""
    if module in FACADE:
        return None
    return module.split(".")[1]


def _rank(layer: str) -> int:
    return next(i for i, row in enumerate(LAYERS) if layer in row)


def _loops(graph: dict[str, set[str]]) -> list[list[str]]:
    """Import loops: the strongly connected components with more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's algorithm
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def layout_problems(root: Path) -> list[str]:
    """Every breach of the layout rules (module docstring) in the package at ``root``."""
    mods = _modules(root)
    graph = {m: _imports(m, f, set(mods)) for m, f in mods.items()}
    problems = [f"import loop among {', '.join(c)}" for c in _loops(graph)]
    for m, targets in sorted(graph.items()):
        src = _layer(m)
        if src is None:
            continue
        if src not in {x for row in LAYERS for x in row}:
            problems.append(f"{m}: not in any layer (add it to one, or to LAYERS)")
            continue
        for t in sorted(targets):
            dst = _layer(t)
            if dst is None:
                problems.append(f"{m} imports the facade {t}")
            elif dst != src and _rank(dst) >= _rank(src):
                kind = "a sibling layer" if _rank(dst) == _rank(src) else "a higher layer"
                problems.append(f"{m} imports {t}, {kind} ({dst} from {src})")
    for m, f in sorted(mods.items()):
        lines = len(f.read_text().splitlines())
        doc = ast.get_docstring(ast.parse(f.read_text())) or ""
        if lines > MAX_LINES and LONG_REASON not in doc:
            problems.append(f"{m}: {lines} lines (at most {MAX_LINES}, or a docstring that "
                            f"says why it is {LONG_REASON} ...)")
    return problems


def test_the_package_keeps_its_layout():
    assert layout_problems(SRC) == []


def test_every_module_is_in_a_layer_or_the_facade():
    layers = {x for row in LAYERS for x in row}
    stray = [m for m in _modules(SRC) if m not in FACADE and _layer(m) not in layers]
    assert stray == []


def _copy(tmp_path: Path) -> Path:
    root = tmp_path / "sedmag"
    shutil.copytree(SRC, root, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    return root


@pytest.mark.parametrize("module, line, expected", [
    ("physics/radio.py", "from sedmag.world.truth import World",
     "sedmag.physics.radio imports sedmag.world.truth, a higher layer"),
    ("planners/wsa.py", "import sedmag.world.mission",
     "sedmag.planners.wsa imports sedmag.world.mission, a sibling layer"),
    ("core/config.py", "from sedmag.physics import radio",
     "sedmag.core.config imports sedmag.physics.radio, a higher layer"),
    ("study/store.py", "from sedmag import __version__",
     "sedmag.study.store imports the facade sedmag"),
])
def test_an_upward_import_on_a_copy_fails(tmp_path, module, line, expected):
    root = _copy(tmp_path)
    target = root / module
    # inside a function, where an import loop likes to hide
    target.write_text(target.read_text() + f"\n\ndef _added():\n    {line}\n")
    assert any(p.startswith(expected) for p in layout_problems(root)), layout_problems(root)


def test_a_loop_on_a_copy_fails(tmp_path):
    root = _copy(tmp_path)
    grid = root / "physics" / "grid.py"
    grid.write_text(grid.read_text() + "\n\ndef _added():\n    from sedmag.physics import radio\n")
    radio = root / "physics" / "radio.py"
    radio.write_text(radio.read_text() + "\n\ndef _added():\n    from sedmag.physics import grid\n")
    assert "import loop among sedmag.physics.grid, sedmag.physics.radio" in \
        layout_problems(root)


def test_a_type_checking_import_is_no_edge(tmp_path):
    root = _copy(tmp_path)
    radio = root / "physics" / "radio.py"
    radio.write_text(radio.read_text() + "\nif TYPE_CHECKING:\n    import sedmag.cli\n")
    assert layout_problems(root) == []


def test_a_long_module_on_a_copy_fails(tmp_path):
    root = _copy(tmp_path)
    grid = root / "physics" / "grid.py"
    grid.write_text(grid.read_text() + "\n" * MAX_LINES)
    assert any(p.startswith("sedmag.physics.grid: ") for p in layout_problems(root))
