"""The house rules of the layout (docs/architecture.md), checked on the source: the core imports
nothing above it, and no product package imports another package's private names."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The product packages, core first.
PACKAGES = ["rp2b", "planners", "baselines", "stats", "report", "benchmarks"]


def _imports():
    """(file, package, imported module, imported names) of every absolute import of a product package."""
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            for n in ast.walk(ast.parse(p.read_text(), str(p))):
                if isinstance(n, ast.ImportFrom) and n.level == 0 and n.module:
                    yield p.relative_to(ROOT), pkg, n.module, [a.name for a in n.names]
                elif isinstance(n, ast.Import):
                    for a in n.names:
                        yield p.relative_to(ROOT), pkg, a.name, []


def test_the_core_imports_nothing_above_it():
    up = [(str(f), m) for f, pkg, m, _ in _imports() if pkg == "rp2b" and m.split(".")[0] in PACKAGES[1:]]
    assert not up, f"rp2b/ imports from packages above it: {up}"


def test_no_package_imports_another_packages_private_names():
    bad = []
    for f, pkg, m, names in _imports():
        top = m.split(".")[0]
        if top not in PACKAGES or top == pkg:
            continue
        private = [n for n in names if n.startswith("_")] + [p for p in m.split(".")[1:] if p.startswith("_")]
        if private:
            bad.append((str(f), m, names))
    assert not bad, f"private names imported across packages: {bad}"
