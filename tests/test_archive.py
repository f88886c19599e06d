"""The run archive (rp2b/archive.py): what it holds, when the pipeline takes a job from it, the
re-run of a changed planner, the staleness check, and a damaged or foreign archive.

A small experiment (two maps, two runs, 1 % of the budget) is run once per module with the job
runner, aggregated and archived; each test then resolves a config naming that archive."""
from __future__ import annotations

import json
import shutil
import textwrap
from pathlib import Path

import pandas as pd
import pytest

from rp2b.aggregate import aggregate_files, median_run
from rp2b.archive import ArchiveError, check, load_archive, make_archive
from rp2b.batch import parse_runs, run_job
from rp2b.maps import get_map
from rp2b.pipeline import ConfigError, job_command_args, resolve, write_reuse_plan

PLUGIN = "rp2b_test_archive_plugin"
PLUGIN_SOURCE = textwrap.dedent('''
    """A random search, registered as a plugin for the archive tests."""
    from rp2b.planner import AskTellPlanner
    from rp2b.registry import register


    @register
    class ArchiveProbe(AskTellPlanner):
        name = "ArchiveProbe"
        family = "test"
        reference = "a uniform random search (test double)"
        kind = "waypoint"
        defaults = {"batch": 8}

        def setup(self, problem, rng):
            self.problem, self.rng = problem, rng

        def ask(self):
            p = self.problem
            return self.rng.uniform(p.lb, p.ub, size=(int(self.settings["batch"]), p.dim))

        def tell(self, X, f):
            pass
''')


def _config(**extra) -> dict:
    cfg = {"experiment": "archtest", "planners": ["DE", "A*", "ArchiveProbe"], "maps": ["M1", "M3"],
           "runs": 2, "base_seed": 11, "budget_scale": 0.01, "maps_per_job": 2, "plugins": [PLUGIN],
           "studies": {"warm_start": {"enabled": True, "planner": "QSMODE", "maps": ["M1"], "runs": 1,
                                      "maps_per_job": 1}}}
    cfg.update(extra)
    return cfg


def _run_all(exp, out: Path) -> list[Path]:
    """Run the experiment's jobs that do not come from an archive; their output files."""
    files = []
    for job in exp.jobs:
        if exp.reused(job.key):
            continue
        f = out / "jobs" / f"{job.key}.json"
        run_job(job.planner, [get_map(m) for m in job.maps], parse_runs(job.runs), base_seed=exp.base_seed,
                budget_scale=exp.budget_scale, settings=job.settings, cost_options=exp.cost, experiment=exp.name,
                study=job.study, variant=job.variant, warm_start=job.warm_start, seed_key=job.seed_key,
                run_dir=out / "runs" / job.key.rsplit("/", 1)[0], out=f, log=open("/dev/null", "w"))
        files.append(f)
    return files


@pytest.fixture(scope="module")
def plugin(tmp_path_factory):
    import sys
    d = tmp_path_factory.mktemp("plugin")
    (d / f"{PLUGIN}.py").write_text(PLUGIN_SOURCE)
    sys.path.insert(0, str(d))
    yield d / f"{PLUGIN}.py"
    sys.path.remove(str(d))
    from rp2b import registry
    registry.REGISTRY.pop("ArchiveProbe", None)
    sys.modules.pop(PLUGIN, None)


@pytest.fixture(scope="module")
def made(tmp_path_factory, plugin):
    """(the experiment's folder, its runs.parquet, the archive folder)."""
    root = tmp_path_factory.mktemp("archtest")
    exp = resolve(_config())
    files = _run_all(exp, root)
    runs = root / "runs.parquet"
    aggregate_files(files, runs)
    make_archive(runs, exp, root / "archive", config_path="archtest.yaml")
    return root, runs, root / "archive"


def _copy(archive: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "archive"
    shutil.copytree(archive, dst)
    return dst


def test_the_archive_holds_every_run_and_the_median_runs_paths(made):
    root, runs, archive = made
    full, arch = pd.read_parquet(runs), pd.read_parquet(archive / "runs.parquet")
    man = load_archive(archive).manifest
    assert len(arch) == len(full) == man["rows"] == 2 * 2 * 3 + 2   # 3 planners x 2 maps x 2 runs, 1 warm pair
    for col in ("cost", "length", "violation", "success", "budget", "fes_used", "iterations", "wall_time", "seed"):
        pd.testing.assert_series_equal(arch[col], full[col])
    assert (arch["trace_best"].map(list) == full["trace_best"].map(list)).all()   # main and warm_start
    with_path = arch["path_x"].map(len) > 0
    assert set(arch.loc[with_path, "study"]) == {"main"}
    for (study, variant, planner, m), g in full[full["study"] == "main"].groupby(["study", "variant", "planner", "map"]):
        med = median_run(g)
        kept = arch[with_path & (arch["study"] == study) & (arch["variant"] == variant)
                    & (arch["planner"] == planner) & (arch["map"] == m)]
        assert len(kept) == 1 and kept["run"].iloc[0] == med["run"]
        assert list(kept["path_x"].iloc[0]) == list(med["path_x"])
    assert {c["planner"] for c in man["configurations"]} == {"DE", "A*", "ArchiveProbe", "QSMODE"}
    assert man["environment"]["python"] and man["config_digest"] == resolve(_config()).config_digest
    assert man["check_runs"] and all(c["study"] == "main" for c in man["check_runs"])


def test_matching_jobs_come_from_the_archive_and_give_the_same_table(made, tmp_path):
    root, runs, archive = made
    exp = resolve(_config(experiment="archtest2", reference_archive=str(archive)))
    assert exp.reuse.reused == [j.key for j in exp.jobs] and not exp.reuse.reasons
    write_reuse_plan(exp, tmp_path / "reused.json")
    df = aggregate_files(_run_all(exp, tmp_path), tmp_path / "runs.parquet", plan=tmp_path / "reused.json")
    full = pd.read_parquet(runs)
    assert list(df.columns) == list(full.columns)
    same = full.drop(columns=["path_x", "path_y"])
    pd.testing.assert_frame_equal(df.drop(columns=["path_x", "path_y"]), same)


def test_a_changed_setting_or_a_new_planner_runs_and_the_rest_is_reused(made, tmp_path):
    root, runs, archive = made
    exp = resolve(_config(experiment="archtest3", reference_archive=str(archive),
                          planners=["DE", "A*", "ArchiveProbe", "GA"], planner_settings={"DE": {"F": 0.7}}))
    ran = set(exp.reuse.reasons)
    assert ran == {j.key for j in exp.jobs if j.planner in ("DE", "GA")}
    assert "settings" in exp.reuse.reasons[next(k for k in ran if "/DE/" in k)]
    assert "not in the archive" in exp.reuse.reasons[next(k for k in ran if "/GA/" in k)]
    write_reuse_plan(exp, tmp_path / "reused.json")
    files = _run_all(exp, tmp_path)
    assert len(files) == 2
    df = aggregate_files(files, tmp_path / "runs.parquet", plan=tmp_path / "reused.json")
    full = pd.read_parquet(runs)
    # the jobs' order is the experiment's; the reused planners' rows are the archive's
    assert list(df["planner"].drop_duplicates()) == ["DE", "A*", "ArchiveProbe", "GA", "QSMODE"]
    for p in ("A*", "ArchiveProbe", "QSMODE"):
        assert df.loc[df["planner"] == p, "cost"].tolist() == full.loc[full["planner"] == p, "cost"].tolist()
    assert df.loc[df["planner"] == "DE", "settings"].map(lambda s: json.loads(s)["F"]).eq(0.7).all()
    # the figures draw the planners that ran (the changed and the new one) whatever their rank
    assert exp.ranked_against_archive() == ["DE", "GA"]
    assert resolve(_config(experiment="archtest3b", planners=["DE", "GA"])).ranked_against_archive() == []


def test_a_planner_whose_code_changed_runs_again(made, plugin):
    root, runs, archive = made
    before = plugin.read_text()
    try:
        plugin.write_text(before.replace('{"batch": 8}', '{"batch": 8}  # tuned later'))
        exp = resolve(_config(experiment="archtest4", reference_archive=str(archive)))
        assert set(exp.reuse.reasons) == {j.key for j in exp.jobs if j.planner == "ArchiveProbe"}
        assert all("code changed" in why for why in exp.reuse.reasons.values())
        with pytest.raises(ConfigError, match="ArchiveProbe.*code changed"):
            resolve(_config(experiment="archtest4", reference_archive={"path": str(archive), "only": ["DE"]}))
        # the staleness check compares such a planner's runs but does not count them against the archive
        lines = []
        n, bad = check(archive, sample=1000, seed=0, log=lines.append)
        assert bad == 0 and any("ArchiveProbe" in s and "code changed" in s for s in lines)
    finally:
        plugin.write_text(before)
    exp = resolve(_config(experiment="archtest4", reference_archive={"path": str(archive), "only": ["DE"]}))
    assert not exp.reuse.reasons


def test_only_names_a_planner_registered_by_name_only(made):
    root, runs, archive = made
    exp = resolve(_config(experiment="archtest5", reference_archive={"path": str(archive), "only": ["CMAES-cma"]}))
    assert [j.planner for j in exp.jobs if not exp.reused(j.key)] == ["CMAES-cma"]
    assert exp.ranked_against_archive() == ["CMAES-cma"]


def test_other_software_or_cpu_means_nothing_is_reused(made, tmp_path):
    root, runs, archive = made
    a = _copy(archive, tmp_path)
    man = json.loads((a / "manifest.json").read_text())
    man["environment"]["numpy"] = "1.0.0"
    (a / "manifest.json").write_text(json.dumps(man))
    exp = resolve(_config(experiment="archtest6", reference_archive=str(a)))
    assert not exp.reuse.reused and all("numpy 1.0.0 there" in w for w in exp.reuse.reasons.values())
    n, bad = check(a, sample=3, seed=1, log=lambda *x: None)
    assert (n, bad) == (0, 0)
    man["environment"]["numpy"] = json.loads((archive / "manifest.json").read_text())["environment"]["numpy"]
    man["environment"]["cpu_kind"] = "some-other-cpu"
    (a / "manifest.json").write_text(json.dumps(man))
    assert not resolve(_config(experiment="archtest6", reference_archive=str(a))).reuse.reused
    exp = resolve(_config(experiment="archtest6", reference_archive={"path": str(a), "any_cpu": True}))
    assert not exp.reuse.reasons
    # with 'only', the refusal says the CPU kind is the reason and how to take the runs anyway
    with pytest.raises(ConfigError, match=r"cpu_kind some-other-cpu there.*any_cpu: true"):
        resolve(_config(experiment="archtest6", reference_archive={"path": str(a), "only": ["DE"]}))


def test_the_staleness_check_reruns_archived_runs_and_catches_a_changed_result(made, tmp_path):
    root, runs, archive = made
    lines = []
    n, bad = check(archive, sample=4, seed=3, log=lines.append)
    assert n == 4 and bad == 0 and sum("same" in s for s in lines) == 4
    # an archived result that this code does not give: the check names it
    a = _copy(archive, tmp_path)
    man = json.loads((a / "manifest.json").read_text())
    df = pd.read_parquet(a / "runs.parquet")
    for cand in man["check_runs"]:
        i = df.index[(df["planner"] == cand["planner"]) & (df["map"] == cand["map"]) & (df["run"] == cand["run"])
                     & (df["study"] == "main")]
        df.loc[i, "cost"] = df.loc[i, "cost"] * (1 + 1e-12)
    df.to_parquet(a / "runs.parquet", index=False)
    from rp2b.archive import _file_sha256
    man["runs_sha256"] = _file_sha256(a / "runs.parquet")
    (a / "manifest.json").write_text(json.dumps(man))
    lines = []
    n, bad = check(a, sample=3, seed=5, log=lines.append)
    assert n == 3 and bad == 3 and sum("STALE" in s and "cost" in s for s in lines) == 3


def test_a_damaged_or_foreign_archive_is_refused_naming_the_file_and_the_mismatch(made, tmp_path):
    root, runs, archive = made
    a = _copy(archive, tmp_path)
    # a truncated runs file: its digest is not the manifest's
    data = (a / "runs.parquet").read_bytes()
    (a / "runs.parquet").write_bytes(data[: len(data) // 2])
    with pytest.raises(ArchiveError, match=r"runs\.parquet: its sha256 .* a changed or foreign file"):
        load_archive(a).runs()
    exp = resolve(_config(experiment="archtest7", reference_archive=str(a)))
    write_reuse_plan(exp, tmp_path / "reused.json")
    with pytest.raises(ArchiveError, match="runs.parquet"):
        aggregate_files([], tmp_path / "out.parquet", plan=tmp_path / "reused.json")
    # a foreign manifest
    (a / "manifest.json").write_text(json.dumps({"format": "something-else/2"}))
    with pytest.raises(ConfigError, match=r"manifest\.json: field 'format' is 'something-else/2'"):
        resolve(_config(experiment="archtest7", reference_archive=str(a)))
    man = json.loads((archive / "manifest.json").read_text())
    del man["configurations"][0]["code"]
    (a / "manifest.json").write_text(json.dumps(man))
    with pytest.raises(ConfigError, match=r"field 'configurations\[0\]\.code'"):
        resolve(_config(experiment="archtest7", reference_archive=str(a)))
    (a / "manifest.json").write_text("{not json")
    with pytest.raises(ConfigError, match="manifest.json: not valid JSON"):
        resolve(_config(experiment="archtest7", reference_archive=str(a)))
    with pytest.raises(ConfigError, match="no such archive folder"):
        resolve(_config(experiment="archtest7", reference_archive=str(tmp_path / "nowhere")))
    # an archive of another experiment (other seeds): nothing matches, and rows cannot pass for it
    exp = resolve(_config(experiment="archtest7", base_seed=12, reference_archive=str(archive)))
    assert not exp.reuse.reused


def test_an_archive_is_made_from_a_finished_experiment_only(made, tmp_path):
    root, runs, archive = made
    df = pd.read_parquet(runs)
    df.iloc[1:].to_parquet(tmp_path / "part.parquet", index=False)
    with pytest.raises(ArchiveError, match="has 1 of its 2 runs|has 3 of its 4 runs"):
        make_archive(tmp_path / "part.parquet", resolve(_config()), tmp_path / "a")


def test_the_job_arguments_are_those_of_an_experiment_without_an_archive(made):
    root, runs, archive = made
    plain, archived = resolve(_config()), resolve(_config(reference_archive=str(archive)))
    assert [job_command_args(plain, j) for j in plain.jobs] == [job_command_args(archived, j) for j in archived.jobs]


def test_making_an_archive_checks_one_run_of_every_configuration(made, tmp_path):
    """``archive make`` re-runs the fastest run of each configuration (a warm-start job's cold run)
    and compares it: a record another commit wrote with a setting since removed still compares
    by its outcome; a record that is not what the code gives is named."""
    from rp2b.archive import _file_sha256, check_each_configuration
    root, runs, archive = made
    n, bad = check_each_configuration(archive, log=lambda *x: None)
    assert (n, bad) == (4, 0)                       # DE, A*, ArchiveProbe and the warm-start QSMODE
    a = _copy(archive, tmp_path)
    df = pd.read_parquet(a / "runs.parquet")
    de = df.index[df["planner"] == "DE"]
    df.loc[de, "settings"] = df.loc[de, "settings"].map(lambda s: json.dumps({**json.loads(s), "gone": 1}))
    qs = df.index[(df["planner"] == "QSMODE") & (df["variant"] == "cold")]
    df.loc[qs, "cost"] = df.loc[qs, "cost"] + 1.0
    df.to_parquet(a / "runs.parquet", index=False)
    man = json.loads((a / "manifest.json").read_text())
    man["runs_sha256"] = _file_sha256(a / "runs.parquet")
    (a / "manifest.json").write_text(json.dumps(man))
    lines = []
    n, bad = check_each_configuration(a, log=lines.append)
    assert (n, bad) == (4, 1)
    assert any("DIFFERS warm_start/QSMODE/" in s and "cost" in s for s in lines)
    assert any("same    main/DE/" in s for s in lines)


def test_compare_names_the_runs_of_a_second_run_that_differ(made, tmp_path):
    from rp2b.archive import compare_runs
    from rp2b.cli import main as cli_main
    root, runs, archive = made
    out: list[str] = []
    assert compare_runs(runs, archive, log=out.append) == (len(pd.read_parquet(runs)), 0)
    assert "0 only in" in out[1] and "0 differ" in out[2]
    # a second run in which one DE run ended elsewhere, one A* run took other iterations, one run is missing
    df = pd.read_parquet(runs)
    de = df.index[(df.planner == "DE") & (df.study == "main")][0]
    df.loc[de, "cost"] = df.loc[de, "cost"] + 1e-12
    astar = df.index[df.planner == "A*"][0]
    df.loc[astar, "iterations"] += 1
    df = df.drop(df.index[(df.planner == "ArchiveProbe")][:1])
    other = tmp_path / "second.parquet"
    df.to_parquet(other)
    out = []
    n, bad = compare_runs(other, archive, log=out.append)
    assert (n, bad) == (len(df), 2)
    assert "1 only in the archive" in out[1] and "2 differ:" in out[2]
    lines = [line.split() for line in out[3:]]
    assert [(w[0], w[1], w[2]) for w in lines] == [("main", "A*", "1"), ("main", "DE", "1")]
    # the command: exit 1 when any run differs, 0 when none
    assert cli_main(["archive", "compare", str(other), str(archive)]) == 1
    assert cli_main(["archive", "compare", str(runs), str(archive)]) == 0
    with pytest.raises(SystemExit):
        cli_main(["archive", "compare", str(runs)])
    assert cli_main(["archive", "compare", str(tmp_path / "none.parquet"), str(archive)]) == 2
