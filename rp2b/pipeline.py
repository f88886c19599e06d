"""Experiment configuration for the pipeline, free of Snakemake so it can be tested.

``workflow/rules/common.smk`` validates the config against
``workflow/schemas/config.schema.yaml`` and then calls :func:`resolve` here,
which checks every name against what exists (registered planners, known maps,
planner settings) and expands the experiment into jobs. Anything wrong stops
the run before a job starts, with :class:`ConfigError` naming the key and the
allowed values.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import numbers
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from .maps import MapError, builtin_maps, load_maps

__all__ = ["ConfigError", "Job", "Experiment", "resolve", "slug", "variant_label", "write_suites",
           "job_command_args", "defaults", "with_defaults", "write_reuse_plan", "mark_same_runs"]


class ConfigError(ValueError):
    pass


#: Planner families, usable as keys of ``maps_per_job``.
FAMILIES = ("rl-de", "metaheuristic", "classical", "test")
#: Studies whose jobs are named after their variant (configuration), not their planner.
VARIANT_STUDIES = ("sensitivity", "rl", "fidelity")
#: Seed name of the ``rl`` study: every configuration runs on the same seeds.
RL_SEED_KEY = "rl-study"


def defaults() -> dict:
    """The defaults of every key a config may leave out (``rp2b/data/experiment_defaults.yaml``)."""
    import yaml
    return yaml.safe_load(resources.files("rp2b").joinpath("data", "experiment_defaults.yaml").read_text())


def _lay_over(base: dict, top: dict, where: str = "") -> dict:
    out = copy.deepcopy(base)
    for k, v in top.items():
        if v is None:
            if k in out and not isinstance(out[k], dict):
                raise ConfigError(f"config key '{where}{k}': null removes a mapping (a suite, a study), "
                                  f"not a value; give a value (the default is {out[k]!r})")
            out.pop(k, None)
        elif isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _lay_over(out[k], v, f"{where}{k}.")
        else:
            out[k] = copy.deepcopy(v)
    return out


def with_defaults(config: dict) -> dict:
    """``config`` laid over :func:`defaults`: mappings merge key by key, any other value replaces
    the default, and ``null`` removes a key. A config is never merged with another experiment's."""
    return _lay_over(defaults(), dict(config or {}))


def slug(planner: str) -> str:
    """A file-name-safe form of a planner name ("A*" -> "Astar")."""
    return planner.replace("*", "star").replace("/", "_").replace(" ", "_")


def variant_label(settings: dict) -> str:
    return ",".join(f"{k}={settings[k]}" for k in sorted(settings))


@dataclass
class Job:
    study: str
    planner: str
    slug: str
    chunk: str
    maps: list[str]
    runs: str
    settings: dict
    variant: str = ""
    warm_start: bool = False
    seed_key: str = ""   # seeds from this name instead of the planner's (common random numbers)
    #: the key of a job whose output holds some or all of this job's runs (same planner, settings and
    #: seeds: the sensitivity study's cell at the planner's defaults, from the main study's job; the
    #: main study's runs that are warm-start pairs' cold runs, from the warm-start job); the job takes
    #: those records from that output instead of running them (:func:`mark_same_runs`)
    same_as: str = ""

    @property
    def key(self) -> str:
        """The job's path below ``jobs/``: study/planner-or-variant/chunk."""
        middle = self.variant_slug if self.study in VARIANT_STUDIES else self.slug
        return f"{self.study}/{middle}/{self.chunk}"

    @property
    def variant_slug(self) -> str:
        return re.sub(r"[^A-Za-z0-9_.=-]+", "_", self.variant.replace(",", "__")) or "default"


@dataclass
class Experiment:
    name: str
    planners: list[str]
    maps: list[str]
    jobs: list[Job]
    budget_scale: float
    base_seed: int
    cost: dict
    suites: dict
    maps_file: str | None = None
    plugins: list[str] = field(default_factory=list)
    #: the folder relative paths of the config (maps_file) are read from
    base_dir: str = "."
    #: digest of the config with its defaults (an archive's manifest names it)
    config_digest: str = ""
    #: which jobs come from the config's ``reference_archive`` (:class:`rp2b.archive.ReusePlan`),
    #: None without one
    reuse: Any = None

    def reused(self, key: str) -> bool:
        """Whether the job ``key`` takes its runs from the reference archive."""
        return self.reuse is not None and key in set(self.reuse.reused)

    def ranked_against_archive(self) -> list[str]:
        """With a reference archive, the main-study planners that have jobs to run (a new or changed
        planner, ranked against the archived ones; the figures draw them whatever their rank), in
        the experiment's order; without one, none."""
        if self.reuse is None:
            return []
        out: list[str] = []
        for j in self.jobs:
            if j.study == "main" and not self.reused(j.key) and j.planner not in out:
                out.append(j.planner)
        return out

    def job(self, key: str) -> Job:
        for j in self.jobs:
            if j.key == key:
                return j
        raise KeyError(key)

    def job_keys(self, study: str | None = None) -> list[str]:
        return [j.key for j in self.jobs if study is None or j.study == study]


def _names(value: Any, allowed: list[str], key: str) -> list[str]:
    if value in (None, "all"):
        return list(allowed)
    if not isinstance(value, list):
        raise ConfigError(f"config key '{key}': expected 'all' or a list, got {value!r}")
    bad = [v for v in value if v not in allowed]
    if bad:
        raise ConfigError(f"config key '{key}': unknown value(s) {', '.join(map(str, bad))}; "
                          f"allowed: {', '.join(allowed)}")
    return list(value)


def _planner(value: Any, registered: list[str], key: str) -> Any:
    """The registered name of a planner named in the config (any case, or an
    ASCII alias such as astar); other values are returned unchanged for
    :func:`_names` to report."""
    from .registry import UnknownPlanner, canonical_name
    if not isinstance(value, str):
        return value
    try:
        name = canonical_name(value)
    except UnknownPlanner as e:
        if "ambiguous" in str(e):
            raise ConfigError(f"config key '{key}': {e}") from None
        return value
    return name if name in registered else value


def _planners(value: Any, registered: list[str], key: str) -> Any:
    """:func:`_planner` over a list of names ('all' and non-lists unchanged)."""
    if not isinstance(value, list):
        return value
    return [_planner(v, registered, key) for v in value]


def _chunks(maps: list[str], size: int) -> list[tuple[str, list[str]]]:
    size = max(1, int(size))
    out = []
    for i in range(0, len(maps), size):
        part = maps[i:i + size]
        out.append((f"{part[0]}-{part[-1]}" if len(part) > 1 else part[0], part))
    return out


def _check_settings(planner_cls, settings: dict, key: str) -> None:
    from .planner import SettingsError
    try:
        planner_cls(**settings)
    except SettingsError as e:
        raise ConfigError(f"config key '{key}': {e}") from None


def resolve(config: dict, *, base_dir: str | Path = ".") -> Experiment:
    """Check a (schema-valid) config against the registry and the maps; expand its jobs.

    Keys the config leaves out take their value from :func:`defaults`."""
    from .registry import REGISTRY, load_all
    config = with_defaults(config)
    archive_cfg = _archive_config(config.pop("reference_archive", None), base_dir)
    config_digest = hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()[:16]
    plugins = list(config.get("plugins") or [])
    try:
        load_all(extra=plugins)
    except ImportError as e:
        raise ConfigError(f"config key 'plugins': cannot import {e.name!r}") from None
    registered = [n for n in REGISTRY if not n.startswith("_")]
    # 'all' means every registered planner that takes part in the main study (its ``studies``; the
    # earlier defaults kept by name and the rl study's literal readings do not), test doubles
    # (family "test") aside
    default_planners = [n for n in registered if REGISTRY[n].family != "test" and "main" in REGISTRY[n].studies]
    maps_file = config.get("maps_file")
    try:
        pool = load_maps(Path(base_dir) / maps_file) if maps_file else builtin_maps()
    except MapError as e:
        raise ConfigError(f"config key 'maps_file': {e}") from None
    planners = _names(_planners(config["planners"], registered, "planners"), registered, "planners")
    if config["planners"] == "all":
        planners = default_planners
    excluded = _names(_planners(config.get("exclude_planners") or [], registered, "exclude_planners"),
                      registered, "exclude_planners")
    planners = [p for p in planners if p not in excluded]
    if archive_cfg and archive_cfg["only"]:
        only = _names(_planners(archive_cfg["only"], registered, "reference_archive.only"), registered,
                      "reference_archive.only")
        archive_cfg["only"] = only
        # a planner named there that 'all' leaves out (registered by name only) joins the main study
        planners += [p for p in only if p not in planners and not REGISTRY[p].variant_of]
    maps = _names(config["maps"], list(pool), "maps")
    runs = int(config.get("runs", 1))
    budget_scale = config.get("budget_scale", 1.0)
    # the schema's bounds let NaN through (every comparison with NaN is false)
    if isinstance(budget_scale, bool) or not isinstance(budget_scale, numbers.Real) \
            or not math.isfinite(budget_scale) or budget_scale <= 0:
        raise ConfigError(f"config key 'budget_scale': expected a finite number > 0, got {budget_scale!r}")
    per_job_cfg = config["maps_per_job"]
    if isinstance(per_job_cfg, dict):
        per_job_cfg = {k if k == "default" or k in FAMILIES else _planner(k, registered, "maps_per_job"): v
                       for k, v in per_job_cfg.items()}
        _names([k for k in per_job_cfg if k != "default" and k not in FAMILIES], registered, "maps_per_job")
        per_job = int(per_job_cfg.get("default", 1))
    else:
        per_job, per_job_cfg = int(per_job_cfg), {}

    def maps_per_job(planner: str) -> int:
        """Per planner name, else per family, else the default."""
        return int(per_job_cfg.get(planner, per_job_cfg.get(REGISTRY[planner].family, per_job)))
    overrides = {}
    for k, v in (config.get("planner_settings") or {}).items():
        name = _planner(k, registered, "planner_settings")
        if name in overrides:
            raise ConfigError(f"config key 'planner_settings': {k!r} names {name}, which is already given")
        overrides[name] = v
    _names(list(overrides), registered, "planner_settings")
    jobs: list[Job] = []
    for p in planners:
        s = dict(overrides.get(p) or {})
        _check_settings(REGISTRY[p], s, f"planner_settings.{p}")
        for chunk, part in _chunks(maps, maps_per_job(p)):
            jobs.append(Job("main", p, slug(p), chunk, part, f"0-{runs - 1}", s))

    studies = config.get("studies") or {}
    sens = studies.get("sensitivity") or {}
    if sens.get("enabled"):
        p = _planner(sens["planner"], registered, "studies.sensitivity.planner")
        _names([p], registered, "studies.sensitivity.planner")
        smaps = _names(sens["maps"], list(pool), "studies.sensitivity.maps")
        base = dict(overrides.get(p) or {})
        for init in sens["p_rl_init"]:
            for pmin in sens["p_rl_min"]:
                s = {**base, "p_rl_init": float(init), "p_rl_min": float(pmin)}
                _check_settings(REGISTRY[p], s, "studies.sensitivity")
                label = variant_label({"p_rl_init": float(init), "p_rl_min": float(pmin)})
                for chunk, part in _chunks(smaps, int(sens["maps_per_job"])):
                    jobs.append(Job("sensitivity", p, slug(p), chunk, part,
                                    f"0-{int(sens['runs']) - 1}", s, variant=label))
    warm = studies.get("warm_start") or {}
    warm_planners: list[str] = []
    if warm.get("enabled"):
        # one planner or a list (QSMODE's Q-table and DQSMODE's network, the paper's Section 6.2)
        wp = warm["planner"] if isinstance(warm["planner"], list) else [warm["planner"]]
        warm_planners = _names(_planners(wp, registered, "studies.warm_start.planner"), registered,
                               "studies.warm_start.planner")
        wmaps = _names(warm["maps"], list(pool), "studies.warm_start.maps")
        for p in warm_planners:
            s = dict(overrides.get(p) or {})
            _check_settings(REGISTRY[p], {**s, "warm_start_path": "", "save_model_path": ""}, "studies.warm_start")
            for chunk, part in _chunks(wmaps, int(warm["maps_per_job"])):
                jobs.append(Job("warm_start", p, slug(p), chunk, part, f"0-{int(warm['runs']) - 1}", s,
                                warm_start=True))

    rl = studies.get("rl") or {}
    rl_names: list[str] = []
    if rl.get("enabled"):
        rl_jobs, rl_names = _rl_jobs(rl, registered, list(pool), overrides)
        jobs.extend(rl_jobs)
    fid = studies.get("fidelity") or {}
    readings: dict[str, str] = {}
    by_suite: dict[str, dict[str, str]] = {}
    if fid.get("enabled"):
        names = [fid["suite"]] if isinstance(fid["suite"], str) else list(fid["suite"])
        for sname in names:
            sdef = (config.get("suites") or {}).get(sname)
            if not isinstance(sdef, dict):
                raise ConfigError(f"config key 'studies.fidelity.suite': {sname!r} is not a suite of the config "
                                  f"({', '.join(sorted(config.get('suites') or {}))})")
            by_suite[sname] = _fidelity_readings(fid, registered, dict(sdef))
            readings.update(by_suite[sname])
        for name, base in readings.items():
            cls = REGISTRY[name]
            s = {**dict(overrides.get(base) or {}), **dict(cls.variant_settings)}
            _check_settings(REGISTRY[base], s, f"studies.fidelity.readings.{name}")
            # the planner's own seeds (job.planner is the planner the reading varies), on the main maps
            for chunk, part in _chunks(maps, maps_per_job(base)):
                jobs.append(Job("fidelity", base, slug(base), chunk, part, f"0-{runs - 1}", s, variant=name))

    # (the statistics' options are the schema's to check, and stats.suites.load_suites's: the core
    # imports nothing above it)
    suites = dict(config.get("suites") or {})
    for name, suite in suites.items():
        if not isinstance(suite, dict):
            continue
        suite = suites[name] = dict(suite)
        for k in ("reference", "a", "b", "planner"):  # single planner names of a suite
            if k in suite:
                suite[k] = _planner(suite[k], registered, f"suites.{name}.{k}")
        if "algorithms" in suite:
            suite["algorithms"] = _planners(suite["algorithms"], registered, f"suites.{name}.algorithms")
            _names(suite["algorithms"], registered, f"suites.{name}.algorithms")
        # beside the algorithms it names (the paper's), a suite takes every planner of its families
        # that runs in the main study, so a new module or plugin appears in its tables and figures;
        # the agreement with the paper stays computed over the named ones (paper_algorithms)
        families = suite.pop("families", None) or []
        if not isinstance(families, list) or any(f not in FAMILIES for f in families):
            raise ConfigError(f"config key 'suites.{name}.families': expected a list of families "
                              f"({', '.join(FAMILIES)}), got {families!r}")
        if families and "algorithms" in suite:
            extra = [p for p in planners if REGISTRY[p].family in families and p not in suite["algorithms"]]
            if extra:
                suite["paper_algorithms"] = list(suite["algorithms"])
                suite["algorithms"] = suite["algorithms"] + extra
    if rl.get("enabled"):
        warm = studies.get("warm_start") or {}
        suites["rl_study"] = {"reference": _planner(rl["reference"], registered, "studies.rl.reference"),
                              "configurations": rl_names,
                              "figure_maps": list(rl.get("figure_maps") or []),
                              "warm_planner": warm_planners or None}
    if readings:
        # per suite: the readings of its planners and the paper-like combination among them
        suites["fidelity"] = {"suites": {
            sname: {"readings": r, "combination": [n for n in r if "paper-like" in REGISTRY[n].studies]}
            for sname, r in by_suite.items() if r}}
    report = dict(config.get("report") or {})
    if isinstance(report.get("violin_exclude"), list):
        report["violin_exclude"] = _planners(report["violin_exclude"], registered, "report.violin_exclude")
    suites.update({k: v for k, v in report.items()})
    exp = Experiment(name=str(config.get("experiment", "experiment")), planners=planners, maps=maps,
                     jobs=jobs, budget_scale=float(budget_scale),
                     base_seed=int(config["base_seed"]), cost=dict(config.get("cost") or {}),
                     suites=suites, maps_file=maps_file, plugins=plugins, config_digest=config_digest,
                     base_dir=str(base_dir))
    if archive_cfg:
        _plan_reuse(exp, archive_cfg)
    mark_same_runs(exp)
    return exp


def _run_range(runs: str) -> range:
    lo, hi = (int(x) for x in runs.split("-"))
    return range(lo, hi + 1)


def mark_same_runs(exp: Experiment) -> None:
    """Mark the jobs whose every run is a run of a main-study job, and the main-study jobs whose first
    runs are warm-start pairs' cold runs (:func:`_mark_cold_runs`) (:attr:`Job.same_as`): the same
    planner, the same effective settings (the planner's defaults with each job's settings laid
    over them), the same seed name, its maps among that job's and its runs among that job's
    (the seeds are the planner's, so such a run is that job's run bit for bit). In the paper
    experiment: the sensitivity study's cell at DQSMODE's defaults (P_rl 0.5 to 0), runs 0-7 of
    the main study's 30. A warm-start job (other seeds, a saved model) never is one; a job taken
    from the reference archive needs none, and a main-study job taken from it cannot be a source
    (its output is not made)."""
    from .registry import REGISTRY
    main: dict[str, list[tuple[Job, dict]]] = {}
    for j in exp.jobs:
        if j.study == "main" and not j.warm_start and not exp.reused(j.key) and j.planner in REGISTRY:
            main.setdefault(j.planner, []).append((j, REGISTRY[j.planner](**j.settings).settings))
    if not main:
        return
    for j in exp.jobs:
        if j.study == "main" or j.warm_start or exp.reused(j.key) or j.planner not in main:
            continue
        effective = None
        for src, src_settings in main[j.planner]:
            if src.seed_key != j.seed_key or not set(j.maps) <= set(src.maps) \
                    or not set(_run_range(j.runs)) <= set(_run_range(src.runs)):
                continue
            if effective is None:
                effective = REGISTRY[j.planner](**j.settings).settings
            if effective == src_settings:
                j.same_as = src.key
                break
    _mark_cold_runs(exp, main)


def _mark_cold_runs(exp: Experiment, main: dict) -> None:
    """A warm-start pair's cold run is the main study's run of the same index: the planner's seed
    (:func:`rp2b.batch.run_seed`), the same settings, and the model it saves changes nothing in
    the run. So a main-study job takes those runs from the warm-start job of its planner whose maps
    overlap its own most (:attr:`Job.same_as`; the paper experiment: runs 0-4 of QSMODE's and
    DQSMODE's main jobs, 500 runs), unless the warm-start job comes from the reference archive
    (its output is not made) or the main job already takes runs from elsewhere."""
    from .registry import REGISTRY
    warm: dict[str, list[tuple[Job, dict]]] = {}
    for j in exp.jobs:
        if j.warm_start and not j.seed_key and not exp.reused(j.key) and j.planner in main:
            warm.setdefault(j.planner, []).append((j, REGISTRY[j.planner](**j.settings).settings))
    for planner, sources in warm.items():
        for j, settings in main[planner]:
            if j.same_as or j.seed_key:
                continue
            best, overlap = None, 0
            for src, src_settings in sources:
                n = len(set(src.maps) & set(j.maps))
                if n > overlap and set(_run_range(src.runs)) <= set(_run_range(j.runs)) and src_settings == settings:
                    best, overlap = src, n
            if best is not None:
                j.same_as = best.key


def _archive_config(value: Any, base_dir: str | Path) -> dict | None:
    """``reference_archive``: a folder, or {path, only, any_cpu}."""
    if value is None:
        return None
    if isinstance(value, str):
        value = {"path": value}
    if not isinstance(value, dict) or not isinstance(value.get("path"), str):
        raise ConfigError(f"config key 'reference_archive': expected an archive folder or {{path: FOLDER, "
                          f"only: [PLANNER, ...], any_cpu: BOOL}}, got {value!r}")
    unknown = sorted(set(value) - {"path", "only", "any_cpu"})
    if unknown:
        raise ConfigError(f"config key 'reference_archive': unknown key(s) {', '.join(unknown)}; "
                          "allowed: path, only, any_cpu")
    only = value.get("only") or []
    if isinstance(only, str):
        only = [s for s in only.split(",") if s.strip()]
    return {"path": str(Path(base_dir) / value["path"]), "only": list(only), "any_cpu": bool(value.get("any_cpu"))}


def _plan_reuse(exp: Experiment, cfg: dict) -> None:
    """Mark the jobs ``exp`` takes from the archive; with ``only``, every other job must be one."""
    from .archive import ArchiveError, load_archive, plan_reuse
    try:
        archive = load_archive(cfg["path"])
        exp.reuse = plan_reuse(exp, archive, any_cpu=cfg["any_cpu"])
    except ArchiveError as e:
        raise ConfigError(f"config key 'reference_archive': {e}") from None
    if cfg["only"]:
        only = set(cfg["only"])
        stray = {k: why for k, why in exp.reuse.reasons.items()
                 if exp.job(k).planner not in only and exp.job(k).variant not in only}
        if stray:
            lines = [f"{k}: {why}" for k, why in list(stray.items())[:10]]
            more = f" (and {len(stray) - 10} more)" if len(stray) > 10 else ""
            cpu = any("cpu_kind" in why for why in stray.values())
            hint = (" The CPU kind is not the archive's: 'any_cpu: true' (reproduce.sh --any-cpu) takes "
                    "its runs anyway, as that CPU's." if cpu else "")
            raise ConfigError("config key 'reference_archive.only': these jobs would have to run, but only "
                              f"{', '.join(sorted(only))} may: " + "; ".join(lines) + more
                              + ". Leave out 'only' to run them too, or make the archive again "
                              "(docs/architecture.md, the run archive)." + hint)


def _rl_jobs(rl: dict, registered: list[str], pool: list[str], overrides: dict) -> tuple[list[Job], list[str]]:
    """Jobs of the ``rl`` study: every configuration, a registered planner or variant named in
    ``configurations``, on the same maps and seeds (common random numbers, seeds from
    :data:`RL_SEED_KEY`). A single-setting ablation (``"rl-ablation"`` in its ``studies``) runs as
    the planner it varies with its setting changed, so its records name that planner, and on the
    ``ablations`` maps and runs (default: the study's). Returns the jobs and the configurations'
    registered names. The study's keys are there (:func:`with_defaults`)."""
    from .registry import REGISTRY
    rmaps = _names(rl["maps"], pool, "studies.rl.maps")
    names = [_planner(c, registered, "studies.rl.configurations") for c in rl.get("configurations") or []]
    if not names:
        raise ConfigError("config key 'studies.rl.configurations': expected a non-empty list of registered names")
    bad = [n for n in names if n not in registered]
    if bad:
        tagged = [n for n in registered if {"rl", "rl-ablation"} & set(REGISTRY[n].studies)]
        raise ConfigError(f"config key 'studies.rl.configurations': unknown name(s) {', '.join(map(str, bad))}; "
                          f"the study's: {', '.join(tagged)}; or any registered planner (python -m rp2b planners)")
    if len(set(names)) != len(names):
        raise ConfigError(f"config key 'studies.rl.configurations': a name is given twice ({', '.join(names)})")
    ref = _planner(rl["reference"], registered, "studies.rl.reference")
    if ref not in names:
        raise ConfigError(f"config key 'studies.rl.reference': {rl['reference']!r} is not one of the "
                          f"configurations ({', '.join(names)})")
    abl = dict(rl.get("ablations") or {})
    unknown = sorted(set(abl) - {"maps", "runs"})
    if unknown:
        raise ConfigError(f"config key 'studies.rl.ablations': unknown key(s) {', '.join(unknown)}; allowed: maps, runs")
    amaps = _names(abl["maps"], rmaps, "studies.rl.ablations.maps") if "maps" in abl else rmaps
    aruns = int(abl.get("runs", rl["runs"]))
    jobs, slugs = [], {}
    for name in names:
        cls = REGISTRY[name]
        ablation = "rl-ablation" in cls.studies and cls.variant_of
        p = cls.variant_of if ablation else name
        s = {**dict(overrides.get(p) or {}), **(dict(cls.variant_settings) if ablation else {})}
        _check_settings(REGISTRY[p], s, f"studies.rl.configurations.{name}")
        job = Job("rl", p, slug(p), "", [], "", s, variant=name, seed_key=RL_SEED_KEY)
        other = slugs.setdefault(job.variant_slug, name)
        if other != name:
            raise ConfigError(f"config key 'studies.rl.configurations': names {other!r} and {name!r} give the "
                              f"same file name {job.variant_slug!r}")
        # the ablations may run on a subset of the maps and the first of the runs; the seeds stay
        # common: run i of map m has the same seed in every configuration
        cmaps, cruns = (amaps, aruns) if ablation else (rmaps, int(rl["runs"]))
        for chunk, part in _chunks(cmaps, int(rl["maps_per_job"])):
            jobs.append(Job("rl", p, slug(p), chunk, part, f"0-{cruns - 1}", s, variant=name,
                            seed_key=RL_SEED_KEY))
    return jobs, names


def _fidelity_readings(fid: dict, registered: list[str], suite: dict | None = None) -> dict[str, str]:
    """{reading: the planner it varies} of the fidelity study: 'paper-like' (the readings that make up
    the paper-like combination), 'all' (every registered reading) or a list of registered variants.
    Only the readings of ``suite``'s planners (its ``algorithms`` and the planners of its
    ``families``) are taken."""
    from .registry import REGISTRY
    want = fid["readings"]
    suite = suite or {}
    algs = {_planner(a, registered, "suites") for a in suite.get("algorithms") or []}
    fams = set(suite.get("families") or [])

    def in_suite(n: str) -> bool:
        base = REGISTRY[n].variant_of
        return not suite or base in algs or (base in REGISTRY and REGISTRY[base].family in fams)
    if want in ("paper-like", "all"):
        names = [n for n in registered if ("paper-like" if want == "paper-like" else "fidelity") in REGISTRY[n].studies
                 and in_suite(n)]
    elif isinstance(want, list):
        names = _names(_planners(want, registered, "studies.fidelity.readings"), registered,
                       "studies.fidelity.readings")
    else:
        raise ConfigError(f"config key 'studies.fidelity.readings': expected 'paper-like', 'all' or a list of "
                          f"registered variants, got {want!r}")
    not_variants = [n for n in names if not REGISTRY[n].variant_of]
    if not_variants:
        raise ConfigError(f"config key 'studies.fidelity.readings': {', '.join(not_variants)} vary no planner "
                          "(a reading is a registered variant)")
    return {n: REGISTRY[n].variant_of for n in names if in_suite(n)}


def write_suites(exp: Experiment, path: str | Path) -> None:
    """The statistics' suite definitions (``python -m stats all --suites``)."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(exp.suites, indent=1, sort_keys=True))


def write_reuse_plan(exp: Experiment, path: str | Path) -> None:
    """The aggregation's plan (``reused.json``): every job in order, from the reference archive or
    run (:meth:`rp2b.archive.ReusePlan.to_dict`); no archive: every job runs."""
    from .archive import ReusePlan
    plan = exp.reuse if exp.reuse is not None else ReusePlan()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(plan.to_dict(exp), indent=1, sort_keys=True))


def job_command_args(exp: Experiment, job: Job, jobs_dir: str | Path | None = None) -> list[str]:
    """The ``python -m rp2b run-job`` arguments of a job (without --run-dir/--out); with
    ``jobs_dir`` (the experiment's ``jobs/`` folder), a job whose runs are another job's takes them
    from that job's output (``--same-as``)."""
    args = ["--planner", job.planner, "--map", ",".join(job.maps), "--runs", job.runs,
            "--base-seed", str(exp.base_seed), "--budget-scale", repr(exp.budget_scale),
            "--settings", json.dumps(job.settings, sort_keys=True),
            "--cost-options", json.dumps(exp.cost, sort_keys=True),
            "--experiment", exp.name, "--study", job.study]
    if job.variant:
        args += ["--variant", job.variant]
    if job.warm_start:
        args.append("--warm-start")
    if job.seed_key:
        args += ["--seed-key", job.seed_key]
    if exp.maps_file:
        args += ["--maps", exp.maps_file]
    if job.same_as and jobs_dir is not None:
        args += ["--same-as", str(Path(jobs_dir) / f"{job.same_as}.json")]
    return args
