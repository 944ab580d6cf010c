"""The package's layout rules, read from the source files (not from imports at run time).

* no import circles, counting imports inside functions too;
* no private name (``_x``) imported from another module;
* kernels (numba code) live in folders named ``kernels``;
* the command-line modules import only click and the CLI's helpers at the top,
  so that ``rangemi --help`` loads neither numpy nor numba.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "rangemi"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> str:
    """The absolute module an ``ImportFrom`` names."""
    if node.level == 0:
        return node.module or ""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(modules: dict[str, Path]):
    """``{module: {(imported module, name or None, line)}}`` of rangemi modules."""
    out = {}
    for module, path in modules.items():
        found = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("rangemi"):
                        found.add((alias.name, None, node.lineno))
            elif isinstance(node, ast.ImportFrom):
                target = _resolve(module, path, node)
                if not target.startswith("rangemi"):
                    continue
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    if sub in modules:  # `from . import viz`: the submodule
                        found.add((sub, None, node.lineno))
                    else:
                        found.add((target, alias.name, node.lineno))
        out[module] = found
    return out


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import circle of ``graph``, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if state.get(nxt) is None:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if state.get(node) is None:
            found = visit(node)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_cycles():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_circles():
    modules = _modules()
    graph = {
        m: {target for target, _, _ in found if target in modules and target != m}
        for m, found in _imports(modules).items()
    }
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_no_private_names_across_modules():
    modules = _modules()
    bad = [
        f"{m}:{line} imports {name} from {target}"
        for m, found in _imports(modules).items()
        for target, name, line in found
        if name and name.startswith("_") and not name.startswith("__") and target != m
    ]
    assert not bad, "\n".join(bad)


def test_numba_code_lives_in_kernels_folders():
    outside = [
        _module_name(p)
        for p in PACKAGE.rglob("*.py")
        if "kernels" not in p.relative_to(PACKAGE).parts
        and p.name != "_numba.py"
        and ("from .._numba import" in p.read_text() or "@jit" in p.read_text())
    ]
    assert not outside, outside


@pytest.mark.parametrize("module", sorted(m for m in _modules() if m.startswith("rangemi.cli")))
def test_command_modules_import_nothing_heavy_at_the_top(module):
    path = _modules()[module]
    heavy = {"numpy", "numba", "scipy", "matplotlib", "PIL", "yaml", "tqdm"}
    tree = ast.parse(path.read_text())
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = set()
    for node in top:
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif node.level == 0:
            names.add((node.module or "").split(".")[0])
        else:
            target = _resolve(module, path, node)
            assert target in ("rangemi", "rangemi.defaults") or target.startswith("rangemi.cli"), (
                f"{module} imports {target} at the top"
            )
    assert not names & heavy


def test_help_loads_no_numerical_library():
    code = (
        "import sys\n"
        "from rangemi.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in ('numpy', 'numba', 'scipy', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=SRC
    ).stdout
    assert out.strip().splitlines()[-1] == "[]"
