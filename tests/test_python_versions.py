"""Seeded records do not depend on the Python version: a fixed sample of runs covering every planner
family, made here and by a second interpreter with the project installed (RP2B_OTHER_PYTHON, e.g.
a Python 3.13 set-up of the same commit; .ci/run sets it), compared field by field, timing aside.

Skipped, saying why, where no second interpreter is given."""
import json
import os
import subprocess
import sys

import pytest

from rp2b.registry import get_planner
from rp2b.runner import run

OTHER = os.environ.get("RP2B_OTHER_PYTHON", "")

#: (planner, map, seed, budget scale): every family, the compiled kernels, OMPL's sampling, the RL part
SAMPLE = [("DE", "M14", 1, 0.02), ("GA", "M3", 2, 0.02), ("CMAES", "M22", 3, 0.02), ("CMAES-cma", "M5", 4, 0.02),
          ("HHO", "M41", 5, 0.02), ("IMODEII", "M45", 6, 0.02), ("MODE", "M22", 7, 0.02),
          ("QSMODE", "M30", 8, 0.02), ("DQSMODE", "M16", 9, 0.02), ("QSMODE-literal", "M3", 10, 0.02),
          ("A*", "M22", 11, 1.0), ("Dijkstra", "M14", 12, 1.0), ("RRT", "M22", 13, 1.0), ("RRT*", "M3", 14, 1.0),
          ("APF", "M8", 15, 1.0), ("DWA", "M3", 16, 1.0)]

#: Planners whose records differ between Python 3.11 and 3.12+, and why.
KNOWN = {"CMAES-cma": "the cma package adds floats with the built-in sum(), which Python 3.12 made "
                      "compensated (Neumaier) summation: the last bits of cma's updates differ, and the run "
                      "diverges from there; the default CMAES (compiled) is bit-identical"}

CHILD = r"""
import json, sys
from rp2b.runner import run
out = []
for planner, m, seed, scale in json.loads(sys.argv[1]):
    d = run(planner, m, seed, budget_scale=scale).comparable()
    d.pop("versions", None)
    out.append(d)
print(json.dumps({"python": "%d.%d" % sys.version_info[:2], "records": out}))
"""


def _here() -> list[dict]:
    out = []
    for planner, m, seed, scale in SAMPLE:
        d = run(planner, m, seed, budget_scale=scale).comparable()
        d.pop("versions", None)
        out.append(d)
    return json.loads(json.dumps(out))      # the same JSON round trip as the child's


@pytest.mark.skipif(not OTHER, reason="no second interpreter: set RP2B_OTHER_PYTHON to another Python's "
                                      "venv python with the project installed (.ci/run does, with 3.13)")
def test_seeded_records_are_bit_identical_on_another_python():
    assert all(get_planner(p) for p, *_ in SAMPLE)
    r = subprocess.run([OTHER, "-c", CHILD, json.dumps(SAMPLE)], capture_output=True, text=True,
                       env={**os.environ, "OMP_NUM_THREADS": "1"}, timeout=1200)
    assert r.returncode == 0, r.stderr[-2000:]
    theirs = json.loads(r.stdout.strip().splitlines()[-1])
    here = "%d.%d" % sys.version_info[:2]
    assert theirs["python"] != here, f"RP2B_OTHER_PYTHON runs Python {here} too"
    ours = _here()
    differ = [p for (p, *_), a, b in zip(SAMPLE, ours, theirs["records"]) if a != b]
    expected = set(KNOWN) if {here, theirs["python"]} & {"3.12", "3.13"} and "3.11" in {here, theirs["python"]} \
        else set()
    assert set(differ) == expected, (f"Python {here} against {theirs['python']}: {differ} differ "
                                     f"(expected only {sorted(expected)}: {KNOWN})")
