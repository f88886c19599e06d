"""The experiment estimate (rp2b/estimate.py): the work of every job from per-run times, scaled by
the budget, with the runs already done left out."""
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from rp2b.estimate import estimate, load_times, runs_done, times_from_runs, write_times
from rp2b.pipeline import resolve

ROOT = Path(__file__).resolve().parents[1]


def _exp(**over):
    cfg = {"experiment": "est", "planners": ["DE", "A*"], "maps": ["M1", "M2"], "runs": 3,
           "budget_scale": 0.5, "base_seed": 1, "maps_per_job": {"default": 1, "classical": 2}}
    cfg.update(over)
    return resolve(cfg)


TIMES = pd.DataFrame({"planner": ["DE", "DE", "A*", "A*"], "map": ["M1", "M2", "M1", "M2"],
                      "seconds": [2.0, 4.0, 0.1, 0.3]})


def test_work_is_runs_times_the_per_run_time_scaled_by_the_budget_for_waypoint_planners():
    e = estimate(_exp(), TIMES, startup_s=1.0)
    assert e.jobs == 3 and e.runs == 12 and e.runs_done == 0
    # DE: 3 runs x (2 + 4) s x 0.5 budget; A*: 3 runs x (0.1 + 0.3) s, unscaled (a polyline planner)
    assert e.work_s["main"] == pytest.approx(3 * 6 * 0.5 + 3 * 0.4)
    assert e.startup_s == 3.0 and e.cpu_s == pytest.approx(9 + 1.2 + 3)
    assert e.wall_s(2) == pytest.approx(e.cpu_s / 2) and not e.missing


def test_a_missing_planner_counts_at_the_maps_median_and_is_named():
    e = estimate(_exp(planners=["DE", "GWO"]), TIMES, startup_s=0.0)
    assert {p for p, _ in e.missing} == {"GWO"}
    med = TIMES.groupby("map")["seconds"].median()
    assert e.work_s["main"] == pytest.approx(3 * 6 * 0.5 + 3 * 0.5 * (med["M1"] + med["M2"]))
    assert "no measured time for GWO" in e.summary(2)


def test_recorded_runs_count_as_done(tmp_path):
    exp = _exp()
    d = tmp_path / "runs" / "main" / "DE" / "M1"
    d.mkdir(parents=True)
    for i in (0, 2):
        (d / f"run{i}.json").write_text("{}")
    de_m1 = next(j for j in exp.jobs if j.planner == "DE" and j.maps == ["M1"])
    assert runs_done(de_m1, tmp_path / "runs" / "main" / "DE") == 2
    e = estimate(exp, TIMES, results=tmp_path, startup_s=0.0)
    assert e.runs_done == 2
    assert e.work_s["main"] == pytest.approx(1 * 2 * 0.5 + 3 * 4 * 0.5 + 3 * 0.4)


def test_warm_start_pairs_and_study_configurations_count_at_their_planners_time():
    exp = _exp(planners=["DE"], maps=["M1"], studies={
        "warm_start": {"enabled": True, "planner": "DQSMODE", "maps": ["M1"], "runs": 2},
        "rl": {"enabled": True, "maps": ["M1"], "runs": 2, "reference": "MODE",
               "configurations": ["MODE", "QSMODE-cells"], "ablations": {"runs": 1}}})
    t = pd.DataFrame({"planner": ["DE", "DQSMODE", "MODE", "QSMODE"], "map": ["M1"] * 4,
                      "seconds": [1.0, 3.0, 2.0, 4.0]})
    e = estimate(exp, t, startup_s=0.0)
    assert e.work_s["warm_start"] == pytest.approx(2 * 2 * 3.0 * 0.5)     # cold + warm per run
    # MODE's 2 runs at MODE's time, the ablation's 1 run at the time of QSMODE, the planner it varies
    assert e.work_s["rl"] == pytest.approx((2 * 2.0 + 1 * 4.0) * 0.5)


def test_the_main_runs_that_are_cold_runs_of_warm_start_pairs_count_once():
    # DQSMODE's main job on M1, M2 (4 runs each) takes runs 0-1 of M1 from the warm-start job's cold runs
    exp = _exp(planners=["DQSMODE"], maps=["M1", "M2"], runs=4, studies={
        "warm_start": {"enabled": True, "planner": "DQSMODE", "maps": ["M1"], "runs": 2}})
    main = {j.maps[0]: j for j in exp.jobs if j.study == "main"}      # one job per map
    assert main["M1"].same_as == next(j.key for j in exp.jobs if j.warm_start) and not main["M2"].same_as
    t = pd.DataFrame({"planner": ["DQSMODE"] * 2, "map": ["M1", "M2"], "seconds": [3.0, 5.0]})
    e = estimate(exp, t, startup_s=0.0)
    assert e.runs == 8 + 4 and e.runs_same == 2 and "2 runs are other jobs' runs" in e.summary(2)
    # M1's job runs 2 of its 4 runs, M2's all 4
    assert e.work_s["main"] == pytest.approx(2 * 3.0 * 0.5 + 4 * 5.0 * 0.5)
    assert e.work_s["warm_start"] == pytest.approx(2 * 2 * 3.0 * 0.5)


def test_times_table_round_trip_and_from_runs(tmp_path):
    runs = pd.DataFrame({"planner": ["DE", "DE", "A*"], "map": ["M1", "M1", "M1"], "study": "main",
                         "variant": "", "status": "ok", "wall_time": [1.0, 3.0, 0.2],
                         "budget_scale": [0.5, 0.5, 0.5]})
    t = times_from_runs(runs)
    got = dict(zip(zip(t["planner"], t["map"]), t["seconds"]))
    assert got[("DE", "M1")] == pytest.approx(4.0) and got[("A*", "M1")] == pytest.approx(0.2)
    write_times(t, tmp_path / "t.csv", "from a test\nsecond line")
    back, source = load_times(tmp_path / "t.csv")
    assert source == "from a test second line" and back["seconds"].tolist() == pytest.approx(t["seconds"].tolist())
    (tmp_path / "bad.csv").write_text("planner,secs\nDE,1\n")
    with pytest.raises(ValueError, match=r"bad.csv: missing column\(s\) map, seconds"):
        load_times(tmp_path / "bad.csv")


def test_a_fidelity_reading_counts_at_its_own_time_where_the_table_has_it():
    runs = pd.DataFrame({"planner": ["CMAES", "CMAES", "CMAES"], "map": ["M1", "M1", "M2"],
                         "study": ["main", "fidelity", "fidelity"],
                         "variant": ["", "CMAES-step-0.3m-no-restart", "CMAES-step-0.3m-no-restart"],
                         "status": "ok", "wall_time": [2.0, 1.5, 0.5], "budget_scale": 1.0})
    t = times_from_runs(runs)
    got = dict(zip(zip(t["planner"], t["map"]), t["seconds"]))
    assert got == {("CMAES", "M1"): 2.0, ("CMAES-step-0.3m-no-restart", "M1"): 1.5,
                   ("CMAES-step-0.3m-no-restart", "M2"): 0.5}
    exp = _exp(planners=["CMAES"], maps=["M1", "M2"], runs=2, budget_scale=1.0,
               studies={"fidelity": {"enabled": True, "readings": ["CMAES-step-0.3m-no-restart"]}})
    times = pd.concat([t, pd.DataFrame({"planner": ["CMAES"], "map": ["M2"], "seconds": [4.0]})])
    e = estimate(exp, times, startup_s=0.0)
    assert e.work_s["main"] == pytest.approx(2 * (2.0 + 4.0))
    assert e.work_s["fidelity"] == pytest.approx(2 * (1.5 + 0.5)) and not e.missing
    # a reading the table lacks counts at its planner's time
    e = estimate(exp, times[~times["planner"].str.startswith("CMAES-")], startup_s=0.0)
    assert e.work_s["fidelity"] == pytest.approx(2 * (2.0 + 4.0)) and not e.missing


def test_a_table_written_from_runs_names_the_cpu_kind_they_were_made_on(tmp_path):
    from rp2b.estimate import table_cpu_kind
    from rp2b.fingerprint import cpu_kind
    runs = pd.DataFrame({"experiment": "x", "planner": ["DE", "DE"], "map": ["M1", "M2"], "study": "main",
                         "variant": "", "status": "ok", "wall_time": [1.0, 2.0], "budget_scale": 1.0})
    runs.to_parquet(tmp_path / "runs.parquet")
    cmd = [sys.executable, "-m", "rp2b", "estimate", "--write-times", str(tmp_path / "t.csv"),
           "--from", str(tmp_path / "runs.parquet")]
    r = subprocess.run(cmd + ["--cpu-kind", "x86-64-v4-amd"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert table_cpu_kind(tmp_path / "t.csv") == "x86-64-v4-amd"
    back, _ = load_times(tmp_path / "t.csv")
    assert back["seconds"].tolist() == [1.0, 2.0]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)      # default: this machine's kind
    assert r.returncode == 0 and table_cpu_kind(tmp_path / "t.csv") == cpu_kind()
    r = subprocess.run(cmd + ["--cpu-kind", "AVX 512!"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "--cpu-kind: expected a CPU kind" in r.stdout


def test_a_table_written_from_runs_names_the_software_they_were_made_with(tmp_path):
    from rp2b.estimate import runs_software
    v = lambda py: json.dumps({"numpy": "2.4.6", "python": py})
    runs = pd.DataFrame({"experiment": "x", "planner": ["DE", "DE", "DE"], "map": ["M1", "M2", "M3"],
                         "study": "main", "variant": "", "status": "ok", "wall_time": [1.0, 2.0, 3.0],
                         "budget_scale": 1.0, "versions": [v("3.11.2"), v("3.11.2"), v("3.11.7")]})
    assert runs_software(runs) == {"numpy": "2.4.6", "python": "3.11.2 / 3.11.7"}
    assert runs_software(runs.iloc[:2]) == {"numpy": "2.4.6", "python": "3.11.2"}
    runs.iloc[:2].to_parquet(tmp_path / "runs.parquet")
    r = subprocess.run([sys.executable, "-m", "rp2b", "estimate", "--write-times", str(tmp_path / "t.csv"),
                        "--from", str(tmp_path / "runs.parquet")], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    header = [line for line in (tmp_path / "t.csv").read_text().splitlines() if line.startswith("# Software:")]
    assert header == ["# Software: numpy 2.4.6, python 3.11.2"]
    # records without versions: this process's
    from rp2b.runner import software_versions
    assert runs_software(runs.drop(columns="versions")) == software_versions()


def test_the_command_prints_jobs_and_time(tmp_path):
    cfg = tmp_path / "config" / "e.yaml"
    cfg.parent.mkdir()
    cfg.write_text(yaml.safe_dump({"experiment": "e", "planners": ["DE"], "maps": ["M1", "M2"], "runs": 2,
                                   "budget_scale": 1.0}))
    write_times(TIMES, tmp_path / "t.csv", "a test table")
    r = subprocess.run([sys.executable, "-m", "rp2b", "estimate", str(cfg), "--times", str(tmp_path / "t.csv"),
                        "--cores", "2", "--results", str(tmp_path / "none")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "2 jobs, 4 runs" in r.stdout and "wall on 2 cores" in r.stdout and "a test table" in r.stdout


def test_start_up_is_measured_on_a_job_process_that_does_almost_nothing():
    from rp2b.estimate import measure_startup
    s = measure_startup(repeat=1)
    assert 0.05 < s < 60          # an interpreter, the imports and the cached kernels: seconds, not minutes


def test_times_measured_here_are_one_full_budget_run_per_planner_and_map(tmp_path):
    from rp2b.estimate import measure_times
    from rp2b.runner import run
    lines = []
    t = measure_times(["A*", "DE"], ["M1", "M2"], parallel=2, seed=3, log=lines.append)
    assert t[["planner", "map"]].values.tolist() == [["A*", "M1"], ["A*", "M2"], ["DE", "M1"], ["DE", "M2"]]
    assert (t["seconds"] > 0).all() and (t["cpu"] > 0).all() and (t["runs"] == 1).all()
    assert lines[-1].startswith("  4/4 runs measured")
    # the runs are the full-budget runs of that seed: a re-run takes the same evaluations and ends alike,
    # and its time is of the same order (not a fraction of the budget)
    r = run("DE", "M2", seed=3)
    de_m2 = float(t.loc[(t["planner"] == "DE") & (t["map"] == "M2"), "seconds"].iloc[0])
    assert r.fes_used == r.budget and 0.2 < de_m2 / r.wall_time < 5
    # the table it writes is one the estimate reads
    write_times(t, tmp_path / "t.csv", "measured in a test")
    back, source = load_times(tmp_path / "t.csv")
    e = estimate(_exp(budget_scale=1.0), back, startup_s=0.0)
    assert not e.missing and e.work_s["main"] == pytest.approx(3 * back["seconds"].sum())
    assert back["seconds"].tolist() == pytest.approx(t["seconds"].tolist(), rel=1e-3)   # 4 digits kept


def test_measuring_times_needs_an_experiment(tmp_path):
    r = subprocess.run([sys.executable, "-m", "rp2b", "estimate", "--measure-times", str(tmp_path / "t.csv")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--measure-times needs the experiment config" in r.stdout
    assert not (tmp_path / "t.csv").exists()


def test_the_estimate_names_a_missing_or_unknown_config(tmp_path):
    none = subprocess.run([sys.executable, "-m", "rp2b", "estimate"], capture_output=True, text=True)
    assert none.returncode == 2 and "give an experiment config" in none.stdout
    gone = tmp_path / "nope.yaml"
    for extra in ([], ["--measure-times", str(tmp_path / "t.csv")]):
        r = subprocess.run([sys.executable, "-m", "rp2b", "estimate", str(gone), *extra],
                           capture_output=True, text=True)
        assert r.returncode == 2 and f"error: {gone}: no such experiment config" in r.stdout
    assert not (tmp_path / "t.csv").exists()


def test_the_speed_sample_is_the_heaviest_planners_on_their_fastest_median_and_slowest_maps():
    from rp2b.estimate import sample_for_speed
    maps = ["M1", "M2", "M3", "M4", "M5"]
    exp = _exp(planners=["DE", "GWO", "A*"], maps=maps)
    t = pd.DataFrame({"planner": ["DE"] * 5 + ["GWO"] * 5 + ["A*"] * 5, "map": maps * 3,
                      "seconds": [5.0, 1.0, 3.0, 2.0, 4.0] + [0.1, 0.2, 0.3, 0.4, 0.5] + [9.0, 9.0, 9.0, 9.0, 9.0]})
    # work: A* 3 x 45 s, DE 3 x 15 s, GWO 3 x 1.5 s; DE's maps by time M2 < M4 < M3 < M5 < M1
    assert sample_for_speed(exp, t, planners=2) == [("A*", "M1"), ("A*", "M3"), ("A*", "M5"),
                                                     ("DE", "M2"), ("DE", "M3"), ("DE", "M1")]
    assert sample_for_speed(exp, t, planners=1, maps=1) == [("A*", "M3")]
    assert sample_for_speed(exp, t, planners=5, maps=9)[-5:] == [("GWO", m) for m in maps]


def test_host_speed_is_the_tables_seconds_over_the_seconds_measured_now(monkeypatch):
    import rp2b.estimate as E
    calls = []

    def fake(tasks, parallel, log):
        calls.append((list(tasks), parallel))
        return [{"planner": p, "map": m, "seconds": {"M1": 1.0, "M2": 3.0}[m], "cpu": 0.5, "runs": 1}
                for p, m, _ in tasks]
    monkeypatch.setattr(E, "_time_runs", fake)
    s = E.host_speed(TIMES, [("DE", "M1"), ("DE", "M2")], parallel=2, seed=4)
    assert calls == [([("DE", "M1", 4), ("DE", "M2", 4)], 2)]
    assert s["speed"] == pytest.approx(6.0 / 4.0) and s["runs"] == 2 and s["cpu_s"] == 1.0
    e = estimate(_exp(), TIMES, startup_s=0.0)
    line = e.summary(2, speed=s).splitlines()[2]
    assert "at 1.50x the table's speed (4.0 s against 6.0 s)" in line
    with pytest.raises(ValueError, match=r"no time for \[\('GWO', 'M1'\)\]"):
        E.host_speed(TIMES, [("GWO", "M1")])


def test_the_command_measures_the_hosts_speed_on_real_runs(tmp_path):
    """--host-speed on a real (small) experiment: the sample is run here, and the speed is the
    table's seconds over the measured ones."""
    t = pd.DataFrame({"planner": ["DE", "DE", "A*", "A*"], "map": ["M1", "M2", "M1", "M2"],
                      "seconds": [0.2, 0.3, 0.05, 0.05]})
    write_times(t, tmp_path / "t.csv", "a test table")
    cfg = {"experiment": "est", "planners": ["DE", "A*"], "maps": ["M1", "M2"], "runs": 1, "budget_scale": 0.05,
           "base_seed": 1, "maps_per_job": {"default": 1, "classical": 2}}
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "est.yaml").write_text(yaml.safe_dump(cfg))
    r = subprocess.run([sys.executable, "-m", "rp2b", "estimate", str(tmp_path / "config" / "est.yaml"),
                        "--times", str(tmp_path / "t.csv"), "--host-speed", "--parallel", "1"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "timing 4 runs of the table (DE M1, DE M2, A* M1, A* M2), 1 at a time" in r.stdout
    assert "this machine now runs 4 of the table's runs at " in r.stdout


def test_the_table_names_its_cpu_kind_and_another_kind_gets_its_measured_speed(tmp_path):
    from rp2b.estimate import RUN_TIMES, cpu_speed, table_cpu_kind
    from rp2b.fingerprint import cpu_kind
    write_times(TIMES, tmp_path / "t.csv", "cpu_kind: kind-A\na test table")
    assert table_cpu_kind(tmp_path / "t.csv") == "kind-A"
    assert load_times(tmp_path / "t.csv")[1] == "a test table"      # the kind is not part of the provenance
    write_times(TIMES, tmp_path / "none.csv", "a table of no stated kind")
    assert table_cpu_kind(tmp_path / "none.csv") is None
    assert table_cpu_kind(RUN_TIMES) == "x86-64-v4-amd"              # the committed table says its kind
    speeds = tmp_path / "speeds.csv"
    speeds.write_text("# a comment\ncpu_kind,against,speed,source\nkind-B,kind-A,0.5,\"a test run\"\n")
    assert cpu_speed("kind-B", "kind-A", speeds) == {"here": "kind-B", "table": "kind-A", "speed": 0.5,
                                                     "source": "a test run"}
    assert cpu_speed("kind-C", "kind-A", speeds)["speed"] is None
    assert cpu_speed("kind-A", "kind-A", speeds)["speed"] is None
    est = estimate(_exp(), TIMES)
    text = est.summary(2, "", None, cpu_speed("kind-B", "kind-A", speeds))
    wall = est.wall_s(2)
    assert "this machine's CPU is kind-B, the table's runs were timed on kind-A" in text
    h, m = divmod(int(round(wall / 0.5 / 60)), 60)
    assert (f"{h} h {m:02d} min" if h else f"{m} min") + " wall for the runs here" in text
    assert "no speed of kind-C" in est.summary(2, "", None, cpu_speed("kind-C", "kind-A", speeds))
    assert "this machine's CPU" not in est.summary(2, "", None, cpu_speed("kind-A", "kind-A", speeds))
    (tmp_path / "bad.csv").write_text("cpu_kind,against,speed,source\nkind-B,kind-A,fast,x\n")
    with pytest.raises(ValueError, match=r"bad.csv: speed of kind-B against kind-A is 'fast'"):
        cpu_speed("kind-B", "kind-A", tmp_path / "bad.csv")
    # the command: a table of another kind than this machine's, with this machine's speed measured
    cfg = tmp_path / "config" / "e.yaml"
    cfg.parent.mkdir()
    cfg.write_text(yaml.safe_dump({"experiment": "e", "planners": ["DE"], "maps": ["M1", "M2"], "runs": 2,
                                   "budget_scale": 1.0}))
    r = subprocess.run([sys.executable, "-m", "rp2b", "estimate", str(cfg), "--times", str(tmp_path / "t.csv"),
                        "--cores", "2", "--results", str(tmp_path / "none")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert f"this machine's CPU is {cpu_kind()}, the table's runs were timed on kind-A" in r.stdout


def test_a_cpu_kind_with_its_own_table_gets_it(monkeypatch, tmp_path):
    import rp2b.estimate as est_mod
    default = tmp_path / "run_times.csv"
    write_times(TIMES, default, "cpu_kind: kind-A\nthe default table")
    monkeypatch.setattr(est_mod, "RUN_TIMES", default)
    assert est_mod.times_for("kind-B") == default
    own = tmp_path / "run_times.kind-B.csv"
    write_times(TIMES, own, "cpu_kind: kind-B\nkind B's own table")
    assert est_mod.times_for("kind-B") == own and est_mod.times_for("kind-A") == default
