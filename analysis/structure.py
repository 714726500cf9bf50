"""The package's structure, measured: rooms, floors, import circles, imports that run back up.

Usage::

    python analysis/structure.py [PACKAGE_DIR] [--json] [--verbose]

What it counts (every import of the package's own modules, at module level or inside a
function, read from the source with :mod:`ast`):

- **rooms**: the modules directly in the package and its subpackages (a subpackage is one
  room, whatever it holds);
- **floors**: the longest chain of rooms that import one another (rooms in an import circle
  count as one floor);
- **circles**: groups of modules that import one another (strongly connected components of
  the module graph, with the imports between a package and its own submodules left out);
- **imports back up**: imports between rooms that lie inside a circle of rooms, plus imports
  that go against the layers declared for import-linter in ``pyproject.toml``;
- modules directly in the package, the longest modules and functions, private names
  (``_x``) imported from another module, and imports inside functions.

``tests/test_layout.py`` loads this file and keeps the limits of the redesign (no circle,
no import back up, no module over 900 lines, no function over 150, no private name taken
from another module).
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
import tomllib
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path


@dataclass
class Structure:
    modules: int
    rooms: int
    floors: int
    circles: list[list[str]]
    back_up: list[tuple[str, str]]
    top_level_modules: list[str]
    largest_modules: list[tuple[str, int]]
    longest_functions: list[tuple[str, str, int]]
    private_imports: list[tuple[str, str, str]]
    imports_in_functions: int
    layers: list[str] = field(default_factory=list)


def module_files(package: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is_package) for every module below ``package``."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_pkg)
    return out


def _owner(name: str, modules) -> str | None:
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def imports(modules) -> tuple[dict[str, set[str]], list[tuple[str, str, str]], int]:
    """The import graph between the modules, the private names taken from other modules,
    and the number of imports written inside functions."""
    root = next(iter(modules)).split(".")[0]
    graph: dict[str, set[str]] = defaultdict(set)
    private = []
    in_functions = 0
    for name, (path, is_pkg) in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        nested = {
            id(sub)
            for fn in ast.walk(tree)
            if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef)
            for sub in ast.walk(fn)
            if isinstance(sub, ast.Import | ast.ImportFrom)
        }
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    pkg = name if is_pkg else name.rpartition(".")[0]
                    for _ in range(node.level - 1):
                        pkg = pkg.rpartition(".")[0]
                    base = f"{pkg}.{base}" if base else pkg
                for alias in node.names:
                    full = f"{base}.{alias.name}"
                    if full in modules:
                        targets.append(full)
                        continue
                    targets.append(base)
                    owner = _owner(base, modules)
                    private_name = alias.name.startswith("_") and not alias.name.startswith("__")
                    if private_name and owner and owner != name and base.startswith(root):
                        private.append((name, owner, alias.name))
            else:
                continue
            hits = [t for t in targets if t.split(".")[0] == root]
            if hits and id(node) in nested:
                in_functions += 1
            for target in hits:
                owner = _owner(target, modules)
                # a package and its own submodules (re-exports, relative imports) are one unit
                related = owner and (owner.startswith(name + ".") or name.startswith(owner + "."))
                if owner and owner != name and not related:
                    graph[name].add(owner)
    return graph, private, in_functions


def components(nodes, graph) -> list[list[str]]:
    """Strongly connected components (Tarjan), iteratively."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []
    counter = 0
    for start in nodes:
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    out.append(sorted(comp))
    return out


def declared_layers(pyproject: Path) -> list[list[str]]:
    """The layers of the first import-linter ``layers`` contract, top first (each a list
    of sibling modules)."""
    if not pyproject.exists():
        return []
    config = tomllib.loads(pyproject.read_text(encoding="utf-8"))
    for contract in config.get("tool", {}).get("importlinter", {}).get("contracts", []):
        if contract.get("type") == "layers":
            return [
                [m.strip() for m in layer.replace(":", "|").split("|")]
                for layer in contract["layers"]
            ]
    return []


def measure(package: Path, pyproject: Path | None = None) -> Structure:
    modules = module_files(package)
    root = package.name
    graph, private, in_functions = imports(modules)

    def room(m: str) -> str:
        return ".".join(m.split(".")[:2])

    rooms = sorted({room(m) for m in modules if m != root})
    room_graph: dict[str, set[str]] = defaultdict(set)
    for a, targets in graph.items():
        for b in targets:
            ra, rb = room(a), room(b)
            if ra != rb and root not in (ra, rb):
                room_graph[ra].add(rb)
    comps = components(rooms, room_graph)
    comp_of = {r: i for i, c in enumerate(comps) for r in c}
    back_up = sorted((a, b) for a in room_graph for b in room_graph[a] if comp_of[a] == comp_of[b])
    layers = declared_layers(pyproject) if pyproject else []
    rank = {m: -i for i, layer in enumerate(layers) for m in layer}
    for a, targets in graph.items():
        for b in targets:
            ra, rb = room(a), room(b)
            if ra in rank and rb in rank and rank[rb] > rank[ra] and (ra, rb) not in back_up:
                back_up.append((a, b))
    depth: dict[int, int] = {}

    def floor(c: int) -> int:
        if c not in depth:
            below = {comp_of[b] for r in comps[c] for b in room_graph[r]} - {c}
            depth[c] = 1 + max((floor(d) for d in below), default=0)
        return depth[c]

    sys.setrecursionlimit(max(1000, 10 * len(comps)))
    floors = max((floor(i) for i in range(len(comps))), default=0)
    sizes = []
    functions = []
    for name, (path, _) in modules.items():
        source = path.read_text(encoding="utf-8")
        sizes.append((name, len(source.splitlines())))
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                functions.append((name, node.name, node.end_lineno - node.lineno + 1))
    return Structure(
        modules=len(modules),
        rooms=len(rooms),
        floors=floors,
        circles=[c for c in components(list(modules), graph) if len(c) > 1],
        back_up=back_up,
        top_level_modules=sorted(m for m in modules if m.count(".") == 1 and not modules[m][1]),
        largest_modules=sorted(sizes, key=lambda s: -s[1])[:5],
        longest_functions=sorted(functions, key=lambda f: -f[2])[:5],
        private_imports=sorted(private),
        imports_in_functions=in_functions,
        layers=[" | ".join(layer) for layer in layers],
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("package", nargs="?", default=str(Path(__file__).parents[1] / "lctgames"))
    parser.add_argument("--json", action="store_true", help="print the measurements as JSON")
    parser.add_argument("--verbose", action="store_true", help="list every private import")
    args = parser.parse_args(argv)
    package = Path(args.package)
    s = measure(package, package.parent / "pyproject.toml")
    if args.json:
        print(json.dumps(asdict(s), indent=2))
        return 0
    print(f"modules {s.modules}, rooms {s.rooms}, floors {s.floors}")
    print(f"import circles {len(s.circles)}" + "".join(f"\n  {' <-> '.join(c)}" for c in s.circles))
    print(f"imports back up {len(s.back_up)}" + "".join(f"\n  {a} -> {b}" for a, b in s.back_up))
    print(f"modules directly in the package {len(s.top_level_modules)}: {s.top_level_modules}")
    print("largest modules: " + ", ".join(f"{m} {n}" for m, n in s.largest_modules))
    print("longest functions: " + ", ".join(f"{m}.{f} {n}" for m, f, n in s.longest_functions))
    files = {p[0] for p in s.private_imports}
    print(
        f"private names imported from another module {len(s.private_imports)} in {len(files)} files"
    )
    if args.verbose:
        for user, owner, name in s.private_imports:
            print(f"  {user} takes {owner}.{name}")
    print(f"imports inside functions {s.imports_in_functions}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
