"""The pins: constraints.txt and pyproject.toml agree, serve from a public index, and match what is installed."""
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]


def _constraints() -> dict[str, Requirement]:
    pins = {}
    for n, line in enumerate((ROOT / "constraints.txt").read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        req = Requirement(line)
        name = canonicalize_name(req.name)
        assert name not in pins, f"constraints.txt, line {n}: {req.name} pinned twice"
        specs = list(req.specifier)
        assert len(specs) == 1 and specs[0].operator == "==", f"constraints.txt, line {n}: expected NAME==VERSION"
        pins[name] = req
    return pins


def test_constraints_pin_public_versions_without_local_labels():
    # a local label (2.13.0+cpu) exists only on the index that built it; ==2.13.0
    # also matches such a build where one is installed (PEP 440)
    for name, req in _constraints().items():
        v = Version(next(iter(req.specifier)).version)
        assert v.local is None, f"constraints.txt: {req} carries the local version label +{v.local}"


def test_pyproject_pins_are_the_constraints_pins():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pins = _constraints()
    deps = list(project["dependencies"]) + [d for ds in project["optional-dependencies"].values() for d in ds]
    for d in deps:
        req = Requirement(d)
        name = canonicalize_name(req.name)
        assert name in pins, f"pyproject.toml: {req.name} is not pinned in constraints.txt"
        assert str(req.specifier) == str(pins[name].specifier), f"pyproject.toml {req} vs constraints.txt {pins[name]}"


def test_installed_distributions_satisfy_the_constraints():
    checked = 0
    for name, req in _constraints().items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue  # pinned for a platform or an extra not installed here
        assert req.specifier.contains(installed, prereleases=True), f"installed {name} {installed} violates {req}"
        checked += 1
    assert checked >= 20
    assert Requirement("torch==2.13.0").specifier.contains("2.13.0+cpu")
