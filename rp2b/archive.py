"""An archive of an experiment's runs, and taking runs from it instead of running them again.

Every planner's runs are seeded and bit-for-bit repeatable on one kind of CPU, so the runs of a
finished experiment stay valid as long as the code each planner runs, its settings and the software
under it are the same. An archive keeps them (docs/architecture.md, "The run archive"):

- ``runs.parquet``: the experiment's tidy table (:mod:`rp2b.aggregate`), every run, with its final
  cost, length, violation, success, budget, FEs, iterations, wall time, seed and settings; its
  convergence trace on the budget grid where a study's statistics read it (:data:`TRACE_STUDIES`);
  the path only of the run whose cost is the median of its (study, variant, planner, map), the one
  the path figures draw (:func:`rp2b.aggregate.median_run`), in :data:`PATH_STUDIES`.
- ``manifest.json``: the format, the commit and experiment config it was made from (and the config's
  digest), the software and CPU (:func:`rp2b.fingerprint.environment`), the digest of
  ``runs.parquet``, and per configuration (study, planner, variant) its configuration digest (the
  resolved settings, budget, cost options, seeds; :func:`configuration_digest`), the fingerprint of
  the code its planner runs (:func:`rp2b.fingerprint.code_fingerprint`), its settings digests, maps
  and runs; and the fixed list of fast runs the staleness check draws from (:func:`check`).

An experiment names an archive with ``reference_archive:``; :func:`plan_reuse` then takes a job
from it when its configuration digest and code fingerprint equal the archived ones, the software and
CPU are the archive's, and the archive holds all of the job's maps and runs. Any other job runs.

    python -m rp2b archive make results/paper/runs.parquet config/paper.yaml --out archive/paper
    python -m rp2b archive check archive/paper [--sample 6] [--seed S]
    python -m rp2b archive show archive/paper
    python -m rp2b archive compare results/paper/runs.parquet archive/paper
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .aggregate import median_run, records_to_frame
from .fingerprint import code_fingerprint, environment
from .pipeline import Experiment, Job

__all__ = ["FORMAT", "ArchiveError", "Archive", "ReusePlan", "configuration_digest", "configuration_key",
           "make_archive", "load_archive", "plan_reuse", "archive_rows", "job_rows", "check", "check_each_configuration",
           "compare_runs", "RUN_KEY",
           "CHECK_CANDIDATES_PER_PLANNER", "FAST_RUN_S"]

FORMAT = "rp2b-archive/1"
RUNS_FILE = "runs.parquet"
MANIFEST_FILE = "manifest.json"
#: The staleness check's candidates: main-study runs that took at most this many seconds...
FAST_RUN_S = 0.5
#: ... at most this many per planner, chosen once when the archive is made (seeded).
CHECK_CANDIDATES_PER_PLANNER = 8
#: The studies whose runs keep their convergence trace in the archive: those whose statistics and
#: figures read traces (the anytime views, Page's test, the rl study's and the warm start's
#: best-so-far); the sensitivity and fidelity studies are summarised by their final costs.
TRACE_STUDIES = ("main", "rl", "warm_start")
#: The studies whose median runs keep their path (the path figures: the main study's, the rl study's).
PATH_STUDIES = ("main", "rl")
#: Record fields that differ between two runs of the same seeded configuration.
CLOCK_COLUMNS = ("wall_time", "versions", "experiment")


class ArchiveError(ValueError):
    """An archive that cannot be used: the file and what is wrong with it."""

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path, self.problem = Path(path), problem
        super().__init__(f"{path}: {problem}")


def configuration_key(job: Job) -> str:
    """A configuration's name in the archive: study/planner/variant."""
    return f"{job.study}/{job.planner}/{job.variant}"


def _digest(obj: Any, n: int = 16) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:n]


def _file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _maps_digest(exp: Experiment) -> str:
    from .maps import builtin_maps, load_maps
    pool = load_maps(Path(exp.base_dir) / exp.maps_file) if exp.maps_file else builtin_maps()
    return _digest({m: repr(pool[m]) for m in sorted(pool)})


def configuration_digest(exp: Experiment, job: Job, maps_digest: str = "") -> str:
    """What determines a job's runs beside the code: the planner, its resolved settings, the study and
    variant, the budget, the cost options, the seeds (base seed, seed name, warm-start pairs) and
    the maps' definitions."""
    from .registry import REGISTRY
    settings = dict(REGISTRY[job.planner](**job.settings).settings)
    return _digest({"planner": job.planner, "study": job.study, "variant": job.variant, "settings": settings,
                    "budget_scale": exp.budget_scale, "cost": exp.cost, "base_seed": exp.base_seed,
                    "seed_key": job.seed_key, "warm_start": job.warm_start, "maps": maps_digest})


def _run_indices(job: Job) -> list[int]:
    from .batch import parse_runs
    return parse_runs(job.runs)


def job_rows(df: pd.DataFrame, job: Job) -> pd.Series:
    """A boolean mask of ``df``'s rows that are ``job``'s runs (a warm-start job's cold and warm runs)."""
    variants = ["cold", "warm"] if job.warm_start else [job.variant]
    return ((df["study"] == job.study) & (df["planner"] == job.planner) & df["variant"].isin(variants)
            & df["map"].isin(job.maps) & df["run"].isin(_run_indices(job)))


def _expected_rows(job: Job) -> int:
    return len(job.maps) * len(_run_indices(job)) * (2 if job.warm_start else 1)


def _git_commit(cwd: Path) -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd,
                               capture_output=True, text=True, check=True).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _archived_lists(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with the path emptied in every run but the median-cost one of its (study, variant,
    planner, map) in :data:`PATH_STUDIES`, and the trace emptied outside :data:`TRACE_STUDIES`."""
    keep = np.zeros(len(df), dtype=bool)
    d = df.set_axis(pd.RangeIndex(len(df)))
    for _, g in d[d["study"].isin(PATH_STUDIES)].groupby(["study", "variant", "planner", "map"], sort=False):
        r = median_run(g)
        if r is not None:
            keep[r.name] = True
    out = df.copy()
    no_trace = ~df["study"].isin(TRACE_STUDIES).to_numpy()
    for cols, empty in ((("path_x", "path_y"), ~keep), (("trace_fes", "trace_best"), no_trace)):
        for c in cols:
            col = out[c].to_numpy(dtype=object).copy()
            for i in np.flatnonzero(empty):
                col[i] = []
            out[c] = col
    return out


def _check_candidates(df: pd.DataFrame) -> list[dict]:
    """The fixed list the staleness check draws from: main-study runs of fast planners (at most
    :data:`FAST_RUN_S` s each), at most :data:`CHECK_CANDIDATES_PER_PLANNER` per planner, chosen
    with a fixed seed."""
    rng = np.random.default_rng(20251)
    fast = df[(df["study"] == "main") & (df["status"] == "ok") & (df["wall_time"] <= FAST_RUN_S)]
    out = []
    for planner, g in fast.groupby("planner", sort=True):
        take = rng.choice(len(g), size=min(CHECK_CANDIDATES_PER_PLANNER, len(g)), replace=False)
        for i in sorted(take):
            r = g.iloc[int(i)]
            out.append({"study": r["study"], "planner": planner, "variant": r["variant"], "map": r["map"],
                        "run": int(r["run"]), "seed": int(r["seed"])})
    return out


def make_archive(runs: str | Path, exp: Experiment, out: str | Path, *, config_path: str = "",
                 commit: str | None = None) -> dict:
    """Write the archive of an experiment's finished runs (``runs``: its ``runs.parquet``) to the
    folder ``out``; every job of ``exp`` must have all its runs there. Returns the manifest."""
    from .registry import REGISTRY
    runs, out = Path(runs), Path(out)
    # the commit before anything is written (an archive in the work tree is a tracked file)
    commit = commit if commit is not None else _git_commit(Path(__file__).resolve().parent.parent)
    df = pd.read_parquet(runs)
    maps_digest = _maps_digest(exp)
    in_jobs = np.zeros(len(df), dtype=bool)
    configs: dict[str, dict] = {}
    for job in exp.jobs:
        mask = job_rows(df, job).to_numpy()
        if int(mask.sum()) != _expected_rows(job):
            raise ArchiveError(runs, f"job {job.key} has {int(mask.sum())} of its {_expected_rows(job)} runs: "
                                     "an archive is made from a finished experiment")
        in_jobs |= mask
        key = configuration_key(job)
        c = configs.setdefault(key, {
            "study": job.study, "planner": job.planner, "variant": job.variant,
            "configuration": configuration_digest(exp, job, maps_digest),
            "code": code_fingerprint(REGISTRY[job.planner]), "maps": [], "runs": _run_indices(job),
            "warm_start": job.warm_start, "rows": 0, "settings_digests": []})
        if c["runs"] != _run_indices(job):
            raise ArchiveError(runs, f"configuration {key}: its jobs have different runs")
        c["maps"] += [m for m in job.maps if m not in c["maps"]]
        c["rows"] += _expected_rows(job)
        c["settings_digests"] = sorted(set(c["settings_digests"]) | set(df.loc[mask, "settings_digest"]))
    arch = _archived_lists(df[in_jobs].reset_index(drop=True))
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / (RUNS_FILE + ".tmp")
    arch.to_parquet(tmp, index=False, compression="zstd", compression_level=19)
    tmp.replace(out / RUNS_FILE)
    manifest = {
        "format": FORMAT,
        "experiment": exp.name,
        "config": config_path,
        "config_digest": exp.config_digest,
        "commit": commit,
        "made": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "environment": environment(),
        "maps_digest": maps_digest,
        "runs_file": RUNS_FILE,
        "runs_sha256": _file_sha256(out / RUNS_FILE),
        "rows": int(len(arch)),
        "configurations": [configs[k] for k in sorted(configs)],
        "check_runs": _check_candidates(arch),
    }
    (out / MANIFEST_FILE).write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return manifest


@dataclass
class Archive:
    path: Path
    manifest: dict
    configurations: dict[str, dict] = field(default_factory=dict)

    @property
    def runs_path(self) -> Path:
        return self.path / self.manifest["runs_file"]

    def runs(self) -> pd.DataFrame:
        """The archived runs, after checking the file is the one the manifest names."""
        p = self.runs_path
        if not p.is_file():
            raise ArchiveError(p, "missing (the manifest names it as the archive's runs)")
        sha = _file_sha256(p)
        if sha != self.manifest["runs_sha256"]:
            raise ArchiveError(p, f"its sha256 is {sha[:16]}..., the manifest's runs_sha256 is "
                                  f"{self.manifest['runs_sha256'][:16]}...: a changed or foreign file")
        try:
            df = pd.read_parquet(p)
        except Exception as e:  # noqa: BLE001 - pyarrow raises several kinds for a damaged file
            raise ArchiveError(p, f"not a readable Parquet table ({type(e).__name__}: {e})") from None
        if len(df) != self.manifest["rows"]:
            raise ArchiveError(p, f"{len(df)} rows, the manifest says {self.manifest['rows']}")
        return df


_MANIFEST_FIELDS = {"format": str, "experiment": str, "config_digest": str, "commit": str, "environment": dict,
                    "maps_digest": str, "runs_file": str, "runs_sha256": str, "rows": int,
                    "configurations": list, "check_runs": list}
_CONFIG_FIELDS = {"study": str, "planner": str, "variant": str, "configuration": str, "code": str,
                  "maps": list, "runs": list, "warm_start": bool, "rows": int}


def load_archive(path: str | Path) -> Archive:
    """Read and check an archive's manifest (:class:`ArchiveError` names the file and the field)."""
    path = Path(path)
    mf = path / MANIFEST_FILE
    if not path.is_dir():
        raise ArchiveError(path, "no such archive folder (expected a folder with manifest.json and runs.parquet)")
    try:
        manifest = json.loads(mf.read_text())
    except FileNotFoundError:
        raise ArchiveError(mf, "missing: an archive folder holds manifest.json beside runs.parquet") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ArchiveError(mf, f"not valid JSON ({e})") from None
    if not isinstance(manifest, dict):
        raise ArchiveError(mf, f"expected a JSON object, got {type(manifest).__name__}")
    if manifest.get("format") != FORMAT:
        raise ArchiveError(mf, f"field 'format' is {manifest.get('format')!r}, expected {FORMAT!r} "
                               "(not an rp2b archive, or one of another format)")
    for k, t in _MANIFEST_FIELDS.items():
        if not isinstance(manifest.get(k), t) or (t is int and isinstance(manifest.get(k), bool)):
            raise ArchiveError(mf, f"field '{k}': expected {t.__name__}, got {manifest.get(k)!r:.60}")
    configs = {}
    for i, c in enumerate(manifest["configurations"]):
        for k, t in _CONFIG_FIELDS.items():
            if not isinstance(c, dict) or not isinstance(c.get(k), t):
                raise ArchiveError(mf, f"field 'configurations[{i}].{k}': expected {t.__name__}, "
                                       f"got {(c.get(k) if isinstance(c, dict) else c)!r:.60}")
        configs[f"{c['study']}/{c['planner']}/{c['variant']}"] = c
    return Archive(path=path, manifest=manifest, configurations=configs)


@dataclass
class ReusePlan:
    """Which jobs of an experiment come from the archive (``reused``: job keys) and why each other
    job runs (``reasons``: job key -> reason)."""
    archive: str | None = None
    runs_sha256: str = ""
    reused: list[str] = field(default_factory=list)
    reasons: dict[str, str] = field(default_factory=dict)

    def to_dict(self, exp: Experiment) -> dict:
        """The aggregation's plan: every job in the experiment's order, from the archive or run."""
        keep = set(self.reused)
        return {"archive": self.archive, "runs_sha256": self.runs_sha256,
                "jobs": [{"key": j.key, "source": "archive" if j.key in keep else "run", "study": j.study,
                          "planner": j.planner, "variant": j.variant, "maps": list(j.maps), "runs": j.runs,
                          "warm_start": j.warm_start, "seed_key": j.seed_key} for j in exp.jobs],
                "base_seed": exp.base_seed}

    def summary(self, exp: Experiment) -> str:
        if not self.archive:
            return "no reference archive"
        n = len(self.reused)
        lines = [f"reference archive {self.archive}: {n} of {len(exp.jobs)} jobs taken from it, "
                 f"{len(exp.jobs) - n} to run"]
        by_reason: dict[str, list[str]] = {}
        for k, why in self.reasons.items():
            by_reason.setdefault(why, []).append(k)
        for why, keys in sorted(by_reason.items()):
            names = sorted({"/".join(k.split("/")[:2]) for k in keys})
            lines.append(f"  runs ({why}): {', '.join(names[:8])}{' ...' if len(names) > 8 else ''}")
        return "\n".join(lines)


def plan_reuse(exp: Experiment, archive: Archive, *, any_cpu: bool = False) -> ReusePlan:
    """Decide, job by job, whether ``exp`` takes its runs from ``archive`` (module docstring)."""
    from .registry import REGISTRY
    plan = ReusePlan(archive=str(archive.path), runs_sha256=archive.manifest["runs_sha256"])
    here, there = environment(), dict(archive.manifest["environment"])
    if any_cpu:
        here.pop("cpu_kind", None)
        there.pop("cpu_kind", None)
    env_diff = sorted(k for k in set(here) | set(there) if here.get(k) != there.get(k))
    maps_digest = _maps_digest(exp)
    code: dict[str, str] = {}

    def fingerprint(planner: str) -> str:
        if planner not in code:
            code[planner] = code_fingerprint(REGISTRY[planner])
        return code[planner]

    for job in exp.jobs:
        c = archive.configurations.get(configuration_key(job))
        if env_diff:
            why = "software or CPU differs from the archive's: " + ", ".join(
                f"{k} {there.get(k, '-')} there, {here.get(k, '-')} here" for k in env_diff)
        elif archive.manifest["maps_digest"] != maps_digest:
            why = "the maps differ from the archive's"
        elif c is None:
            why = "not in the archive"
        elif c["configuration"] != configuration_digest(exp, job, maps_digest):
            why = "settings, budget, cost options or seeds differ from the archive's"
        elif c["code"] != fingerprint(job.planner):
            why = "its code changed since the archive was made"
        elif not set(job.maps) <= set(c["maps"]) or not set(_run_indices(job)) <= set(c["runs"]):
            why = "the archive lacks some of its maps or runs"
        else:
            plan.reused.append(job.key)
            continue
        plan.reasons[job.key] = why
    return plan


def archive_rows(archive_df: pd.DataFrame, job: Job, base_seed: int, where: str | Path = "archive") -> pd.DataFrame:
    """The archived runs of ``job``, in the archive's order, after checking they are all there and
    carry the seeds the job would use."""
    from .batch import run_seed
    rows = archive_df[job_rows(archive_df, job)]
    if len(rows) != _expected_rows(job):
        raise ArchiveError(where, f"job {job.key}: {len(rows)} of its {_expected_rows(job)} runs are in the archive")
    for r in rows[["planner", "map", "run", "variant", "seed"]].itertuples(index=False):
        want = run_seed(base_seed, r.planner, r.map, int(r.run), seed_key=job.seed_key, warm=r.variant == "warm")
        if int(r.seed) != want:
            raise ArchiveError(where, f"job {job.key}: map {r.map} run {r.run} has seed {r.seed}, the job's is {want}")
    return rows


# --- the staleness check ---------------------------------------------------------------------------

def _comparable_row(row: dict) -> dict:
    out = {}
    for k, v in row.items():
        if k in CLOCK_COLUMNS:
            continue
        if k == "info":
            info = json.loads(v) if isinstance(v, str) else dict(v or {})
            v = {a: b for a, b in info.items() if not a.endswith("_time")}
        elif isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, float) and np.isnan(v):
            v = None
        out[k] = v
    return out


def _rerun(stored: dict, tmp: Path) -> list[str]:
    """Run the archived run ``stored`` (a row) again with its settings; the outcome fields that differ
    (the path and trace where the archive keeps them; a cold warm-start run saves its model to a
    temporary file here)."""
    from .runner import run
    from .registry import get_planner
    # settings a planner has lost since the record was written are left out (were they not at the
    # value that keeps the runs, the outcome would differ)
    known = get_planner(stored["planner"]).defaults
    settings = {k: v for k, v in json.loads(stored["settings"]).items() if k in known}
    # the outcome is compared, not the settings: a record written before a setting was added holds
    # no value for it, and the configuration digest (of the settings the code resolves now) decides reuse
    skip = {"settings", "settings_digest"}
    if settings.get("save_model_path"):
        settings["save_model_path"] = str(tmp / "model")
    rec = run(stored["planner"], stored["map"], int(stored["seed"]), budget_scale=float(stored["budget_scale"]),
              settings=settings, **json.loads(stored["cost_options"])).to_dict()
    rec.update({"experiment": stored["experiment"], "study": stored["study"], "variant": stored["variant"],
                "run": int(stored["run"])})
    fresh = records_to_frame([rec]).iloc[0].to_dict()
    for cols in (("path_x", "path_y"), ("trace_fes", "trace_best")):
        if not len(stored[cols[0]]):       # not archived for this run
            for c in cols:
                fresh[c] = stored[c]
    a, b = _comparable_row(stored), _comparable_row(fresh)
    return [f"{k}: archive {a.get(k)!r:.40} now {b.get(k)!r:.40}"
            for k in sorted((set(a) | set(b)) - skip) if a.get(k) != b.get(k)]


def _environment_differs(arch: Archive, log) -> bool:
    here, there = environment(), arch.manifest["environment"]
    diff = sorted(k for k in set(here) | set(there) if here.get(k) != there.get(k))
    if diff:
        log(f"{arch.path}: not compared: the archive was made with " + ", ".join(
            f"{k} {there.get(k, '-')}" for k in diff) + ", this machine has " + ", ".join(
            f"{k} {here.get(k, '-')}" for k in diff) + " (seeded runs are bit-identical on one kind of CPU "
            "and one set of library versions)")
    return bool(diff)


def check(path: str | Path, *, sample: int = 6, seed: int | None = None, log=print) -> tuple[int, int]:
    """Re-run ``sample`` archived runs drawn (with ``seed``; a fresh one when None, printed) from the
    manifest's fixed list of fast runs, and compare each with the archive bit for bit. A run whose
    planner's code fingerprint is the archived one must give the archived record: if it does not,
    the archive is stale (the fingerprint missed a change that alters results) and it counts as
    differing. A run whose planner's code changed is compared too and reported, not counted: the
    pipeline runs such a planner's jobs again anyway. Returns (compared, differing)."""
    import tempfile
    from .registry import REGISTRY, load_all
    arch = load_archive(path)
    if _environment_differs(arch, log):
        return 0, 0
    load_all()
    df = arch.runs()
    cands = [c for c in arch.manifest["check_runs"] if c["planner"] in REGISTRY
             and f"{c['study']}/{c['planner']}/{c['variant']}" in arch.configurations]
    if seed is None:
        seed = int.from_bytes(hashlib.sha256(_dt.datetime.now().isoformat().encode()).digest()[:4], "little")
    rng = np.random.default_rng(seed)
    pick = [cands[int(i)] for i in sorted(rng.choice(len(cands), size=min(sample, len(cands)), replace=False))] \
        if cands else []
    log(f"{arch.path}: comparing {len(pick)} of its {len(arch.manifest['check_runs'])} check runs (--seed {seed})")
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for cand in pick:
            c = arch.configurations[f"{cand['study']}/{cand['planner']}/{cand['variant']}"]
            same_code = c["code"] == code_fingerprint(REGISTRY[cand["planner"]])
            m = df[(df["study"] == cand["study"]) & (df["planner"] == cand["planner"])
                   & (df["variant"] == cand["variant"]) & (df["map"] == cand["map"]) & (df["run"] == cand["run"])]
            if len(m) != 1:
                raise ArchiveError(arch.runs_path, f"check run {cand} is {len(m)} rows of the archive, expected 1")
            stored = m.iloc[0].to_dict()
            diffs = _rerun(stored, Path(tmp))
            name = f"{cand['planner']} {cand['map']} run {cand['run']} (seed {cand['seed']})"
            if diffs and same_code:
                bad += 1
                log(f"  STALE   {name}: its code fingerprint is the archived one, its record is not: "
                    + "; ".join(diffs[:4]))
            elif diffs:
                log(f"  changed {name}: its code changed since the archive was made and so did its record "
                    f"(its jobs run again): " + "; ".join(diffs[:4]))
            else:
                log(f"  same    {name}: cost {stored['cost']!r}"
                    + ("" if same_code else " (its code changed since the archive was made, its record did not)"))
    return len(pick), bad


def check_each_configuration(path: str | Path, *, log=print) -> tuple[int, int]:
    """Re-run one archived run of every configuration (its fastest finished run; a warm-start job's
    cold run, whose warm run needs the saved model) and compare it with the archive: made with the
    archive, this shows that the records are what the code stamped in the manifest gives, also
    for records written by an earlier commit of a run that went on in parts. Returns (compared,
    differing)."""
    import tempfile
    arch = load_archive(path)
    if _environment_differs(arch, log):
        return 0, 0
    df = arch.runs()
    ok = df[(df["status"] == "ok") & (df["variant"] != "warm")]
    bad = n = 0
    with tempfile.TemporaryDirectory() as tmp:
        for key, c in sorted(arch.configurations.items()):
            g = ok[(ok["study"] == c["study"]) & (ok["planner"] == c["planner"])
                   & (ok["variant"].isin(["cold"] if c["warm_start"] else [c["variant"]]))]
            if not len(g):
                log(f"  -       {key}: no finished run to compare")
                continue
            stored = g.loc[g["wall_time"].idxmin()].to_dict()
            diffs = _rerun(stored, Path(tmp))
            n += 1
            name = f"{key} {stored['map']} run {stored['run']}"
            if diffs:
                bad += 1
                log(f"  DIFFERS {name}: " + "; ".join(diffs[:4]))
            else:
                log(f"  same    {name}: cost {stored['cost']!r}")
    return n, bad


#: What names one run of an experiment: its study, planner, variant, map and run index.
RUN_KEY = ["study", "planner", "variant", "map", "run"]
#: What two runs of the same seed must share to be the same run (the archive keeps them for all).
_OUTCOME = ["cost", "fes_used", "iterations", "status"]


def compare_runs(runs: str | Path, path: str | Path, *, log=print) -> tuple[int, int]:
    """An experiment's runs (its runs.parquet) against an archive's, run by run (:data:`RUN_KEY`):
    which are in one only, whether the seeds are equal, and which runs' outcomes (final cost to the
    last bit, evaluations, iterations, status) differ, per (study, planner). The check of a whole
    second run of an experiment, on this machine or another (where the CPU kinds differ, the
    planners that call LAPACK may differ in the last bits). (matched runs, runs that differ)."""
    arch = load_archive(path)
    try:
        b = pd.read_parquet(runs, columns=RUN_KEY + ["seed"] + _OUTCOME)
    except (OSError, ValueError) as e:
        raise ArchiveError(runs, f"cannot be read as a runs table with the columns "
                                 f"{', '.join(RUN_KEY + ['seed'] + _OUTCOME)} ({e})") from None
    a = arch.runs()[RUN_KEY + ["seed"] + _OUTCOME]
    m = a.merge(b, on=RUN_KEY, suffixes=("_a", "_b"), how="outer", indicator=True)
    both = m[m["_merge"] == "both"]
    same_seed = both["seed_a"] == both["seed_b"]
    same = same_seed.copy()
    for c in _OUTCOME:
        x, y = both[f"{c}_a"], both[f"{c}_b"]
        same &= (x == y) | (x.isna() & y.isna())
    here, there = environment().get("cpu_kind", "?"), arch.manifest["environment"].get("cpu_kind", "?")
    log(f"{runs} against {arch.path} (made on {there}; this machine {here}):")
    log(f"  {len(both)} runs in both, {int((m['_merge'] == 'right_only').sum())} only in {runs}, "
        f"{int((m['_merge'] == 'left_only').sum())} only in the archive; seeds equal in "
        f"{int(same_seed.sum())} of {len(both)}")
    differ = both[~same]
    log(f"  {len(both) - len(differ)} identical (final cost to the last bit, evaluations, iterations, "
        f"status), {len(differ)} differ" + (":" if len(differ) else ""))
    if len(differ):
        total = both.groupby(["study", "planner"]).size()
        for (study, planner), n in differ.groupby(["study", "planner"]).size().items():
            log(f"    {study:<12} {planner:<16} {n:>6} of {total[(study, planner)]}")
    return len(both), len(differ)


def _load_config(path: str) -> dict:
    import yaml
    try:
        return yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ArchiveError(path, f"cannot read the experiment config ({e})") from None


def main(args) -> int:
    import sys
    from .pipeline import ConfigError, resolve
    try:
        if args.archive_command == "make":
            cfg = _load_config(args.config)
            cfg.pop("reference_archive", None)
            try:
                exp = resolve(cfg, base_dir=Path(args.config).resolve().parent.parent)
            except ConfigError as e:
                raise ArchiveError(args.config, str(e)) from None
            man = make_archive(args.runs, exp, args.out, config_path=args.config)
            size = (Path(args.out) / RUNS_FILE).stat().st_size
            print(f"{args.out}: {man['rows']} runs of {len(man['configurations'])} configurations "
                  f"({size / 1e6:.1f} MB), {len(man['check_runs'])} check runs, commit {man['commit']}")
            if args.check:
                n, bad = check_each_configuration(args.out)
                if bad:
                    print(f"error: {bad} of {n} configurations' re-run records differ from the archived ones: the "
                          "runs are not what this code gives (records from another commit?); the archive is "
                          "written but must not be used", file=sys.stderr)
                    return 1
        elif args.archive_command == "check":
            n, bad = check(args.archive, sample=args.sample, seed=args.seed)
            if bad:
                print(f"error: {bad} of {n} archived runs differ from what this code gives now: the archive is "
                      "stale although the planners' code fingerprints match. Find the change (a library, a "
                      "file the fingerprint does not follow) or make the archive again (docs/architecture.md)",
                      file=sys.stderr)
                return 1
            print(f"{args.archive}: {n} runs compared, all bit-identical" if n else f"{args.archive}: nothing compared")
        elif args.archive_command == "compare":
            n, bad = compare_runs(args.runs, args.archive)
            return 1 if bad or not n else 0
        else:
            arch = load_archive(args.archive)
            man = arch.manifest
            print(f"{arch.path}: {man['rows']} runs of experiment {man['experiment']} ({man['config']}, "
                  f"digest {man['config_digest']}), commit {man['commit']}, made {man.get('made', '?')}")
            print("  environment: " + ", ".join(f"{k} {v}" for k, v in sorted(man["environment"].items())))
            for c in man["configurations"]:
                print(f"  {c['study']:<12} {c['planner']:<10} {c['variant'] or '-':<40} {len(c['maps']):>2} maps "
                      f"x {len(c['runs'])} runs  code {c['code']}  configuration {c['configuration']}")
    except ArchiveError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0
