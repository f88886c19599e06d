"""python -m rp2b evaluate: the formats, the batch scoring, and every bad input refused with its message."""
import csv
import io
import json
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rp2b.cli import main
from rp2b.cost import CostModel
from rp2b.maps import get_map


@dataclass
class Result:
    returncode: int
    stdout: bytes
    stderr: bytes


def _evaluate(*args, stdin: bytes | None = None) -> Result:
    """``python -m rp2b evaluate ARGS`` in this process (the kernels stay loaded), with its
    standard streams as bytes; the end-to-end subprocess runs are in the first tests."""
    streams = {k: io.TextIOWrapper(io.BytesIO(stdin if k == "stdin" and stdin else b""), encoding="utf-8")
               for k in ("stdin", "stdout", "stderr")}
    saved = {k: getattr(sys, k) for k in streams}
    try:
        for k, v in streams.items():
            setattr(sys, k, v)
        code = main(["evaluate", *args])
        for k in ("stdout", "stderr"):
            streams[k].flush()
        out, err = (streams[k].buffer.getvalue() for k in ("stdout", "stderr"))
    finally:
        for k, v in saved.items():
            setattr(sys, k, v)
    return Result(code, out, err)


def _entries():
    rng = np.random.default_rng(3)
    out = []
    for mid, ns, beta in [("M50", 100, 100), ("M22", 50, 10), ("M50", 100, 100), ("M2", 100, 100),
                          ("M22", 100, 100), ("M50", 30, 0)]:
        m = get_map(mid)
        b = m.bounds
        for nd in (m.nd, 0, 3):
            w = rng.uniform([b.xmin, b.ymin], [b.xmax, b.ymax], (nd, 2)).tolist()
            e = {"map": mid, "waypoints": w}
            if ns != 100:
                e["spline_points"] = ns
            if beta != 100:
                e["beta"] = beta
            out.append(e)
    out[1]["waypoints"] = [[1, 2]]  # integers are numbers too
    return out


def _expected(entries, violation_mode="sum"):
    rows = []
    for e in entries:
        s = CostModel(get_map(e["map"]), e.get("spline_points", 100), e.get("beta", 100),
                      violation_mode).score(e["waypoints"])
        rows.append({"map": e["map"], "cost": s.cost, "length": s.length, "violation": s.violation})
    return rows


def _jsonl(entries) -> bytes:
    return "".join(json.dumps(e) + "\n" for e in entries).encode()


def test_json_and_json_lines_score_every_entry_in_order_as_the_cost_model_does(tmp_path):
    entries = _entries()
    expected = _expected(entries)
    (tmp_path / "in.json").write_text(json.dumps(entries))
    (tmp_path / "in.jsonl").write_bytes(_jsonl(entries).replace(b"\n", b"\n\n", 2))  # blank lines are skipped
    for args, stdin in [(["in.json"], None), (["in.jsonl"], None), (["-"], json.dumps(entries).encode()),
                        (["-"], _jsonl(entries)), (["--format", "jsonl", "-"], _jsonl(entries))]:
        r = subprocess.run([sys.executable, "-m", "rp2b", "evaluate", *args], input=stdin, capture_output=True,
                           cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        lines = r.stdout.decode().splitlines()
        rows = [json.loads(line) for line in lines]
        assert rows == expected  # exact: the same kernel, scored in groups
        assert all(list(row) == ["map", "cost", "length", "violation"] for row in rows)
        assert lines[0].startswith('{"map": "M50", "cost": ')
    mean = _evaluate("--violation-mode", "mean", str(tmp_path / "in.json"))
    assert [json.loads(line) for line in mean.stdout.decode().splitlines()] == _expected(entries, "mean")


def _table(text: str):
    rows = list(csv.DictReader(io.StringIO(text)))
    return [{"map": r["map"], "cost": float(r["cost"]), "length": float(r["length"]),
             "violation": float(r["violation"])} for r in rows], rows


def test_npz_and_npy_give_a_table_scored_in_one_batch(tmp_path):
    m = get_map("M37")
    b = m.bounds
    X = np.random.default_rng(8).uniform([b.xmin, b.ymin], [b.xmax, b.ymax], (57, m.nd, 2))
    c, L, v = CostModel(m, 60, 5.0).evaluate(X)
    np.savez(tmp_path / "p.npz", map="M37", waypoints=X, spline_points=60, beta=5.0)
    np.save(tmp_path / "p.npy", X)
    runs = [_evaluate(str(tmp_path / "p.npz")),
            _evaluate("-", stdin=(tmp_path / "p.npz").read_bytes()),
            _evaluate("--map", "M37", str(tmp_path / "p.npz"))]
    for r in runs:
        assert r.returncode == 0, r.stderr
        text = r.stdout.decode()
        assert text.splitlines()[0] == "index,map,cost,length,violation"
        rows, raw = _table(text)
        assert [int(x["index"]) for x in raw] == list(range(57)) and {x["map"] for x in rows} == {"M37"}
        np.testing.assert_array_equal([x["cost"] for x in rows], c)
        np.testing.assert_array_equal([x["length"] for x in rows], L)
        np.testing.assert_array_equal([x["violation"] for x in rows], v)
    r = _evaluate("--map", "M37", str(tmp_path / "p.npy"))
    assert r.returncode == 0, r.stderr
    rows, _ = _table(r.stdout.decode())
    np.testing.assert_array_equal([x["cost"] for x in rows], CostModel(m).evaluate(X)[0])
    r = _evaluate("--map", "M37", "--format", "npy", "-", stdin=(tmp_path / "p.npy").read_bytes())
    assert r.returncode == 0 and len(r.stdout.decode().splitlines()) == 58


def _bad_json(tmp_path, text: str, *args, name="in.json"):
    f = tmp_path / name
    f.write_text(text)
    r = _evaluate(*args, str(f))
    return r.returncode, r.stdout.decode(), r.stderr.decode()


@pytest.mark.parametrize("waypoints, pattern", [
    ("[[1e308, 1e308]]", r"entry 1: the cost and length of this path is not finite.*--clip"),
    ("[[NaN, 0]]", r"entry 1, field 'waypoints': point 0 has the non-finite coordinate nan"),
    ("[[0, 0], [Infinity, 0]]", r"entry 1, field 'waypoints': point 1 has the non-finite coordinate inf"),
    ("[[1e400, 0]]", r"entry 1, field 'waypoints': point 0 has the non-finite coordinate inf"),
    ("[[true, 0]]", r"entry 1, field 'waypoints': expected a list of \[x, y\] number pairs.*point 0 holds True"),
    ('[["1.5", 0]]', r"entry 1, field 'waypoints': .*point 0 holds '1.5'"),
    ("[[null, 0]]", r"entry 1, field 'waypoints': .*point 0 holds None"),
    ("[[1, 2, 3]]", r"entry 1, field 'waypoints': .*point 0 is \[1, 2, 3\]"),
    ("[[[1, 2], 3]]", r"entry 1, field 'waypoints': .*point 0 holds \[1, 2\]"),
    ('"none"', r"entry 1, field 'waypoints': expected a list of \[x, y\] number pairs \(may be empty\), got str"),
])
def test_bad_coordinates_are_refused_naming_the_entry_and_nothing_is_written(tmp_path, waypoints, pattern):
    text = '[{"map": "M1", "waypoints": [[0, 0]]}, {"map": "M1", "waypoints": %s}]' % waypoints
    code, out, err = _bad_json(tmp_path, text)
    assert code == 2 and out == ""
    assert re.search(pattern, err), err
    assert "in.json" in err
    # the same entry in a JSON Lines file is named by its line
    lines = '{"map": "M1", "waypoints": [[0, 0]]}\n{"map": "M1", "waypoints": %s}\n' % waypoints
    code, out, err = _bad_json(tmp_path, lines, name="in.jsonl")
    assert code == 2 and out == ""
    assert re.search(pattern.replace("entry 1", "line 2"), err), err


def test_clip_scores_the_coordinates_clipped_to_the_map_bounds(tmp_path):
    entries = [{"map": "M22", "waypoints": [[1e308, -1e308], [3, 4]]}, {"map": "M22", "waypoints": [[50, 2], [3, 4]]}]
    (tmp_path / "in.json").write_text(json.dumps(entries))
    assert _evaluate(str(tmp_path / "in.json")).returncode == 2
    r = _evaluate("--clip", str(tmp_path / "in.json"))
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in r.stdout.decode().splitlines()]
    b = get_map("M22").bounds
    cm = CostModel(get_map("M22"))
    assert rows[0]["cost"] == cm.score([[b.xmax, b.ymin], [3, 4]]).cost
    assert rows[1]["cost"] == cm.score([[b.xmax, 2], [3, 4]]).cost
    assert "NaN" not in r.stdout.decode() and all(np.isfinite(list(row.values())[1:]).all() for row in rows)


def test_a_non_finite_result_from_a_huge_beta_is_refused(tmp_path):
    code, out, err = _bad_json(tmp_path, '[{"map": "M2", "waypoints": [[2, 3]], "beta": 1.7e308}]')
    assert code == 2 and out == "" and "entry 0: the cost of this path is not finite" in err


@pytest.mark.parametrize("line, pattern", [
    ('{"map": "M1", "waypoints": [[0, 0]]', r"in.jsonl, line 2: malformed JSON at column \d+"),
    ('[1, 2]', r"in.jsonl, line 2: expected an object with 'map' and 'waypoints'"),
    ('{"map": "M1", "waypoints": [], "beta": -2}', r"in.jsonl, line 2, field 'beta': expected a non-negative"),
    ('{"map": 7, "waypoints": []}', r"in.jsonl, line 2, field 'map': expected a map id \(a string\), got 7"),
    ('{"map": "M1", "waypoints": [], "spline_points": true}', r"line 2, field 'spline_points': expected an integer"),
])
def test_bad_json_lines_are_named_by_line(tmp_path, line, pattern):
    code, out, err = _bad_json(tmp_path, '{"map": "M1", "waypoints": []}\n' + line + "\n", name="in.jsonl")
    assert code == 2 and out == ""
    assert re.search(pattern, err), err


def _npz(tmp_path, **arrays):
    f = tmp_path / "in.npz"
    np.savez(f, **arrays)
    return f


@pytest.mark.parametrize("arrays, args, pattern", [
    ({"map": "M1", "waypoints": np.array([[[0.0, 0.0]], [[np.nan, 1.0]]])}, [],
     r"in.npz, waypoints\[1\]: point 0 has the non-finite coordinate nan"),
    ({"map": "M1", "waypoints": np.array([[[0.0, 0.0]], [[1.0, np.inf]]])}, [],
     r"waypoints\[1\]: point 0 has the non-finite coordinate inf"),
    ({"map": "M1", "waypoints": np.array([[[1e308, 1e308]]])}, [], r"waypoints\[0\]: the cost and length .*not finite"),
    ({"map": "M1", "waypoints": np.zeros((3, 2))}, [], r"field 'waypoints': expected a \(P, nd, 2\) array .*\(3, 2\)"),
    ({"map": "M1", "waypoints": np.zeros((3, 1, 2), bool)}, [], r"field 'waypoints': expected .* of bool"),
    ({"map": "M1"}, [], r"in.npz, field 'waypoints': missing required field"),
    ({"waypoints": np.zeros((3, 1, 2))}, [], r"in.npz, field 'map': missing required field \(or give --map\)"),
    ({"map": "M99", "waypoints": np.zeros((3, 1, 2))}, [], r"in.npz, field 'map': unknown map 'M99'"),
    ({"map": "M1", "waypoints": np.zeros((3, 1, 2))}, ["--map", "M2"], r"the file names 'M1' but --map gives 'M2'"),
    ({"map": "M1", "waypoints": np.zeros((3, 1, 2)), "colour": 1}, [], r"unknown field\(s\) colour"),
    ({"map": "M1", "waypoints": np.zeros((3, 1, 2)), "spline_points": 1}, [], r"'spline_points': expected an integer"),
    ({"map": "M1", "waypoints": np.zeros((3, 1, 2)), "beta": -1.0}, [], r"'beta': expected a non-negative number"),
    ({"map": np.array(["M1", "M2"]), "waypoints": np.zeros((3, 1, 2))}, [], r"'map': expected a single value"),
    ({"map": "M1", "waypoints": np.array([[[object(), 1]]], dtype=object)}, [], r"without pickled objects"),
])
def test_bad_arrays_are_refused_with_the_field(tmp_path, arrays, args, pattern):
    r = _evaluate(*args, str(_npz(tmp_path, **arrays)))
    assert r.returncode == 2 and r.stdout == b""
    assert re.search(pattern, r.stderr.decode()), r.stderr.decode()


def test_npy_needs_a_map_and_json_refuses_one(tmp_path, capsys):
    np.save(tmp_path / "p.npy", np.zeros((2, 1, 2)))
    assert main(["evaluate", str(tmp_path / "p.npy")]) == 2
    assert "a .npy file holds only the waypoints; give the map with --map" in capsys.readouterr().err
    (tmp_path / "in.json").write_text('[{"map": "M1", "waypoints": []}]')
    assert main(["evaluate", "--map", "M1", str(tmp_path / "in.json")]) == 2
    assert "--map applies to .npz/.npy input" in capsys.readouterr().err
    (tmp_path / "bad.npz").write_bytes(b"PK\x03\x04 not really a zip")
    assert main(["evaluate", str(tmp_path / "bad.npz")]) == 2
    assert "bad.npz: not a readable .npz file" in capsys.readouterr().err


def test_an_entry_of_zero_paths_gives_empty_output(tmp_path):
    (tmp_path / "in.json").write_text("[]")
    r = _evaluate(str(tmp_path / "in.json"))
    assert r.returncode == 0 and r.stdout == b""
    np.savez(tmp_path / "e.npz", map="M1", waypoints=np.zeros((0, 1, 2)))
    r = _evaluate(str(tmp_path / "e.npz"))
    assert r.returncode == 0 and r.stdout.decode() == "index,map,cost,length,violation\n"


def test_a_json_file_holding_one_object_points_to_json_lines(tmp_path):
    code, out, err = _bad_json(tmp_path, '{"map": "M1", "waypoints": []}')
    assert code == 2 and out == ""
    assert "expected a JSON list of entries, got dict (one entry per line is JSON Lines" in err
    r = _evaluate("-", stdin=b'{"map": "M1", "waypoints": []}\n')  # standard input: sniffed as JSON Lines
    assert r.returncode == 0 and json.loads(r.stdout)["map"] == "M1"


def test_clip_applies_to_arrays_too(tmp_path):
    X = np.array([[[1e308, 2.0]], [[0.5, -3e300]]])
    f = _npz(tmp_path, map="M3", waypoints=X)
    assert _evaluate(str(f)).returncode == 2
    r = _evaluate("--clip", str(f))
    assert r.returncode == 0, r.stderr
    rows, _ = _table(r.stdout.decode())
    b = get_map("M3").bounds
    expected = CostModel(get_map("M3")).evaluate(np.array([[[b.xmax, 2.0]], [[0.5, b.ymin]]]))[0]
    np.testing.assert_array_equal([x["cost"] for x in rows], expected)


def test_the_evaluate_benchmark_runs_and_checks_the_output_against_the_kernel(capsys):
    from rp2b.cli import main as cli_main
    assert cli_main(["bench", "--suite", "evaluate", "--paths", "40", "--rounds", "1", "--map", "M3",
                     "--formats", "json", "npz"]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[1]: line.split() for line in out.splitlines() if line.startswith("evaluate .")}
    assert set(rows) == {".json", ".npz"}
    assert all(float(r[-1]) == 0.0 for r in rows.values())  # the command's costs are the kernel's
    assert "kernel, one call (in process)" in out and "process start + 1 path" in out


def test_the_table_writes_every_map_id_and_number_as_the_row_by_row_form():
    from rp2b.evaluate import TABLE_HEADER, _numbers, format_table
    rng = np.random.default_rng(5)
    n = 40
    cost = rng.uniform(0, 100, n)
    length = rng.uniform(0, 30, n)
    viol = np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0, 1e-5, n))
    cost[:4] = [1e16, 1e-7, 5e-324, 0.0]
    # plain ids take the one-call path; a comma, a quote or a bracket the row-by-row one
    for ids in (["M50"], ["M1", "U 2", "Ü3", "x.y-z_1"], ["a,b", "M1"], ['q"x'], ["[M]"], ["M1", "tab\tid"]):
        map_of = np.empty(n, dtype=object)
        map_of[:] = [ids[i % len(ids)] for i in range(n)]
        csv_id = {m: json.dumps(m) if any(ch in m for ch in ',"\n') else m for m in ids}
        rows = [f"{i},{csv_id[m]},{c.decode()},{L.decode()},{v.decode()}\n" for i, (m, c, L, v) in
                enumerate(zip(map_of.tolist(), _numbers(cost), _numbers(length), _numbers(viol)))]
        assert format_table(map_of, cost, length, viol) == (TABLE_HEADER + "\n" + "".join(rows)).encode()
    empty = np.empty(0)
    assert format_table(np.empty(0, dtype=object), empty, empty, empty) == (TABLE_HEADER + "\n").encode()


def _probe_script(tmp_path, body: str) -> subprocess.CompletedProcess:
    f = tmp_path / "probe.py"
    f.write_text(body)
    return subprocess.run([sys.executable, str(f)], capture_output=True, text=True)


def test_the_blas_probe_is_skipped_and_scipy_stays_importable(tmp_path):
    m = get_map("M22")
    b = m.bounds
    X = np.random.default_rng(2).uniform([b.xmin, b.ymin], [b.xmax, b.ymax], (25, m.nd, 2))
    np.save(tmp_path / "X.npy", X)
    r = _probe_script(tmp_path, f"""
import json, sys
import numpy as np
from rp2b.numba_start import skip_blas_probe
from rp2b.cost import CostModel
from rp2b.maps import get_map
finders = list(sys.meta_path)
with skip_blas_probe():
    c, L, v = CostModel(get_map("M22")).evaluate(np.load({str(tmp_path / "X.npy")!r}))
assert sys.meta_path == finders
loaded = "scipy.linalg" in sys.modules
import scipy.linalg
print(json.dumps({{"loaded": loaded, "cost": c.tolist(), "length": L.tolist(), "violation": v.tolist()}}))
""")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["loaded"] is False
    c, L, v = CostModel(m).evaluate(X)
    assert (out["cost"], out["length"], out["violation"]) == (c.tolist(), L.tolist(), v.tolist())


def test_evaluate_imports_only_what_it_needs(tmp_path):
    np.savez(tmp_path / "p.npz", map="M3", waypoints=np.zeros((2, get_map("M3").nd, 2)))
    # python -m rp2b evaluate, reporting the modules it holds when it exits
    r = _probe_script(tmp_path, f"""
import json, os, runpy, sys
exit_now = os._exit
def report(status):
    sys.stderr.write(json.dumps(sorted(sys.modules)))
    sys.stderr.flush()
    exit_now(status)
os._exit = report
sys.argv = ["rp2b", "evaluate", {str(tmp_path / "p.npz")!r}]
runpy.run_module("rp2b", run_name="__main__", alter_sys=True)
""")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0] == "index,map,cost,length,violation" and len(r.stdout.splitlines()) == 3
    imported = set(json.loads(r.stderr))
    assert {"numba", "rp2b.kernels", "rp2b.evaluate"} <= imported
    for heavy in ("pandas", "matplotlib", "torch", "pyarrow", "jsonschema", "scipy.linalg", "scipy.interpolate",
                  "rp2b.registry", "rp2b.runner", "rp2b.grid", "planners", "baselines"):
        assert not any(name == heavy or name.startswith(heavy + ".") for name in imported), heavy


def test_the_command_flushes_its_streams_before_it_exits(tmp_path):
    m = get_map("M50")
    b = m.bounds
    X = np.random.default_rng(4).uniform([b.xmin, b.ymin], [b.xmax, b.ymax], (3000, m.nd, 2))
    np.savez(tmp_path / "p.npz", map="M50", waypoints=X)
    r = subprocess.run([sys.executable, "-m", "rp2b", "evaluate", str(tmp_path / "p.npz")], capture_output=True)
    assert r.returncode == 0, r.stderr
    rows, _ = _table(r.stdout.decode())
    np.testing.assert_array_equal([x["cost"] for x in rows], CostModel(m).evaluate(X)[0])
    (tmp_path / "bad.json").write_text('[{"map": "M99", "waypoints": []}]')
    r = subprocess.run([sys.executable, "-m", "rp2b", "evaluate", str(tmp_path / "bad.json")], capture_output=True,
                       text=True)
    assert r.returncode == 2 and r.stdout == ""
    assert re.search(r"bad.json, entry 0, field 'map': unknown map 'M99'", r.stderr)


def test_the_rl_benchmark_takes_the_median_of_repeated_runs(tmp_path, capsys):
    """``bench --suite rl --repeat K``: every planner runs K times per map, its row is its median
    run (the lower of an even count) and the ratios are against MODE's median on the same map."""
    import json
    from benchmarks.rl import main as bench_main
    out = tmp_path / "rl.json"
    assert bench_main(["--maps", "M1", "M2", "--budget-scale", "0.004", "--repeat", "2",
                       "--json", str(out)]) == 0
    rows = json.loads(out.read_text())
    assert sorted((r["map"], r["planner"]) for r in rows) == sorted(
        (m, p) for m in ("M1", "M2") for p in ("MODE", "QSMODE", "DQSMODE"))
    for r in rows:
        assert len(r["walls"]) == 2 and r["wall"] == min(r["walls"])
        base = next(b for b in rows if b["map"] == r["map"] and b["planner"] == "MODE")
        assert r["ratio"] == r["wall"] / base["wall"]
    assert "median of 2 runs" in capsys.readouterr().out


def test_the_per_evaluation_benchmark_sums_whole_runs_over_the_maps(capsys):
    """``bench --suite per_evaluation``: one full-budget run per map and planner, the evaluations
    summed (each run uses its map's whole budget), the last planner the ratio's baseline."""
    from rp2b.cli import main as cli_main
    from rp2b.maps import get_map
    from rp2b.problem import Problem
    assert cli_main(["bench", "--suite", "per_evaluation", "--planners", "DE,GA", "--maps", "M1,M2"]) == 0
    out = capsys.readouterr().out
    rows = {ln.split()[0]: ln.split() for ln in out.splitlines() if ln.split()[:1] in (["DE"], ["GA"])}
    budget = sum(Problem.for_map(get_map(m)).max_fes for m in ("M1", "M2"))
    assert int(rows["DE"][1]) == int(rows["GA"][1]) == budget
    assert float(rows["GA"][-1]) == 1.0 and float(rows["DE"][-1]) > 0
    assert "against GA's" in out



def test_the_compiled_share_benchmark_finds_the_kernels_of_a_run(capsys):
    """``bench --suite compiled_share``: the compiled kernels' seconds come from a timed repeat of
    the same full-budget runs (checked to give the same records); the scoring kernel is among them,
    they are part of the CPU time, and the wrappers are gone afterwards."""
    from benchmarks.compiled_share import compiled_share, kernels, timed_kernels
    from rp2b.cli import main as cli_main
    from rp2b.maps import get_map
    from rp2b.problem import Problem
    import rp2b.kernels  # noqa: F401  (the scoring kernel's module, loaded)
    before = {(id(mod), attr): fn for mod, attr, fn, _ in kernels()}
    assert "rp2b.kernels.batch_spline_eval_bp" in {name for *_, name in kernels()}
    assert "scipy.optimize._slsqp_py.slsqp" in {name for *_, name in kernels()}
    r = compiled_share("MODE", ["M1", "M2"])
    assert r["fes"] == sum(Problem.for_map(get_map(m)).max_fes for m in ("M1", "M2"))
    assert "rp2b.kernels.batch_spline_eval_bp" in r["by_name"]
    assert 0 < r["kernels"] < r["cpu"] and r["kernels"] == pytest.approx(sum(r["by_name"].values()))
    after = {(id(mod), attr): fn for mod, attr, fn, _ in kernels()}
    assert all(after[k] is fn for k, fn in before.items())          # every wrapper removed again
    with timed_kernels() as tk:
        import rp2b.kernels as K
        assert K.batch_spline_eval_bp is not before[(id(K), "batch_spline_eval_bp")]
    assert tk.seconds["rp2b.kernels.batch_spline_eval_bp"] == 0.0
    assert cli_main(["bench", "--suite", "compiled_share", "--planners", "DE", "--maps", "M1"]) == 0
    out = capsys.readouterr().out
    row = next(ln.split() for ln in out.splitlines() if ln.startswith("DE "))
    share = float(row[4].rstrip("%")) / 100
    assert 0 < share < 1 and float(row[-1].rstrip("x")) == pytest.approx(1 / share, rel=0.02)
    assert "batch_spline_eval_bp" in out


def test_the_phase_breakdown_splits_a_run_into_its_methods_own_python_time(capsys):
    """``compiled_share --phases``: each method's own time is its time less that of the methods and
    kernels it calls, so the own times and the kernels' add up to the runs' CPU time; the problem's
    bookkeeping and the planner's generation are among them; the classes are restored afterwards."""
    from benchmarks.compiled_share import python_phases, timed_phases
    from rp2b.cli import main as cli_main
    from rp2b.problem import Problem
    plain = Problem.evaluate
    r = python_phases("DE", ["M1", "M2"])
    assert Problem.evaluate is plain
    # a map problem scores and records a batch in one compiled call (Problem._score_and_record)
    assert {"Problem.evaluate", "Problem._score_and_record", "DE.ask", "DE.tell"} <= set(r["own"])
    assert r["calls"]["Problem.evaluate"] >= r["calls"]["DE.tell"] >= r["iterations"] > 0
    assert all(v >= 0 for v in r["own"].values()) and r["kernels"] > 0
    # the own times and the kernels' are the runs' time (less the runner's work outside the methods)
    assert sum(r["own"].values()) + r["kernels"] <= r["cpu"] * 1.001
    assert sum(r["own"].values()) + r["kernels"] > 0.5 * r["cpu"]
    with timed_phases() as tp:
        Problem.from_function(lambda X: X.sum(axis=1), [0.0], [1.0], 5).evaluate([[0.5]])
    assert tp.calls["Problem.evaluate"] == 1 and tp.calls["Problem._record"] == 1
    assert tp.own("Problem.evaluate") <= tp.inclusive["Problem.evaluate"]
    assert cli_main(["bench", "--suite", "compiled_share", "--planners", "DE", "--maps", "M1", "--phases", "3"]) == 0
    out = capsys.readouterr().out
    assert "DE: where the Python layer is" in out and "DE.ask" in out


def _copy_of_the_code(dest):
    import shutil
    root = Path(__file__).resolve().parents[1]
    for d in ("rp2b", "planners", "baselines", "benchmarks"):
        shutil.copytree(root / d, dest / d, ignore=shutil.ignore_patterns("*.pyc"))
    return dest


def test_the_lockstep_benchmark_runs_two_checkouts_side_by_side(tmp_path):
    """``bench --suite lockstep``: the same code on both sides gives identical results; a
    baseline whose planner differs is caught (exit 1); a folder that is no checkout is refused."""
    from benchmarks.lockstep import lockstep, main as lockstep_main
    base = _copy_of_the_code(tmp_path / "base")
    lines = []
    r = lockstep(base, ["DE"], ["M1", "M2"], budget_scale=0.1, log=lines.append)
    assert r["DE"]["identical"] and r["DE"]["runs"] == 2
    assert r["DE"]["here"] > 0 and r["DE"]["baseline"] > 0 and r["DE"]["ratio"] > 0
    assert lines[0].startswith("DE") and "results identical" in lines[0]
    de = base / "baselines" / "metaheuristics" / "de.py"
    text = de.read_text()
    assert '"F": 0.5,' in text
    de.write_text(text.replace('"F": 0.5,', '"F": 0.6,'))     # another differential weight
    assert lockstep_main(["--baseline", str(base), "--planners", "DE", "--maps", "M1",
                          "--budget-scale", "0.1"]) == 1
    assert lockstep_main(["--baseline", str(tmp_path), "--planners", "DE", "--maps", "M1"]) == 2


def test_lockstep_runs_the_baseline_on_the_interpreter_it_is_given(tmp_path):
    """``--baseline-python``: the baseline's worker is started with that interpreter (here a wrapper
    that leaves a mark, then runs this one), this checkout's with this one; a missing interpreter is
    refused (exit 2)."""
    import os
    from benchmarks.lockstep import lockstep, main as lockstep_main
    base = _copy_of_the_code(tmp_path / "base")
    mark = tmp_path / "started"
    wrapper = tmp_path / "python-wrapper"
    wrapper.write_text(f"#!/bin/sh\necho baseline >> '{mark}'\nexec '{sys.executable}' \"$@\"\n")
    os.chmod(wrapper, 0o755)
    r = lockstep(base, ["DE"], ["M1"], budget_scale=0.05, baseline_python=str(wrapper), log=lambda line: None)
    assert r["DE"]["identical"] and r["DE"]["runs"] == 1
    assert mark.read_text() == "baseline\n"          # one worker, the baseline's, went through it
    assert lockstep_main(["--baseline", str(base), "--planners", "DE", "--maps", "M1",
                          "--baseline-python", str(tmp_path / "no-such-python")]) == 2


def test_lockstep_swaps_the_workers_cpus_from_one_run_to_the_next():
    import os
    import subprocess
    from benchmarks.lockstep import _pin
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if len(cpus) < 2:
        pytest.skip("one CPU: the scheduler places the workers")
    a, b = (subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"]) for _ in range(2))
    try:
        for i in range(3):
            _pin(a, b, i)
            want = (cpus[0], cpus[1]) if i % 2 == 0 else (cpus[1], cpus[0])
            assert (os.sched_getaffinity(a.pid), os.sched_getaffinity(b.pid)) == ({want[0]}, {want[1]})
    finally:
        for w in (a, b):
            w.kill()
            w.wait()


def test_the_compiled_share_floor_uses_the_named_table_and_scales_only_the_measured_planners(tmp_path):
    """``compiled_share --experiment``: the estimate today is the table's, and the floor scales each
    measured planner's rows by its kernels' share and no other row; the table and its CPU kind are
    printed (by default the table of this machine's kind, since the shares are measured here)."""
    from benchmarks.compiled_share import experiment_floor
    from rp2b.estimate import estimate, load_experiment, times_for
    from rp2b.fingerprint import cpu_kind
    exp, err = load_experiment("config/smoke.yaml")
    assert not err
    planners = sorted({j.planner for j in exp.jobs})
    maps = sorted({m for j in exp.jobs for m in j.maps})
    rows = [(p, m, 1000.0 * (1 + i)) for i, p in enumerate(planners) for m in maps]
    table = tmp_path / "run_times.test-kind.csv"
    table.write_text("# cpu_kind: test-kind\nplanner,map,seconds\n"
                     + "".join(f"{p},{m},{s}\n" for p, m, s in rows))
    times = pd.DataFrame(rows, columns=["planner", "map", "seconds"])
    now = estimate(exp, times, startup_s=0.0)
    half = times.assign(seconds=times["seconds"].where(times["planner"] != "DE", times["seconds"] / 2))
    floor = estimate(exp, half, startup_s=0.0)
    assert floor.cpu_s < now.cpu_s
    out = experiment_floor("config/smoke.yaml", {"DE": 0.5}, 2, str(table))
    assert "timed on test-kind" in out and f"this machine: {cpu_kind()}" in out and table.name in out
    today = float(re.search(r"today:\s+([\d.]+) CPU h", out).group(1))
    kernels_only = float(re.search(r"at their kernels' time:\s+([\d.]+) CPU h", out).group(1))
    assert today == pytest.approx(now.cpu_s / 3600, abs=0.006)
    assert kernels_only == pytest.approx(floor.cpu_s / 3600, abs=0.006) and kernels_only < today - 0.01
    default = experiment_floor("config/smoke.yaml", {"DE": 0.5}, 2)
    assert times_for(cpu_kind()).name in default
