"""psr's import graph, checked: layers that never import upward, no cycles, no private
name across modules, no god modules or functions, no Snakemake in the library.

    python tools/architecture.py            # one line per violation, then the counts
    python tools/architecture.py --graph    # the module graph, one line per module

The layers are :data:`LAYERS`, bottom to top (docs/architecture.md draws them). A module
may import its own layer and those below it; within a layer the graph must still be
acyclic. Function-level imports count; imports under ``if TYPE_CHECKING:`` do not (they
never run). The package's ``__init__`` is the entry every import passes through, so
importing ``psr`` itself is no edge.
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Bottom to top. A module is named relative to the package ("validation", "plotting.study");
#: a name ending in ".*" covers a subpackage's modules.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("validation", ("validation", "quoting", "progress")),
    ("files", ("signals", "files", "cache", "plain_numbers")),
    ("geometry", ("design", "constraints", "model", "compiled", "forward", "area", "workspace")),
    ("physics", ("rates", "dynamics", "waves", "rig")),
    ("motion", ("profile", "motion", "lookup", "inverse", "safety", "motionfile", "motionfile.*", "export", "imu")),
    ("study", ("study", "objective", "refine", "robust", "robust_file", "extrapolation", "explorer")),
    ("config", ("config", "config.*")),
    ("twin", ("twin", "twin.*")),
    ("presentation", ("plotting", "plotting.*")),
    ("front ends", ("sizing", "sizing.*", "cli", "cli.*", "summary", "joblog", "_entry", "__main__", "__init__")),
)
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100


def layer_of(module: str) -> int | None:
    for i, (_, names) in enumerate(LAYERS):
        for name in names:
            if module == name or (name.endswith(".*") and module.startswith(name[:-1])):
                return i
    return None


@dataclass
class Report:
    edges: dict[str, set[str]] = field(default_factory=dict)
    violations: list[tuple[str, str]] = field(default_factory=list)  # (kind, text)

    def add(self, kind: str, text: str) -> None:
        self.violations.append((kind, text))


def _module_name(path: Path, package: Path) -> str:
    rel = path.relative_to(package).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def _runs(tree: ast.AST):
    """The nodes of ``tree`` that run: ``if TYPE_CHECKING:`` bodies left out."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                stack.extend(child.orelse)
                continue
            stack.append(child)


def _resolve(module: str, is_package: bool, level: int, target: str | None) -> str:
    """The absolute name (within the package) of ``from <level dots><target> import``."""
    base = module.split(".") if is_package else module.split(".")[:-1]
    if level > 1:
        base = base[:len(base) - (level - 1)]
    parts = [p for p in base if p and p != "__init__"]
    if target:
        parts += target.split(".")
    return ".".join(parts)


class _Imports:
    """What one file imports from the package, and which local names are its modules."""

    def __init__(self, tree: ast.AST, package_name: str, known: set[str], module: str | None, is_package: bool):
        self.modules: set[str] = set()           # package modules imported
        self.private: list[tuple[int, str]] = []  # (line, "module._name") imported by name
        self.aliases: dict[str, str] = {}        # local name -> package module
        for node in _runs(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name == package_name or a.name.startswith(package_name + "."):
                        rel = a.name[len(package_name) + 1:]
                        if rel:
                            self.modules.add(rel)
                            if a.asname:
                                self.aliases[a.asname] = rel
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    if module is None:
                        continue
                    base = _resolve(module, is_package, node.level, node.module)
                elif node.module and (node.module == package_name or node.module.startswith(package_name + ".")):
                    base = node.module[len(package_name) + 1:]
                else:
                    continue
                for a in node.names:
                    sub = f"{base}.{a.name}" if base else a.name
                    if sub in known:  # "from . import workspace as ws": a module
                        self.modules.add(sub)
                        self.aliases[a.asname or a.name] = sub
                    else:
                        if base:
                            self.modules.add(base)
                        if _private(a.name):
                            self.private.append((node.lineno, f"{base}.{a.name}" if base else a.name))


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _private_uses(tree: ast.AST, aliases: dict[str, str]):
    """``alias._name`` and ``setattr(alias, "_name", ...)`` where alias is a package module."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases:
            if _private(node.attr):
                yield node.lineno, f"{aliases[node.value.id]}.{node.attr}"
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "setattr":
            args = node.args
            if len(args) >= 2 and isinstance(args[0], ast.Name) and args[0].id in aliases \
                    and isinstance(args[1], ast.Constant) and isinstance(args[1].value, str) and _private(args[1].value):
                yield node.lineno, f"{aliases[args[0].id]}.{args[1].value}"
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            m = re.fullmatch(r"psr((?:\.\w+)*)\.(_\w+)", node.value)
            if m and _private(m.group(2)):
                yield node.lineno, node.value[4:]


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's)."""
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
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

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def check(root: Path = ROOT, package_name: str = "psr",
          outside: tuple[str, ...] = ("tests", "benchmarks", "tools", "workflow", "docs")) -> Report:
    report = Report()
    package = root / package_name
    files = sorted(package.rglob("*.py"))
    names = {_module_name(f, package): f for f in files}
    known = set(names)
    for name, path in names.items():
        text = path.read_text()
        tree = ast.parse(text, str(path))
        rel = path.relative_to(root)
        imports = _Imports(tree, package_name, known, name, path.name == "__init__.py")
        # importing a subpackage runs its __init__, an edge like any other; the package itself is none
        report.edges[name] = {m for m in imports.modules if m in known and m != name and m != "__init__"}
        for line, what in imports.private:
            if not what.startswith(name + "."):
                report.add("private", f"{rel}:{line}: imports private {what}")
        if name not in ("__init__", "__main__"):  # the package's own entry may start its private start-up
            for dep in sorted(imports.modules):
                if any(_private(part) for part in dep.split(".")) and dep.split(".")[0] != name.split(".")[0]:
                    report.add("private", f"{rel}: imports private module {dep}")
        for line, what in _private_uses(tree, imports.aliases):
            report.add("private", f"{rel}:{line}: uses private {what}")
        n_lines = len(text.splitlines())
        if n_lines > MAX_MODULE_LINES:
            report.add("module size", f"{rel}: {n_lines} lines (at most {MAX_MODULE_LINES})")
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                size = node.end_lineno - node.lineno + 1
                if size > MAX_FUNCTION_LINES:
                    report.add("function size", f"{rel}:{node.lineno}: {node.name}() {size} lines "
                                                f"(at most {MAX_FUNCTION_LINES})")
        for problem in _snakemake_uses(tree):
            report.add("snakemake", f"{rel}: {problem}")
        here = layer_of(name)
        if here is None:
            report.add("layer", f"{rel}: module {name} is in no layer (add it to tools/architecture.py's LAYERS)")
            continue
        for dep in sorted(report.edges[name]):
            there = layer_of(dep)
            if there is not None and there > here:
                report.add("upward", f"{rel}: {name} ({LAYERS[here][0]}) imports {dep} ({LAYERS[there][0]})")
    for comp in _cycles(report.edges):
        report.add("cycle", "import cycle: " + " -> ".join(comp))
    for folder in outside:
        for path in sorted((root / folder).rglob("*.py")) if (root / folder).is_dir() else ():
            tree = ast.parse(path.read_text(), str(path))
            rel = path.relative_to(root)
            imports = _Imports(tree, package_name, known, None, False)
            for line, what in imports.private:
                report.add("private", f"{rel}:{line}: imports private {package_name}.{what}")
            for dep in sorted(imports.modules):
                if any(_private(part) for part in dep.split(".")):
                    report.add("private", f"{rel}: imports private module {package_name}.{dep}")
            for line, what in _private_uses(tree, imports.aliases):
                report.add("private", f"{rel}:{line}: uses private {package_name}.{what}")
            if folder == "tests":
                for node in _runs(tree):
                    mods = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                        [node.module or ""] if isinstance(node, ast.ImportFrom) else []
                    for m in mods:
                        if re.match(r"(tests\.)?test_\w+$", m):
                            report.add("test import", f"{rel}:{node.lineno}: imports test module {m} "
                                                      "(shared fixtures belong in conftest.py)")
    return report


def _snakemake_uses(tree: ast.AST):
    for node in _runs(tree):
        if isinstance(node, ast.Import) and any(a.name.split(".")[0] == "snakemake" for a in node.names):
            yield f"line {node.lineno}: imports snakemake"
        elif isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "snakemake":
            yield f"line {node.lineno}: imports snakemake"
        elif isinstance(node, ast.Compare) and isinstance(node.left, ast.Constant) and node.left.value == "snakemake":
            yield f"line {node.lineno}: asks whether Snakemake is loaded"
        elif isinstance(node, ast.arg) and node.arg in ("workflow", "snakemake"):
            yield f"line {node.lineno}: takes Snakemake's {node.arg!r} object"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--graph", action="store_true", help="print the module graph")
    parser.add_argument("--root", type=Path, default=ROOT)
    args = parser.parse_args(argv)
    report = check(args.root)
    if args.graph:
        for name in sorted(report.edges, key=lambda n: (layer_of(n) or 0, n)):
            layer = layer_of(name)
            print(f"{LAYERS[layer][0] if layer is not None else '?':>12}  {name}: {', '.join(sorted(report.edges[name]))}")
    for kind, text in report.violations:
        print(f"{kind}: {text}")
    counts = {}
    for kind, _ in report.violations:
        counts[kind] = counts.get(kind, 0) + 1
    print("violations:", ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "none")
    return 1 if report.violations else 0


if __name__ == "__main__":
    sys.exit(main())
