"""The resumable JSON-lines log of the study scripts, and reading finished run records back."""
from rp2b.runlog import RunLog


def test_runs_are_appended_and_read_back_on_resume(tmp_path):
    f = tmp_path / "sub" / "runs.jsonl"
    key = lambda d: (d["map"], d["run"])        # noqa: E731
    log = RunLog(f, key, resume=False)
    log.add({"map": "M1", "run": 0, "cost": 1.5})
    log.add({"map": "M1", "run": 1, "cost": 2.5})
    assert len(f.read_text().splitlines()) == 2
    again = RunLog(f, key, resume=True)
    assert again.done == {("M1", 0): {"map": "M1", "run": 0, "cost": 1.5},
                          ("M1", 1): {"map": "M1", "run": 1, "cost": 2.5}}
    fresh = RunLog(f, key, resume=False)         # without resume the study starts afresh
    assert fresh.done == {} and not f.exists()


def test_finished_records_skip_a_record_being_written(tmp_path):
    import json

    from rp2b.aggregate import finished_records
    from rp2b.runner import run
    r = run("DE", "M1", 3, budget_scale=0.01)
    (tmp_path / "M1").mkdir()
    (tmp_path / "M1" / "run0.json").write_text(json.dumps(r.to_dict()))
    (tmp_path / "M1" / "run1.json").write_text('{"planner": "DE", "co')      # still being written
    df = finished_records(tmp_path)
    assert len(df) == 1 and df["planner"].iloc[0] == "DE" and df["cost"].iloc[0] == r.cost
    assert finished_records(tmp_path / "none").empty
