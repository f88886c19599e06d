import json
import os
from pathlib import Path

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def cost_vectors():
    return json.loads((DATA / "cost_vectors.json").read_text())["vectors"]


#: torch is installed except where set-up left it out (RP2B_NO_TORCH=1, scripts/setup.sh): only the
#: literal DQSMODE's network needs it, and its tests are skipped there.
try:
    import torch  # noqa: F401
    HAVE_TORCH = True
except ImportError:
    HAVE_TORCH = False
NO_TORCH = "torch is not installed (RP2B_NO_TORCH=1 set-up): DQSMODE-literal's network needs it"
needs_torch = pytest.mark.skipif(not HAVE_TORCH, reason=NO_TORCH)


def cpu_kind() -> str:
    """"x86-64-v4" on a CPU with AVX-512 (the one the first records were written on), "x86-64-v3"
    on one with AVX2 but not AVX-512, else "other". numpy's and OpenBLAS's SIMD code paths, torch's
    CPU kernels and the vectorised math of the compiled kernels round differently between these
    kinds, and a search carries a last-bit difference on, so a seeded run is bit-identical on one
    kind of CPU, not across kinds (docs/architecture.md)."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as f
    except ImportError:  # pragma: no cover
        return "other"
    if f.get("AVX512F") and f.get("AVX512_SKX"):
        return "x86-64-v4"
    if f.get("AVX2") and f.get("FMA3"):
        return "x86-64-v3"
    return "other"


def records_file(name: str) -> Path:
    """tests/data/<name>.json, written on an x86-64-v4 CPU, or its counterpart for this kind of CPU,
    tests/data/<name>.<kind>.json, written by the same code there (tests/data/README.md); the test
    is skipped, saying why, where neither matches this CPU."""
    kind = cpu_kind()
    own = DATA / f"{name}.{kind}.json"
    if own.exists():
        return own
    base = DATA / f"{name}.json"
    if kind == "x86-64-v4" and base.exists():
        return base
    pytest.skip(f"{name}: records exist for {', '.join(sorted(p.name for p in DATA.glob(name + '*.json')))} "
                f"only, and this CPU is {kind}: seeded runs are bit-identical on one kind of CPU, not across kinds")
