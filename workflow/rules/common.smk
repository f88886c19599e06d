# Config validation, the job list and the target helpers. The logic lives in
# rp2b.pipeline (importable and tested without Snakemake).
import hashlib
import json
import shlex
import sys

from snakemake.utils import validate

from rp2b.pipeline import ConfigError, job_command_args, resolve, write_reuse_plan, write_suites


validate(config, schema="../schemas/config.schema.yaml")

try:
    EXP = resolve(config, base_dir=workflow.basedir)
except ConfigError as e:
    raise WorkflowError(f"invalid configuration: {e}")

if EXP.reuse is not None:
    # which jobs the reference archive holds, and why the others run
    print(EXP.reuse.summary(EXP), file=sys.stderr)

OUT = f"results/{EXP.name}"
LOGS = f"logs/{EXP.name}"
STUDIES = sorted({j.study for j in EXP.jobs})
JOB_KEYS = {s: EXP.job_keys(s) for s in STUDIES}


wildcard_constraints:
    study="|".join(STUDIES) or "main",
    chunk="|".join(sorted({j.chunk for j in EXP.jobs})) or "none",


def job_outputs(study=None):
    """The outputs of the jobs that run (not those taken from a reference archive)."""
    keys = EXP.job_keys(study)
    return [f"{OUT}/jobs/{k}.json" for k in keys if not EXP.reused(k)]


def archive_inputs():
    """The reference archive's files, when the experiment takes jobs from one."""
    if EXP.reuse is None or not EXP.reuse.reused:
        return []
    return [f"{EXP.reuse.archive}/manifest.json", f"{EXP.reuse.archive}/runs.parquet"]


def reuse_digest():
    return hashlib.sha256(json.dumps(EXP.reuse.to_dict(EXP) if EXP.reuse else None, sort_keys=True)
                          .encode()).hexdigest()[:16]


def job_args(wildcards):
    job = EXP.job(f"{wildcards.study}/{wildcards.name}/{wildcards.chunk}")
    return shlex.join(job_command_args(EXP, job, jobs_dir=f"{OUT}/jobs"))


def same_runs_input(wildcards):
    """The output of the main-study job whose runs this job's are (Job.same_as), or nothing."""
    job = EXP.job(f"{wildcards.study}/{wildcards.name}/{wildcards.chunk}")
    return [f"{OUT}/jobs/{job.same_as}.json"] if job.same_as else []


def run_dir(wildcards):
    return f"{OUT}/runs/{wildcards.study}/{wildcards.name}"


def plugins_env(wildcards):
    return shlex.quote(",".join(EXP.plugins))


def highlight_arg():
    """``--highlight P1,P2`` for the figures: the planners ranked against a reference archive."""
    names = EXP.ranked_against_archive()
    return f" --highlight {shlex.quote(','.join(names))}" if names else ""


def suites_digest():
    return hashlib.sha256(json.dumps(EXP.suites, sort_keys=True).encode()).hexdigest()[:16]


def all_targets():
    return [f"{OUT}/runs.parquet", f"{OUT}/stats", f"{OUT}/tables", f"{OUT}/figures", f"{OUT}/report.html"]
