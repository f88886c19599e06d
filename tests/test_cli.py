"""The command line of the core: maps, show, gallery, evaluate, run."""
import json
import subprocess
import sys

import pytest

from rp2b.cli import main


def test_maps_listing(capsys):
    assert main(["maps"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 51
    assert lines[-1].split() == ["M50", "maze", "20", "20", "200000"]


def test_show_and_gallery(tmp_path, capsys):
    p = tmp_path / "path.json"
    p.write_text(json.dumps({"waypoints": [[-6.5, 0.0]]}))
    assert main(["show", "M1", "--out", str(tmp_path / "m1.png"), "--path", str(p)]) == 0
    assert main(["gallery", "--out", str(tmp_path / "all.png")]) == 0
    for f in ("m1.png", "all.png"):
        data = (tmp_path / f).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000


def test_evaluate_from_stdin():
    entries = [{"map": "M1", "waypoints": [[-6.5, 0]]},
               {"map": "M22", "waypoints": [[1, 2], [3, 4]], "spline_points": 50, "beta": 10},
               {"map": "M2", "waypoints": []}]
    r = subprocess.run([sys.executable, "-m", "rp2b", "evaluate", "-"], input=json.dumps(entries),
                       capture_output=True, text=True, check=True)
    rows = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(rows) == 3 and set(rows[0]) == {"map", "cost", "length", "violation"}
    assert rows[0]["cost"] == pytest.approx(20.02498439450077, rel=1e-12)
    assert rows[2]["violation"] > 0  # the straight line M2 start -> goal crosses the circle


@pytest.mark.parametrize("entry, pattern", [
    ({"map": "M99", "waypoints": []}, r"entry 1, field 'map': unknown map 'M99'"),
    ({"waypoints": []}, r"entry 1, field 'map': missing"),
    ({"map": "M1"}, r"entry 1, field 'waypoints': missing"),
    ({"map": "M1", "waypoints": [[1, "a"]]}, r"entry 1, field 'waypoints': expected a list of \[x, y\]"),
    ({"map": "M1", "waypoints": [], "spline_points": 1}, r"entry 1, field 'spline_points'"),
    ({"map": "M1", "waypoints": [], "beta": -1}, r"entry 1, field 'beta'"),
    ({"map": "M1", "waypoints": [], "colour": 1}, r"entry 1: unknown field\(s\) colour"),
])
def test_evaluate_bad_entries(tmp_path, entry, pattern, capsys):
    f = tmp_path / "in.json"
    f.write_text(json.dumps([{"map": "M1", "waypoints": []}, entry]))
    assert main(["evaluate", str(f)]) == 2
    err = capsys.readouterr()
    assert err.out == ""
    import re
    assert re.search(pattern, err.err), err.err


def test_evaluate_malformed_json(tmp_path, capsys):
    f = tmp_path / "in.json"
    f.write_text("[{")
    assert main(["evaluate", str(f)]) == 2
    assert "malformed JSON" in capsys.readouterr().err


def test_run_errors_list_valid_names(capsys):
    assert main(["run", "NoSuch", "M1", "--seed", "1"]) == 2
    assert "unknown planner 'NoSuch'; registered:" in capsys.readouterr().err
    assert main(["run", "DE", "M0", "--seed", "1"]) == 2
    assert "unknown map 'M0'" in capsys.readouterr().err


def test_run_writes_record_and_plot(tmp_path, capsys):
    out, png = tmp_path / "r.json", tmp_path / "r.png"
    assert main(["run", "DE", "M3", "--seed", "4", "--budget-scale", "0.05", "--set", "CR=0.9",
                 "--out", str(out), "--plot", str(png)]) == 0
    summary = json.loads(capsys.readouterr().out)
    rec = json.loads(out.read_text())
    assert summary["cost"] == rec["cost"] and rec["fes_used"] == rec["budget"] == 500
    assert rec["settings"]["CR"] == 0.9 and len(rec["path"]) == 100 and len(rec["trace_best"]) >= 100
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_run_unknown_setting_lists_the_valid_ones(capsys):
    assert main(["run", "DE", "M3", "--seed", "1", "--set", "cr=0.9"]) == 2
    err = capsys.readouterr().err
    assert "unknown setting(s) cr; valid:" in err and "CR" in err


def test_run_accepts_aliases_and_records_the_registered_name(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["run", "astar", "M3", "--seed", "1", "--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["planner"] == "A*"
    assert json.loads(out.read_text())["planner"] == "A*"
    assert main(["run", "de", "M3", "--seed", "4", "--budget-scale", "0.05", "--set", "CR=0.9"]) == 0
    assert json.loads(capsys.readouterr().out)["planner"] == "DE"


@pytest.mark.parametrize("scale", ["-1", "0", "nan", "inf", "-inf", "x"])
def test_run_refuses_a_budget_scale_that_is_not_a_finite_positive_number(scale, capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "DE", "M3", "--seed", "1", f"--budget-scale={scale}"])
    assert e.value.code == 2
    err = capsys.readouterr()
    assert "--budget-scale: expected a finite number > 0" in err.err and err.out == ""


def test_runner_refuses_a_bad_budget_scale():
    from rp2b.runner import run
    for scale in (0, -0.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="budget_scale: expected a finite number > 0"):
            run("DE", "M3", 1, budget_scale=scale)


def test_run_exits_non_zero_after_writing_a_failed_record(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["run", "DE", "M3", "--seed", "1", "--budget-scale", "0.05", "--set", "pop_size=2",
                 "--out", str(out)]) == 1
    summary = json.loads(capsys.readouterr().out)
    rec = json.loads(out.read_text())
    assert summary["status"] == rec["status"] == "failed"
    assert "pop_size >= 4" in rec["error"] and rec["planner"] == "DE"
    r = subprocess.run([sys.executable, "-m", "rp2b", "run", "DE", "M3", "--seed", "1", "--budget-scale", "0.05",
                        "--set", "pop_size=2"], capture_output=True, text=True)
    assert r.returncode == 1 and json.loads(r.stdout)["status"] == "failed"
