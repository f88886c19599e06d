"""The pins: constraints.txt and pyproject.toml agree, serve from a public index, and match what is installed."""
import os
import shutil
import subprocess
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


# --- the interpreter scripts/setup.sh makes .venv with ---------------------------------------------

def _fake_python(path: Path, version: str, makes_venvs: bool = True) -> Path:
    """A stand-in interpreter answering setup.sh's two questions: its version, and whether it can
    make a venv (`import venv, ensurepip`)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("#!/bin/sh\n"
                    f'case "$2" in *version_info*) echo {version} ;; *ensurepip*) exit {0 if makes_venvs else 1} ;; esac\n')
    path.chmod(0o755)
    return path


def _which(tmp_path: Path, env_extra: dict) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHON", "VIRTUAL_ENV")}
    env.update(env_extra)
    env["PATH"] = f"{tmp_path / 'path'}:/bin:/usr/bin"
    env["RP2B_OS_BIN"] = str(tmp_path / "os")
    # a copy of the script in a folder of its own: it works in its checkout, never in this one's .venv
    script = tmp_path / "checkout" / "scripts" / "setup.sh"
    script.parent.mkdir(parents=True)
    shutil.copy(ROOT / "scripts" / "setup.sh", script)
    r = subprocess.run(["bash", str(script), "--which"], capture_output=True, text=True, env=env,
                       cwd=tmp_path, timeout=60)
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_setup_takes_the_operating_systems_interpreter_before_a_newer_one_on_path(tmp_path):
    os_311 = _fake_python(tmp_path / "os" / "python3.11", "3.11")
    _fake_python(tmp_path / "path" / "python3.13", "3.13")
    assert _which(tmp_path, {}) == str(os_311)


def test_setup_takes_the_newest_of_the_operating_systems_interpreters(tmp_path):
    _fake_python(tmp_path / "os" / "python3.11", "3.11")
    os_312 = _fake_python(tmp_path / "os" / "python3.12", "3.12")
    assert _which(tmp_path, {}) == str(os_312)


def test_setup_takes_the_newest_on_path_where_the_system_has_none_that_makes_venvs(tmp_path):
    _fake_python(tmp_path / "os" / "python3.11", "3.11", makes_venvs=False)   # venv / ensurepip missing
    _fake_python(tmp_path / "os" / "python3.12", "3.11")                       # a name that lies
    _fake_python(tmp_path / "path" / "python3.12", "3.12")
    _fake_python(tmp_path / "path" / "python3.13", "3.13")
    assert _which(tmp_path, {}) == "python3.13"


def test_setup_takes_the_interpreter_python_names(tmp_path):
    _fake_python(tmp_path / "os" / "python3.13", "3.13")
    mine = _fake_python(tmp_path / "mine" / "python", "3.12")
    assert _which(tmp_path, {"PYTHON": str(mine)}) == str(mine)
