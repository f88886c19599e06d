"""Every kernel of the project is compiled one way (rp2b.compiled): cached on disk, NumPy's error model."""
from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

import numpy as np
import pytest
from numba.core.caching import NullCache
from numba.core.registry import CPUDispatcher

from rp2b.compiled import DEFAULTS, njit

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("rp2b", "planners", "baselines")


def _modules():
    for top in PACKAGES:
        pkg = importlib.import_module(top)
        yield pkg
        for info in pkgutil.walk_packages(pkg.__path__, top + "."):
            if info.name.endswith(".__main__"):            # the command line, run on import
                continue
            try:
                yield importlib.import_module(info.name)
            except ModuleNotFoundError as e:
                # an optional library missing from this installation (torch, on the CI's second
                # Python): that module's kernels go unchecked here; its decorators still are, below
                if (e.name or "").split(".")[0] in PACKAGES:
                    raise


def _kernels():
    seen = {}
    for mod in _modules():
        for name, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == mod.__name__:
                seen[f"{mod.__name__}.{name}"] = obj
    return seen


def test_every_kernel_is_compiled_with_the_defaults():
    kernels = _kernels()
    assert len(kernels) > 100          # the scoring, the MODE core, the RL part, the baselines
    wrong = {k: d.targetoptions.get("error_model") for k, d in kernels.items()
             if d.targetoptions.get("error_model") != DEFAULTS["error_model"]}
    assert not wrong
    uncached = [k for k, d in kernels.items() if isinstance(d._cache, NullCache)]
    assert not uncached


def test_no_module_compiles_with_numba_directly():
    """The options live in one place: no module but rp2b/compiled.py calls numba's njit."""
    pattern = re.compile(r"from numba import (.*\b)?njit|numba\.njit|numba\.jit\b|from numba import jit\b")
    offenders = []
    for top in PACKAGES:
        for path in (ROOT / top).rglob("*.py"):
            if path.name == "compiled.py" and path.parent.name == "rp2b":
                continue
            if pattern.search(path.read_text(encoding="utf-8")):
                offenders.append(str(path.relative_to(ROOT)))
    assert not offenders


def test_division_by_zero_gives_ieee_values_instead_of_raising():
    @njit(cache=False)
    def ratio(a, b):
        return a / b

    assert ratio(1.0, 0.0) == np.inf
    assert ratio(-1.0, 0.0) == -np.inf
    assert np.isnan(ratio(0.0, 0.0))


def test_an_option_given_overrides_the_default():
    @njit(cache=False, error_model="python")
    def ratio(a, b):
        return a / b

    with pytest.raises(ZeroDivisionError):
        ratio(1.0, 0.0)


def test_divisions_round_as_numpy_does():
    """A loop of divisions and square roots (the kind the error model puts on vector instructions)
    gives NumPy's elementwise results bit for bit, zeros, subnormals and huge values among them."""
    @njit(cache=False)
    def kernel(a, b, out):
        for i in range(a.shape[0]):
            out[i] = (a[i] - b[i]) / b[i] + np.sqrt(abs(a[i])) / (b[i] * b[i])

    rng = np.random.default_rng(3)
    a = np.concatenate([rng.normal(size=997) * 10.0 ** rng.integers(-300, 300, 997),
                        [0.0, -0.0, 5e-324, 1e308]])
    b = np.concatenate([rng.normal(size=997), [1.0, -3.0, 7.0, 1e-300]])
    out = np.empty_like(a)
    kernel(a, b, out)
    with np.errstate(all="ignore"):
        want = (a - b) / b + np.sqrt(np.abs(a)) / (b * b)
    assert np.array_equal(out, want, equal_nan=True)
