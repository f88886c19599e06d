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
