"""What a planner's results depend on, as digests: the code it runs and the software and CPU under it.

A seeded run is bit-for-bit repeatable (docs/architecture.md), so two runs of the same planner, map,
seed and settings give the same record exactly when the code they execute, the libraries below it and
the kind of CPU are the same. An archive of runs (:mod:`rp2b.archive`) stores these digests beside its
runs, and a run is taken from the archive only where they still match.

- :func:`code_fingerprint` of a planner: the source of every project module the run executes, found by
  following the imports (read from the source, including imports inside functions) from the planner's
  class and its base classes' modules (a plugin's too, with its own package) and from the runner (:mod:`rp2b.runner`, which builds the problem
  and the cost model), within the packages ``rp2b``, ``planners`` and ``baselines``, with the package
  ``__init__`` files they pass through. Any change to one of those files (the cost kernels, the planner,
  a helper it imports) changes the fingerprint; a change elsewhere (the pipeline, the statistics,
  another planner's module) does not.
- :func:`environment`: Python's version (major.minor), the versions of the numerical libraries a run
  can use, and :func:`cpu_kind`.
"""
from __future__ import annotations

import ast
import hashlib
import importlib.util
import platform
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path

__all__ = ["cpu_kind", "environment", "code_fingerprint", "code_files", "PROJECT_PACKAGES", "LIBRARIES"]

#: Top-level packages whose modules a run may execute (the fingerprint follows imports within them).
PROJECT_PACKAGES = ("rp2b", "planners", "baselines")
#: Distributions whose versions a run's numbers can depend on.
LIBRARIES = ("numpy", "scipy", "numba", "llvmlite", "torch", "ompl", "cma", "cmaes", "threadpoolctl")


def _vendor() -> str:
    """The CPU vendor string (GenuineIntel, AuthenticAMD, ...) from /proc/cpuinfo, else ""."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("vendor_id"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def cpu_kind() -> str:
    """"x86-64-v4" on an Intel CPU with AVX-512 (the kind the first records were written on),
    "x86-64-v4-amd" on an AMD CPU with AVX-512, "x86-64-v3" on one with AVX2 but not AVX-512, else
    "other". numpy's and OpenBLAS's SIMD code paths, torch's CPU kernels and the vectorised math of
    the compiled kernels round differently between these kinds, and a search carries a last-bit
    difference on, so a seeded run is bit-identical on one kind of CPU, not across kinds
    (docs/architecture.md). AVX-512 alone does not decide it: on AMD's AVX-512 CPUs (Zen 4)
    OpenBLAS runs its Haswell (AVX2) kernels where on Intel's it runs its SkylakeX ones, and the
    seeded records of CMAES, QSMODE and DQSMODE written on one do not reproduce on the other."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as f
    except ImportError:  # pragma: no cover
        return "other"
    if f.get("AVX512F") and f.get("AVX512_SKX"):
        return "x86-64-v4-amd" if _vendor() == "AuthenticAMD" else "x86-64-v4"
    if f.get("AVX2") and f.get("FMA3"):
        return "x86-64-v3"
    return "other"


def environment() -> dict[str, str]:
    """Python (major.minor), the installed versions of :data:`LIBRARIES` (absent ones left out) and
    the CPU kind: what, beside the code, a seeded run's numbers depend on."""
    env = {"python": ".".join(platform.python_version_tuple()[:2]), "cpu_kind": cpu_kind()}
    for lib in LIBRARIES:
        try:
            env[lib] = metadata.version(lib)
        except metadata.PackageNotFoundError:
            continue
    return env


@lru_cache(maxsize=None)
def _package_dir(top: str) -> Path | None:
    mod = sys.modules.get(top)
    f = getattr(mod, "__file__", None) if mod is not None else None
    if f is None:
        spec = importlib.util.find_spec(top)
        f = spec.origin if spec is not None else None
    if not f:
        return None
    f = Path(f)
    return f.parent if f.name == "__init__.py" else f


def _module_file(name: str) -> Path | None:
    """The source file of module ``name``, found on disk below its top-level package (nothing is
    imported); None for a name that is not a module."""
    top, *rest = name.split(".")
    base = _package_dir(top)
    if base is None:
        return None
    if base.suffix == ".py":          # a top-level module, not a package
        return base if not rest else None
    here = base.joinpath(*rest)
    for f in (here / "__init__.py", here.with_suffix(".py")):
        if f.is_file():
            return f
    return None


def _in_project(name: str, extra: tuple[str, ...] = ()) -> bool:
    return name.split(".")[0] in PROJECT_PACKAGES + extra


def _stamp(path: Path) -> tuple[int, int]:
    st = path.stat()
    return st.st_mtime_ns, st.st_size


def _imports(name: str, path: Path, extra: tuple[str, ...]) -> frozenset[str]:
    return _imports_of(name, path, extra, _stamp(path))


@lru_cache(maxsize=None)
def _imports_of(name: str, path: Path, extra: tuple[str, ...], stamp) -> frozenset[str]:
    """The project modules the source of module ``name`` imports (anywhere in it); ``stamp`` (the
    file's modification time and size) keys the cache, so an edited file is read again."""
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)] if node.level > 1 else base
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            # ``from pkg import name``: name may be a module of pkg
            out.update(f"{mod}.{a.name}" for a in node.names if a.name != "*")
    return frozenset(m for m in out if m and _in_project(m, extra))


def _with_parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]


def _closure(roots: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    # a plugin's planner lives outside the project: its own top-level package is followed too
    extra = tuple(sorted({r.split(".")[0] for r in roots} - set(PROJECT_PACKAGES)))
    seen: dict[str, Path] = {}
    todo = [p for r in roots for p in _with_parents(r)]
    while todo:
        name = todo.pop()
        if name in seen or not _in_project(name, extra):
            continue
        path = _module_file(name)
        if path is None:
            continue   # a name imported from a module, not a module itself
        seen[name] = path
        for m in _imports(name, path, extra):
            todo.extend(p for p in _with_parents(m) if p not in seen)
    return tuple(sorted((n, str(p)) for n, p in seen.items()))


def code_files(planner_cls) -> list[tuple[str, Path]]:
    """(module, file) of every project module a run of ``planner_cls`` executes (module docstring)."""
    roots = {c.__module__ for c in planner_cls.__mro__ if c.__module__ not in ("builtins", "abc")} | {"rp2b.runner"}
    return [(n, Path(p)) for n, p in _closure(tuple(sorted(roots)))]


def code_fingerprint(planner_cls) -> str:
    """A digest of the source of :func:`code_files` (module names and file contents)."""
    h = hashlib.sha256()
    for name, path in code_files(planner_cls):
        h.update(name.encode() + b"\0" + _file_digest(path, _stamp(path)) + b"\0")
    return h.hexdigest()[:16]


@lru_cache(maxsize=None)
def _file_digest(path: Path, stamp) -> bytes:
    return hashlib.sha256(path.read_bytes()).digest()
