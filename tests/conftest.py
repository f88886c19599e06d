import json
import os
from pathlib import Path

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

DATA = Path(__file__).parent / "data"


def many_obstacles_map(rng, obstacles: bool = True):
    """A 20 x 20 map of 150 random obstacles, circles and rectangles (more than 64: several words
    of the compiled broad phase's bit sets), drawn from ``rng``; with ``obstacles=False`` the same
    map without them (the obstacles are drawn either way, so ``rng`` advances alike)."""
    from rp2b.maps import Bounds, Circle, Map, Rectangle
    obst = []
    for i in range(150):
        c = tuple(rng.uniform(-9, 9, 2))
        obst.append(Circle(c, float(rng.uniform(0.1, 0.8))) if i % 3 else
                    Rectangle(c, float(rng.uniform(0.1, 2)), float(rng.uniform(0.1, 2))))
    return Map("T150", "maze", (-10.0, -10.0), (10.0, 10.0), tuple(obst) if obstacles else (),
               Bounds(-10, 10, -10, 10))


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


from rp2b.fingerprint import cpu_kind  # noqa: E402,F401  (the CPU kinds records are written for)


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
