"""The Snakemake pipeline: config checks, the paper's DAG, resume, failures, reproducibility."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from rp2b.pipeline import ConfigError, job_command_args, resolve
from rp2b.registry import REGISTRY, load_all

ROOT = Path(__file__).resolve().parents[1]
PLUGINS = Path(__file__).parent / "plugins"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(PLUGINS), env.get("PYTHONPATH", "")])
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["OMP_NUM_THREADS"] = "1"
    return env


def _snakemake(workdir, cfg, *targets, extra=(), check=True, **kw):
    cmd = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
           "--configfile", str(cfg), "--cores", "2", "--rerun-incomplete", *extra, *targets]
    return subprocess.run(cmd, env=_env(), capture_output=True, text=True, check=check, **kw)


def _config(tmp_path, **over):
    cfg = {"experiment": "ptest", "planners": ["TestRandom", "TestCrash"], "maps": ["M1", "M2", "M5"],
           "runs": 3, "budget_scale": 0.01, "maps_per_job": 3, "base_seed": 11,
           "plugins": ["pipeline_test_planners"], "suites": {}}
    cfg.update(over)
    p = tmp_path / "cfg.yaml"
    p.write_text(yaml.safe_dump(cfg))
    return p


# ----------------------------------------------------------------------------- config checks

def _base(**over):
    cfg = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    cfg.update(over)
    return cfg


@pytest.mark.parametrize("over, pattern", [
    ({"planners": ["DQSMODE", "NoSuchPlanner"]}, r"'planners': unknown value\(s\) NoSuchPlanner; allowed: .*DQSMODE"),
    ({"maps": ["M1", "M77"]}, r"'maps': unknown value\(s\) M77; allowed: M1, M2"),
    ({"planner_settings": {"DE": {"nope": 1}}}, r"'planner_settings.DE': .*unknown setting\(s\) nope; valid:"),
    ({"planner_settings": {"XX": {}}}, r"'planner_settings': unknown value\(s\) XX"),
    ({"budget_scale": float("nan")}, r"'budget_scale': expected a finite number > 0, got nan"),
    ({"budget_scale": 0}, r"'budget_scale': expected a finite number > 0, got 0"),
])
def test_bad_names_are_refused_with_the_allowed_values(over, pattern):
    with pytest.raises(ConfigError, match=pattern):
        resolve(_base(**over))


def test_invalid_value_stops_before_any_job(tmp_path):
    cfg = _config(tmp_path, budget_scale=-1)
    r = _snakemake(tmp_path, cfg, "-n", check=False)
    assert r.returncode != 0 and "budget_scale" in (r.stdout + r.stderr)
    cfg = _config(tmp_path, maps=["M1", "M99"])
    r = _snakemake(tmp_path, cfg, "-n", check=False)
    assert r.returncode != 0 and "unknown value(s) M99" in (r.stdout + r.stderr)
    assert not (tmp_path / "results").exists()


def test_paper_dry_run_lists_every_planner_map_and_seed():
    load_all()
    exp = resolve(yaml.safe_load((ROOT / "config" / "paper.yaml").read_text()))
    # the planners registered for the main study (their ``studies``), and only those
    planners = [n for n, c in REGISTRY.items() if c.family != "test" and "main" in c.studies]
    assert len(planners) == 25 and not {"DWA-noplan", "CMAES-cma", "QSMODE-literal", "DWA-coarse-plan",
                                        "DQSMODE-first-learning", "literal+cells", "CMAES-no-restart"} & set(planners)
    main = [j for j in exp.jobs if j.study == "main"]
    assert {(j.planner, m) for j in main for m in j.maps} == {(p, f"M{i}") for p in planners for i in range(1, 51)}
    assert all(j.runs == "0-29" for j in main)
    sens = [j for j in exp.jobs if j.study == "sensitivity"]
    assert len({j.variant for j in sens}) == 20 and all(j.runs == "0-7" for j in sens)
    assert {(j.variant, m) for j in sens for m in j.maps} == {(v, f"M{i}") for v in {j.variant for j in sens}
                                                              for i in range(1, 51)}
    warm = [j for j in exp.jobs if j.study == "warm_start"]
    assert warm and all(j.warm_start for j in warm)
    rl = [j for j in exp.jobs if j.study == "rl"]
    confs = {j.variant for j in rl}
    headline = {"MODE", "QSMODE", "DQSMODE", "QSMODE-literal", "DQSMODE-literal"}
    assert headline <= confs and len(confs) == 19
    assert all(j.seed_key == "rl-study" for j in rl)                     # common random numbers
    # the five configurations on all 50 maps x 3 runs, the single-setting ablations on 16 maps x 2 runs
    for c in confs:
        maps = {m for j in rl if j.variant == c for m in j.maps}
        runs = {j.runs for j in rl if j.variant == c}
        assert (len(maps), runs) == ((50, {"0-2"}) if c in headline else (16, {"0-1"})), c
    # the Page test reads the DQSMODE and MODE traces of the main study
    assert {"DQSMODE", "MODE"} <= {j.planner for j in main}
    # and Snakemake itself builds that DAG
    r = subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "-d", str(ROOT), "-n", "--quiet", "rules",
                        "--configfile", str(ROOT / "config" / "paper.yaml")],
                       env=_env(), capture_output=True, text=True, check=True, cwd=ROOT)
    counts = {}
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[1].isdigit():
            counts[parts[0]] = int(parts[1])
    classical = [p for p in planners if REGISTRY[p].family == "classical"]
    # one job per (planner, 10 maps), except the classical planners: one job over all 50 maps
    assert len(main) == (len(planners) - len(classical)) * 5 + len(classical)
    n_rl = sum(5 if c in headline else 2 for c in confs)                 # 16 maps: chunks of 10 and 6
    # the fidelity study: the four paper-like readings, each as its planner (jobs of 10 maps, 30 runs)
    fid = [j for j in exp.jobs if j.study == "fidelity"]
    assert {j.variant for j in fid} == {n for n, c in REGISTRY.items() if "paper-like" in c.studies}
    assert all(j.runs == "0-29" and not j.seed_key and j.planner == REGISTRY[j.variant].variant_of for j in fid)
    # four metaheuristic readings in jobs of 10 maps, three classical ones in one job of 50 maps each
    # the warm start: QSMODE and DQSMODE, 5 jobs of 10 maps each
    assert counts.get("run_job") == len(exp.jobs) == len(main) + 20 * 5 + 2 * 5 + n_rl + 4 * 5 + 3


# ----------------------------------------------------------------------------- running

def _records(workdir):
    return {p: json.loads(p.read_text()) for p in sorted((workdir / "results/ptest/runs").rglob("run*.json"))}


def test_failing_planner_gives_failed_records_and_the_run_completes(tmp_path):
    cfg = _config(tmp_path)
    _snakemake(tmp_path, cfg, "results/ptest/runs.parquet")
    df = pd.read_parquet(tmp_path / "results/ptest/runs.parquet")
    assert len(df) == 18
    crash = df[df.planner == "TestCrash"]
    assert (crash.status == "failed").all() and crash.error.str.contains("deliberate failure").all()
    assert crash.cost.notna().all()  # what it had found is kept
    ok = df[df.planner == "TestRandom"]
    assert (ok.status == "ok").all() and (ok.fes_used == ok.budget).all()
    assert set(df.columns) >= {"planner", "map", "seed", "run", "cost", "trace_best", "path_x", "settings", "versions"}


def test_one_run_rerun_alone_gives_the_same_record(tmp_path):
    cfg = _config(tmp_path, planners=["TestRandom"])
    _snakemake(tmp_path, cfg, "results/ptest/runs.parquet")
    rec = json.loads((tmp_path / "results/ptest/runs/main/TestRandom/M5/run2.json").read_text())
    out = tmp_path / "alone"
    # the job's own arguments (its command, `snakemake -p`), run 2 alone; the cost options are the
    # experiment's (rp2b/data/experiment_defaults.yaml), which a record's settings_digest covers
    from rp2b.pipeline import with_defaults
    cost = json.dumps(with_defaults(yaml.safe_load(cfg.read_text()))["cost"], sort_keys=True)
    subprocess.run([sys.executable, "-m", "rp2b", "run-job", "--planner", "TestRandom", "--map", "M5",
                    "--runs", "2", "--base-seed", "11", "--budget-scale", "0.01", "--experiment", "ptest",
                    "--cost-options", cost, "--run-dir", str(out), "--out", str(out / "job.json")],
                   env={**_env(), "RP2B_PLUGINS": "pipeline_test_planners"}, check=True, capture_output=True)
    again = json.loads((out / "M5" / "run2.json").read_text())
    for d in (rec, again):
        for k in ("wall_time", "versions"):
            d.pop(k)
    assert rec == again


@pytest.mark.slow
def test_interrupted_run_resumes_without_redoing_finished_work(tmp_path):
    cfg = _config(tmp_path, planners=["TestRandom"], runs=4, maps_per_job=1,
                  planner_settings={"TestRandom": {"sleep": 0.15}})
    cmd = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(cfg),
           "--cores", "1", "results/ptest/runs.parquet"]
    proc = subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline and len(_records(tmp_path)) < 3:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {p: p.stat().st_mtime_ns for p in _records(tmp_path)}
    assert 3 <= len(before) < 12, "the run should be stopped midway"
    assert not (tmp_path / "results/ptest/runs.parquet").exists()
    _snakemake(tmp_path, cfg, extra=["--unlock"])
    r = _snakemake(tmp_path, cfg, "results/ptest/runs.parquet")
    after = _records(tmp_path)
    assert len(after) == 12
    for p, t in before.items():
        assert p.stat().st_mtime_ns == t, f"{p} was redone"
    logs = "".join(p.read_text() for p in (tmp_path / "logs/ptest/jobs").rglob("*.log"))
    assert "already done" in logs
    assert len(pd.read_parquet(tmp_path / "results/ptest/runs.parquet")) == 12
    # a second invocation has nothing left to do
    r = _snakemake(tmp_path, cfg, "results/ptest/runs.parquet")
    assert "Nothing to be done" in (r.stdout + r.stderr)


def test_rl_study_jobs_share_seeds_and_check_their_names():
    from rp2b.batch import run_job
    from rp2b.maps import get_map
    from rp2b.registry import register_variant
    cfg = _base(studies={"rl": {"enabled": True, "maps": ["M3"], "runs": 2, "reference": "MODE",
                                "configurations": ["MODE", "literal+cells"]}})
    exp = resolve(cfg)
    rl = [j for j in exp.jobs if j.study == "rl"]
    # an ablation runs as the planner it varies, with its one setting, under its own name
    assert [j.variant for j in rl] == ["MODE", "literal+cells"]
    assert rl[1].planner == "QSMODE-literal" and rl[1].settings == {"mode2_transitions": "cells"}
    assert rl[1].key == "rl/literal_cells/M3"
    args = job_command_args(exp, rl[1])
    assert args[args.index("--seed-key") + 1] == "rl-study"
    assert exp.suites["rl_study"]["reference"] == "MODE"
    assert exp.suites["rl_study"]["configurations"] == ["MODE", "literal+cells"]
    # the same seeds for every configuration
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        seeds = {}
        for j in rl:
            recs = run_job(j.planner, [get_map("M3")], [0, 1], base_seed=7, budget_scale=0.005, settings=j.settings,
                           study="rl", variant=j.variant, run_dir=f"{d}/{j.variant_slug}", out=f"{d}/{j.variant_slug}.json",
                           seed_key=j.seed_key, log=open("/dev/null", "w"))
            seeds[j.variant] = [r["seed"] for r in recs]
        assert seeds["MODE"] == seeds["literal+cells"]
    # the ablations on a subset of the maps and the first runs: the same seeds there
    sub = _base(studies={"rl": {"enabled": True, "maps": ["M3", "M5"], "runs": 3, "reference": "MODE",
                                "configurations": ["MODE", "QSMODE", "QSMODE-cells"],
                                "ablations": {"maps": ["M5"], "runs": 1}}})
    jobs = {j.variant: j for j in resolve(sub).jobs if j.study == "rl"}
    assert jobs["MODE"].maps == jobs["QSMODE"].maps == ["M3", "M5"] and jobs["QSMODE"].runs == "0-2"
    assert jobs["QSMODE-cells"].maps == ["M5"] and jobs["QSMODE-cells"].runs == "0-0"
    assert jobs["QSMODE-cells"].seed_key == "rl-study" and jobs["QSMODE-cells"].planner == "QSMODE"
    # the study's configurations by default: its headline planners and every ablation
    full = resolve(_base(studies={"rl": {"enabled": True, "maps": ["M3"]}}))
    confs = full.suites["rl_study"]["configurations"]
    assert confs[:5] == ["MODE", "QSMODE-literal", "QSMODE", "DQSMODE-literal", "DQSMODE"]
    assert set(confs[5:]) == {n for n, c in REGISTRY.items() if "rl-ablation" in c.studies}
    outside = _base(studies={"rl": {"enabled": True, "maps": ["M3"], "configurations": ["MODE", "QSMODE-cells"],
                                    "ablations": {"maps": ["M4"]}}})
    with pytest.raises(ConfigError, match=r"studies\.rl\.ablations\.maps.*M4"):
        resolve(outside)
    unknown = _base(studies={"rl": {"enabled": True, "configurations": ["MODE", "QSMODE+nothing"]}})
    with pytest.raises(ConfigError, match=r"studies\.rl\.configurations.*QSMODE\+nothing"):
        resolve(unknown)
    noref = _base(studies={"rl": {"enabled": True, "configurations": ["QSMODE", "DQSMODE"]}})
    with pytest.raises(ConfigError, match="reference"):
        resolve(noref)
    # two names with one file name are refused
    from planners.qsmode import QSMODE
    register_variant("Tq+a", QSMODE, family="test", studies=("rl-ablation",), q_init="pessimistic")
    register_variant("Tq_a", QSMODE, family="test", studies=("rl-ablation",), q_init="zero")
    try:
        bad = _base(studies={"rl": {"enabled": True, "configurations": ["MODE", "Tq+a", "Tq_a"]}})
        with pytest.raises(ConfigError, match="same file name"):
            resolve(bad)
    finally:
        REGISTRY.pop("Tq+a"), REGISTRY.pop("Tq_a")
    # a variant with a bad setting is refused when it is registered, naming the setting
    with pytest.raises(ValueError, match="q_init"):
        register_variant("Tq-bad", QSMODE, family="test", q_init="maybe")
    assert "Tq-bad" not in REGISTRY


def test_config_accepts_aliases_and_any_case_and_keeps_the_registered_names():
    exp = resolve(_base(planners=["astar", "rrt_star", "de", "DQSMODE", "mode"],
                        exclude_planners=["Mode"],
                        planner_settings={"de": {"CR": 0.8}, "a_star": {}},
                        maps_per_job={"default": 1, "Astar": 5},
                        suites={"classical": {"algorithms": ["astar", "RRTstar", "dqsmode"], "reference": "dqsmode"}},
                        report={"violin_exclude": ["bas"]}))
    assert exp.planners == ["A*", "RRT*", "DE", "DQSMODE"]
    main = [j for j in exp.jobs if j.study == "main"]
    assert {j.planner for j in main} == {"A*", "RRT*", "DE", "DQSMODE"}
    assert {j.slug for j in main if j.planner == "A*"} == {"Astar"}
    assert all(j.settings == {"CR": 0.8} for j in main if j.planner == "DE")
    assert len([j for j in main if j.planner == "A*"]) == 1  # maps_per_job 5 for A*: one job over the five maps
    assert exp.suites["classical"]["algorithms"] == ["A*", "RRT*", "DQSMODE"]
    assert exp.suites["classical"]["reference"] == "DQSMODE"
    assert exp.suites["violin_exclude"] == ["BAS"]
    with pytest.raises(ConfigError, match=r"'planner_settings': 'de' names DE, which is already given"):
        resolve(_base(planner_settings={"DE": {}, "de": {}}))


def test_run_job_with_an_alias_seeds_and_records_as_the_registered_name(tmp_path):
    from rp2b.batch import run_job
    from rp2b.maps import get_map
    from rp2b.runner import derive_seed
    recs = run_job("astar", [get_map("M3")], [0], run_dir=tmp_path / "runs", out=tmp_path / "out.json",
                   log=open(os.devnull, "w"))
    assert recs[0]["planner"] == "A*" and recs[0]["status"] == "ok"
    assert recs[0]["seed"] == derive_seed(0, "A*", "M3", 0)


def test_snakemake_takes_an_alias_in_the_config_and_plans_the_registered_name(tmp_path):
    cfg = _config(tmp_path, planners=["testrandom"], maps=["M1"], runs=1)
    r = _snakemake(tmp_path, cfg, "-n", "results/ptest/runs.parquet", check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "results/ptest/jobs/main/TestRandom/M1.json" in r.stdout + r.stderr


# ----------------------------------------------------------------------------- a study's runs that are main-study runs

def test_the_sensitivity_cell_at_the_defaults_takes_the_main_study_runs():
    from rp2b.pipeline import mark_same_runs
    load_all()
    paper = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())
    exp = resolve(paper)
    same = [j for j in exp.jobs if j.same_as and j.study == "sensitivity"]
    # DQSMODE's defaults are P_rl 0.5 -> 0: that cell's five jobs, on the main jobs of the same maps
    assert {j.variant for j in same} == {"p_rl_init=0.5,p_rl_min=0.0"} and len(same) == 5
    for j in same:
        src = exp.job(j.same_as)
        assert (src.study, src.planner, j.study) == ("main", "DQSMODE", "sensitivity") and src.maps == j.maps
        args = job_command_args(exp, j, jobs_dir="results/paper/jobs")
        assert args[args.index("--same-as") + 1] == f"results/paper/jobs/{j.same_as}.json"
        assert "--same-as" not in job_command_args(exp, j)
    # the main study's QSMODE and DQSMODE jobs take runs 0-4 from the warm-start jobs of their maps
    cold = [j for j in exp.jobs if j.same_as and j.study != "sensitivity"]
    assert {(j.study, j.planner) for j in cold} == {("main", "QSMODE"), ("main", "DQSMODE")} and len(cold) == 10
    for j in cold:
        src = exp.job(j.same_as)
        assert src.warm_start and (src.planner, src.maps, src.runs) == (j.planner, j.maps, "0-4")
    # other settings in the main study: the cell that equals them is the one taken
    exp = resolve({**paper, "planner_settings": {"DQSMODE": {"p_rl_init": 0.7}}})
    assert {j.variant for j in exp.jobs if j.same_as and j.study == "sensitivity"} == {"p_rl_init=0.7,p_rl_min=0.0"}
    # more runs than the main study has: run
    sens = {**paper["studies"]["sensitivity"], "runs": 31}
    exp = resolve({**paper, "studies": {**paper["studies"], "sensitivity": sens}})
    assert not any(j.same_as for j in exp.jobs if j.study == "sensitivity")
    # maps the main job does not cover: run
    exp = resolve(paper)
    for j in exp.jobs:
        j.same_as = ""
        if j.study == "sensitivity":
            j.maps = ["M10", "M11"]
    mark_same_runs(exp)
    assert not any(j.same_as for j in exp.jobs if j.study == "sensitivity")
    # more warm-start pairs than main runs, or other warm-start settings: the main jobs run their own
    for warm in ({"runs": 31}, {}):
        cfg = {**paper, "studies": {**paper["studies"], "warm_start": {**paper["studies"]["warm_start"], **warm}}}
        if not warm:
            cfg["studies"]["sensitivity"] = {"enabled": False}
            exp = resolve(cfg)
            for j in exp.jobs:
                j.same_as = ""
                if j.warm_start:
                    j.settings = {"p_rl_init": 0.7}
            mark_same_runs(exp)
        else:
            exp = resolve(cfg)
        assert not any(j.same_as for j in exp.jobs if j.study == "main")


def _comparable(rec):
    d = {k: v for k, v in rec.items() if k not in ("wall_time", "study", "variant", "experiment")}
    d["info"] = {k: v for k, v in d["info"].items() if not k.endswith("_time")}
    return d


def test_run_job_takes_the_runs_another_job_holds_and_runs_the_rest(tmp_path):
    import io
    from rp2b.batch import run_job
    from rp2b.maps import get_map
    maps = [get_map("M1"), get_map("M2")]
    quiet = open(os.devnull, "w")
    main = run_job("DE", maps, [0, 1, 2], base_seed=5, budget_scale=0.005, study="main",
                   run_dir=tmp_path / "main", out=tmp_path / "main.json", log=quiet)
    log = io.StringIO()
    recs = run_job("DE", maps[1:], [0, 1, 2, 3], base_seed=5, budget_scale=0.005, study="sensitivity",
                   variant="F=0.5", settings={"F": 0.5}, run_dir=tmp_path / "sens", out=tmp_path / "sens.json",
                   log=log, same_as=tmp_path / "main.json")
    held = {(r["map"], r["run"]): r for r in main}
    # runs 0-2 are the main job's records, relabelled; run 3, which it lacks, ran
    for r in recs[:3]:
        src = held[("M2", r["run"])]
        assert (r["study"], r["variant"]) == ("sensitivity", "F=0.5")
        assert {k: v for k, v in r.items() if k not in ("study", "variant")} == \
               {k: v for k, v in src.items() if k not in ("study", "variant")}
    assert log.getvalue().count("taken (not run again)") == 3 and "run 3 F=0.5 seed" in log.getvalue()
    on_disk = json.loads((tmp_path / "sens" / "M2" / "run1.json").read_text())
    assert on_disk["study"] == "sensitivity" and on_disk["cost"] == held[("M2", 1)]["cost"]
    # and they are what running them gives
    ran = run_job("DE", maps[1:], [0, 1, 2, 3], base_seed=5, budget_scale=0.005, study="sensitivity",
                  variant="F=0.5", settings={"F": 0.5}, run_dir=tmp_path / "ran", out=tmp_path / "ran.json",
                  log=quiet)
    assert len(ran) == 4
    for i in range(4):
        a, b = (json.loads((tmp_path / d / "M2" / f"run{i}.json").read_text()) for d in ("ran", "sens"))
        assert _comparable(a) == _comparable(b)
    # other settings, another budget: nothing is taken
    for i, over in enumerate(({"settings": {"F": 0.6}}, {"budget_scale": 0.01})):
        log = io.StringIO()
        kw = {"settings": {}, "budget_scale": 0.005, **over}
        run_job("DE", maps[1:], [0], base_seed=5, study="sensitivity", run_dir=tmp_path / f"other{i}",
                out=tmp_path / f"other{i}.json", log=log, same_as=tmp_path / "main.json", **kw)
        assert "taken" not in log.getvalue()


def test_a_main_job_takes_the_cold_runs_of_warm_start_pairs_as_its_own_runs(tmp_path):
    import io
    from rp2b.batch import run_job
    from rp2b.maps import get_map
    maps = [get_map("M3")]
    quiet = open(os.devnull, "w")
    kw = {"base_seed": 7, "budget_scale": 0.01, "experiment": "e"}
    warm = run_job("QSMODE", maps, [0, 1], study="warm_start", warm_start=True, run_dir=tmp_path / "warm",
                   out=tmp_path / "warm.json", log=quiet, **kw)
    alone = run_job("QSMODE", maps, [0, 1, 2], study="main", run_dir=tmp_path / "alone",
                    out=tmp_path / "alone.json", log=quiet, **kw)
    log = io.StringIO()
    took = run_job("QSMODE", maps, [0, 1, 2], study="main", run_dir=tmp_path / "took", out=tmp_path / "took.json",
                   log=log, same_as=tmp_path / "warm.json", **kw)
    assert log.getvalue().count("taken (not run again)") == 2 and "run 2 seed" in log.getvalue()
    cold = [r for r in warm if r["variant"] == "cold"]
    assert all(r["settings"]["save_model_path"] for r in cold)
    # the records are the ones the main job writes running them: settings and their digest included
    for a, b in zip(alone, took):
        assert _comparable(a) == _comparable(b) and b["settings"]["save_model_path"] == ""
        assert (b["study"], b["variant"]) == ("main", "")
    for c, b in zip(cold, took):
        assert (c["seed"], c["cost"], c["iterations"]) == (b["seed"], b["cost"], b["iterations"])
    # a warm run (another seed, a loaded model) is never taken
    log = io.StringIO()
    run_job("QSMODE", maps, [0], study="main", run_dir=tmp_path / "w2", out=tmp_path / "w2.json", log=log,
            same_as=tmp_path / "warm.json", settings={"warm_start_path": str(tmp_path / "warm" / "M3" / "model_run0")},
            **kw)
    assert "taken" not in log.getvalue()


def test_snakemake_takes_the_sensitivity_cell_from_the_main_job(tmp_path):
    cfg = _config(tmp_path, planners=["DQSMODE"], maps=["M1"], runs=2, budget_scale=0.003, plugins=[],
                  studies={"sensitivity": {"enabled": True, "planner": "DQSMODE", "maps": ["M1"], "runs": 2,
                                           "maps_per_job": 1, "p_rl_init": [0.5], "p_rl_min": [0.0, 0.1]}})
    _snakemake(tmp_path, cfg, "results/ptest/runs.parquet")
    log = (tmp_path / "logs/ptest/jobs/sensitivity/p_rl_init=0.5__p_rl_min=0.0/M1.log").read_text()
    assert log.count("taken (not run again)") == 2
    other = (tmp_path / "logs/ptest/jobs/sensitivity/p_rl_init=0.5__p_rl_min=0.1/M1.log").read_text()
    assert "taken" not in other
    df = pd.read_parquet(tmp_path / "results/ptest/runs.parquet")
    main = df[df.study == "main"].sort_values("run").reset_index(drop=True)
    cell = df[df.variant == "p_rl_init=0.5,p_rl_min=0.0"].sort_values("run").reset_index(drop=True)
    assert len(cell) == 2 and (cell.study == "sensitivity").all()
    for c in ("seed", "cost", "fes_used", "iterations", "settings", "info", "wall_time"):
        assert cell[c].tolist() == main[c].tolist(), c
