"""A truncated or damaged job output stops the aggregation with an error that names the file and
says how to redo the job; redoing it reads the finished runs back from their records."""
import json
import subprocess
import sys

import pytest

from rp2b.aggregate import JobOutputError, aggregate_files, read_job_output
from rp2b.batch import run_job
from rp2b.maps import get_map


@pytest.fixture
def job(tmp_path):
    out = tmp_path / "jobs" / "main" / "DE" / "M1.json"
    out.parent.mkdir(parents=True)
    run_job("DE", [get_map("M1")], [0, 1], base_seed=3, budget_scale=0.01, run_dir=tmp_path / "runs",
            out=out, log=open("/dev/null", "w"))
    return out


def test_a_good_job_output_aggregates(job, tmp_path):
    df = aggregate_files([job], tmp_path / "runs.parquet")
    assert len(df) == 2 and set(df["run"]) == {0, 1}


@pytest.mark.parametrize("damage, words", [
    (lambda t: t[: len(t) // 2], "invalid JSON"),          # truncated copy
    (lambda t: "", "empty file"),                           # a full disk
    (lambda t: "[1, 2]", "entry 0 is a int"),               # not a job's output
    (lambda t: json.dumps([{"planner": "DE"}]), "lacks the field(s) map, seed, status"),
])
def test_a_damaged_job_output_names_the_file_and_the_way_to_redo_it(job, tmp_path, damage, words):
    job.write_text(damage(job.read_text()))
    with pytest.raises(JobOutputError) as e:
        aggregate_files([job], tmp_path / "runs.parquet")
    msg = str(e.value)
    assert str(job) in msg and words in msg and f"rm {job}" in msg
    assert not (tmp_path / "runs.parquet").exists()
    # the command line: exit 2, the message on stderr, no traceback
    r = subprocess.run([sys.executable, "-m", "rp2b", "aggregate", str(tmp_path / "runs.parquet"), str(job)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and str(job) in r.stderr and "Traceback" not in r.stderr


def test_binary_garbage_is_reported_too(job, tmp_path):
    job.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(JobOutputError, match="not text"):
        read_job_output(job)


def test_redoing_the_deleted_job_reads_its_runs_back(job, tmp_path):
    before = read_job_output(job)
    job.write_text(job.read_text()[:10])
    job.unlink()                                           # what the error message says to do
    log = tmp_path / "log.txt"
    with open(log, "w") as fh:
        run_job("DE", [get_map("M1")], [0, 1], base_seed=3, budget_scale=0.01, run_dir=tmp_path / "runs",
                out=job, log=fh)
    assert log.read_text().count("already done") == 2       # nothing was run again
    assert read_job_output(job) == before
