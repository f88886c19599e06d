"""The resumable JSON-lines log of the study scripts."""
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
