"""Evaluate benchmark: ``python -m rp2b evaluate`` end to end against the kernel.

Writes P uniform random paths of one map (default 60,000 on M50, nd = the
map's waypoint count, in the map bounds) as a JSON list, as JSON Lines and
as an ``.npz`` archive, then times ``python -m rp2b evaluate FILE`` as a
subprocess, process start included, writing its output to a file. The
batch kernel (:meth:`rp2b.cost.CostModel.evaluate` on the whole (P, nd, 2)
array in one call) is timed in this process, in the same run, between the
subprocess rounds. The rate of each is the best of ``--rounds`` rounds (the
usual estimate on a shared machine, where load only ever slows a round
down), both in wall time and in CPU time (user + system of the child
process; of this process for the kernel). Before timing, the command's
output for each format is checked against the kernel's costs (largest
relative difference printed; the command scores with the same kernel, so 0).

Usage::

    python -m rp2b bench --suite evaluate
    python -m rp2b bench --suite evaluate --paths 20000 --map M37 --rounds 5
"""
from __future__ import annotations

import argparse
import csv
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rp2b.cost import CostModel
from rp2b.maps import MapError, get_map

__all__ = ["main", "write_inputs", "time_command", "time_kernel"]

FORMATS = ("json", "jsonl", "npz")


def random_paths(map_id: str, n: int, seed: int = 0) -> np.ndarray:
    m = get_map(map_id)
    b = m.bounds
    lo, hi = np.array([b.xmin, b.ymin]), np.array([b.xmax, b.ymax])
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, m.nd, 2))


def write_inputs(folder: Path, map_id: str, X: np.ndarray, formats=FORMATS) -> dict[str, Path]:
    """The paths as evaluate's input files, one per format."""
    files = {}
    entries = [{"map": map_id, "waypoints": w} for w in X.tolist()]
    if "json" in formats:
        files["json"] = folder / "paths.json"
        files["json"].write_text(json.dumps(entries))
    if "jsonl" in formats:
        files["jsonl"] = folder / "paths.jsonl"
        files["jsonl"].write_text("".join(json.dumps(e) + "\n" for e in entries))
    if "npz" in formats:
        files["npz"] = folder / "paths.npz"
        np.savez(files["npz"], map=map_id, waypoints=X)
    return files


def _child_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def time_command(path: Path, out: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of one ``python -m rp2b evaluate PATH > OUT``, process start included."""
    c0 = _child_cpu()
    t0 = time.perf_counter()
    with open(out, "wb") as f:
        r = subprocess.run([sys.executable, "-m", "rp2b", "evaluate", str(path)], stdout=f,
                           stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    cpu = _child_cpu() - c0
    if r.returncode != 0:
        raise RuntimeError(f"evaluate {path} failed ({r.returncode}): {r.stderr.decode(errors='replace')}")
    return wall, cpu


def time_kernel(cm: CostModel, X: np.ndarray) -> tuple[float, float]:
    """(wall, CPU) seconds of one kernel call on all of X."""
    c0, t0 = time.process_time(), time.perf_counter()
    cm.evaluate(X)
    return time.perf_counter() - t0, time.process_time() - c0


def read_costs(out: Path, fmt: str) -> np.ndarray:
    if fmt == "npz":
        with open(out, newline="") as f:
            return np.array([float(r["cost"]) for r in csv.DictReader(f)])
    return np.array([json.loads(line)["cost"] for line in out.read_text().splitlines()])


def _rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    if a.shape != b.shape:
        return float("inf")
    return float((np.abs(a - b) / np.maximum(np.abs(b), 1e-300)).max(initial=0.0))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="rp2b bench --suite evaluate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--map", default="M50", help="map of the random paths (default M50)")
    ap.add_argument("--paths", type=int, default=60000, help="paths per input file (default 60000)")
    ap.add_argument("--rounds", type=int, default=3, help="timing rounds; the best is reported (default 3)")
    ap.add_argument("--formats", nargs="+", choices=FORMATS, default=list(FORMATS),
                    help="input formats to time (default: json jsonl npz)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the random paths")
    a = ap.parse_args(argv)
    if a.paths < 1 or a.rounds < 1:
        ap.error("--paths and --rounds must be at least 1")
    try:
        m = get_map(a.map)
    except MapError as e:
        ap.error(str(e))
    X = random_paths(a.map, a.paths, a.seed)
    cm = CostModel(m)
    ref = cm.evaluate(X)[0]
    with tempfile.TemporaryDirectory(prefix="rp2b-bench-evaluate-") as tmp:
        folder = Path(tmp)
        files = write_inputs(folder, a.map, X, a.formats)
        sizes = {fmt: f.stat().st_size / 1e6 for fmt, f in files.items()}
        one = folder / "one.npz"
        np.savez(one, map=a.map, waypoints=X[:1])
        out = folder / "out.txt"
        agree = {}
        for fmt, f in files.items():  # also warms the file cache and numba's on-disk cache
            time_command(f, out)
            agree[fmt] = _rel_diff(read_costs(out, fmt), ref)
        times: dict[str, list[tuple[float, float]]] = {k: [] for k in [*files, "start", "kernel"]}
        for _ in range(a.rounds):
            times["start"].append(time_command(one, out))
            for fmt, f in files.items():
                times[fmt].append(time_command(f, out))
            times["kernel"].append(time_kernel(cm, X))
    best = {k: (min(w for w, _ in v), min(c for _, c in v)) for k, v in times.items()}
    kw, kc = best["kernel"]
    print(f"evaluate benchmark: {a.paths:,} uniform random paths on {a.map} (nd {m.nd}, ns 100), "
          f"best of {a.rounds} rounds; end to end = python -m rp2b evaluate FILE > OUT, process start included")
    head = (f"{'input':<30} {'MB':>6} {'wall s':>7} {'paths/s wall':>13} {'CPU s':>6} {'paths/s CPU':>12} "
            f"{'kernel/this CPU':>15} {'max rel diff':>12}")
    print(head)
    print("-" * len(head))
    sw, sc = best["start"]
    print(f"{'process start + 1 path (.npz)':<30} {'':>6} {sw:>7.3f} {'':>13} {sc:>6.3f} {'':>12} {'':>15} {'':>12}")
    for fmt, f in files.items():
        w, c = best[fmt]
        print(f"{'evaluate ' + f.suffix:<30} {sizes[fmt]:>6.1f} {w:>7.3f} {a.paths / w:>13,.0f} {c:>6.3f} "
              f"{a.paths / c:>12,.0f} {(a.paths / kc) / (a.paths / c):>15.1f} {agree[fmt]:>12.1e}")
    print(f"{'kernel, one call (in process)':<30} {'':>6} {kw:>7.3f} {a.paths / kw:>13,.0f} {kc:>6.3f} "
          f"{a.paths / kc:>12,.0f} {1.0:>15.1f} {'':>12}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
