"""Every named configuration keeps its seeded records: a fixed sample of runs, one per registered
planner, variant, rl-study configuration and fidelity reading, written before configurations were
named in one place (tests/data/named_configuration_records*.json), compared with what the same names
give now.

Each entry holds a digest of the run's outcome (every field of the record but its timing, the
planner's name, the package versions and the settings) and, separately, of the settings the planner
ran with. The outcome must be bit-identical; the settings too, except for settings removed from a
planner because no named configuration used them (REMOVED below).

    python tests/test_named_configurations.py --write FILE   # (re)write the sample at this commit
    python tests/test_named_configurations.py --add FILE NAME ...   # a configuration registered later
    python tests/test_named_configurations.py --for-this-cpu FILE   # the sample as this kind of CPU gives it
"""
from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from conftest import HAVE_TORCH  # noqa: E402

#: (map, budget scale) of the sample: a narrow-passage map, 2 % of the budget for the searches (the
#: classical planners take the whole budget, which they mostly leave unused)
SAMPLE_MAP = "M22"
SCALE = {"polyline": 1.0, "waypoint": 0.02}
SEED = 7

#: settings of a planner that were removed with no named configuration using them (measured and
#: rejected in studies/study_rl.md; the numbers there reproduce at commit a3c6d7f and before)
_DQN_REMOVED = {"dqn_baseline", "dqn_embed_std", "dqn_untried", "dqn_memory", "dqn_fourier"}
REMOVED: dict[str, set[str]] = {"DQSMODE": _DQN_REMOVED, "DQSMODE-literal": _DQN_REMOVED}
#: settings added to a planner since the sample was written, with the default that keeps its runs as
#: they were (the classical readings' switches, baselines/classical/readings.py; the warm start's)
ADDED: dict[str, dict] = {"A*": {"heuristic": "euclidean", "heuristic_weight": 1.0},
                          "RRT": {"simplifier": "max"}, "RRT*": {"simplifier": "max"},
                          # the warm start's options (docs/qsmode.md)
                          "QSMODE": {"warm_experience": False, "warm_polish": 0.0},
                          "DQSMODE": {"warm_experience": False, "warm_polish": 0.0}}


def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:20]


def outcome(rec: dict) -> tuple[str, str]:
    d = dict(rec)
    for k in ("planner", "versions", "settings", "settings_digest"):
        d.pop(k, None)
    return _digest(json.loads(json.dumps(d))), _digest(json.loads(json.dumps(rec.get("settings", {}))))


def run_one(planner: str, settings: dict | None, kind: str) -> dict:
    from rp2b.runner import run
    return run(planner, SAMPLE_MAP, SEED, budget_scale=SCALE[kind], settings=settings or None).comparable()


def _before_the_change() -> list[tuple[str, str, dict]]:
    """(name, planner, settings) of every named configuration at the commit the sample was written:
    the registered planners, the rl study's configurations (config/paper.yaml) and the fidelity
    readings of docs/fidelity.md."""
    import yaml

    from rp2b.registry import REGISTRY, load_all
    load_all()
    out = [(n, n, {}) for n, c in REGISTRY.items() if c.family != "test"]
    paper = yaml.safe_load((HERE.parent / "config/paper.yaml").read_text())
    for c in paper["studies"]["rl"]["configurations"]:
        if c.get("settings"):
            out.append((f"rl:{c['name']}", c["planner"], dict(c["settings"])))
    fidelity = {
        "CMAES-no-restart": ("CMAES", {"restart": False}),
        "CMAES-rates-in-waypoints": ("CMAES", {"rate_dimension": "waypoints"}),
        "CMAES-popsize-30": ("CMAES", {"popsize": 30}),
        "CMAES-yarpiz-popsize": ("CMAES", {"popsize_factor": 10}),
        "CMAES-yarpiz": ("CMAES", {"popsize_factor": 10, "restart": False}),
        "CMAES-table1-no-restart": ("CMAES", {"rate_dimension": "waypoints", "popsize": 30, "restart": False}),
        "CMAES-small-step-no-restart": ("CMAES", {"sigma0": 0.05, "restart": False}),
        "CMAES-step-0.3m-no-restart": ("CMAES", {"sigma0": 0.015, "restart": False}),
        "FA-raw-distance": ("FA", {"distance": "raw"}),
        "HHO-iteration-schedule": ("HHO", {"schedule": "iterations"}),
        "HHO-no-decay": ("HHO", {"energy_decay": False}),
        "HHO-reference-accounting": ("HHO", {"accounting": "reference"}),
        "HHO-reference-accounting-unclipped": ("HHO", {"accounting": "reference", "clip_dives": False}),
        "HHO-reference-accounting-iteration-schedule": ("HHO", {"accounting": "reference",
                                                                "schedule": "iterations"}),
        "HHO-reference-accounting-iteration-schedule-unclipped": ("HHO", {"accounting": "reference",
                                                                          "schedule": "iterations",
                                                                          "clip_dives": False}),
        "HHO-reference-accounting-no-decay": ("HHO", {"accounting": "reference", "energy_decay": False}),
        "HHO-sequential": ("HHO", {"moves": "sequential"}),
        "HHO-sequential-reference-accounting-iteration-schedule": ("HHO", {"moves": "sequential",
                                                                           "accounting": "reference",
                                                                           "schedule": "iterations"}),
        "HHO-sequential-reference-accounting-iteration-schedule-unclipped": (
            "HHO", {"moves": "sequential", "accounting": "reference", "schedule": "iterations",
                    "clip_dives": False}),
        "MFO-a-from-minus2-to-minus1": ("MFO", {"a_start": -2, "a_end": -1}),
        "SA-absolute-delta": ("SA", {"delta": "absolute"}),
        "SA-constant-sigma": ("SA", {"sigma_damp": 1.0}),
        "SA-heris-population": ("SA", {"pop_size": 10}),
        "SA-heris-population-absolute-delta": ("SA", {"pop_size": 10, "delta": "absolute"}),
    }
    out += [(f"fidelity:{n}", p, s) for n, (p, s) in fidelity.items()]
    return out


def write(path: str) -> None:
    from rp2b.registry import get_planner
    out = {}
    for name, planner, settings in _before_the_change():
        kind = get_planner(planner).kind
        try:
            rec = run_one(planner, settings, kind)
        except ImportError as e:          # torch absent: the literal DQSMODE's network
            print(f"{name}: not written ({e})", file=sys.stderr)
            continue
        o, s = outcome(rec)
        out[name] = {"planner": planner, "settings": settings, "cost": rec["cost"], "outcome": o, "settings_digest": s}
        print(name, rec["cost"], o, file=sys.stderr, flush=True)
    Path(path).write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


def add(path: str, names: list[str]) -> None:
    """Add the records of configurations registered after the sample was written (their runs at the
    commit they were registered) to the sample file."""
    from rp2b.registry import get_planner, load_all
    load_all()
    data = json.loads(Path(path).read_text())
    for name in names:
        cls = get_planner(name)
        rec = run_one(name, None, cls.kind)
        o, s = outcome(rec)
        data[name] = {"planner": cls.variant_of or name, "settings": dict(cls.variant_settings), "cost": rec["cost"],
                      "outcome": o, "settings_digest": s, "added": True}
        print(name, rec["cost"], o, file=sys.stderr, flush=True)
    Path(path).write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")


def _stored() -> dict:
    from conftest import records_file  # noqa: F811
    return json.loads(records_file("named_configuration_records").read_text())


def _current_name(stored_name: str) -> str:
    """The registered name of a stored configuration: the rl study's and the fidelity readings'
    configurations are registered variants under their own names."""
    return stored_name.split(":", 1)[1] if ":" in stored_name else stored_name


#: differ between Python 3.11 (which wrote the sample) and 3.12+, and why (tests/test_python_versions.py)
PYTHON_DEPENDENT = {"CMAES-cma"}


def compare(stored: dict) -> tuple[list[str], dict]:
    """Run every stored configuration as registered now: (what differs from ``stored``, the
    outcome and cost of every run)."""
    from rp2b.registry import get_planner, load_all
    load_all()
    failed = []
    got = {}
    for name, want in sorted(stored.items()):
        current = _current_name(name)
        if current in PYTHON_DEPENDENT and sys.version_info >= (3, 12):
            continue
        cls = get_planner(current)
        rec = run_one(current, None, cls.kind)
        if not HAVE_TORCH and rec["status"] != "ok" and "torch" in str(rec.get("error")):
            continue                      # torch absent: the literal DQSMODE's network (tests/conftest.py)
        # entries marked "added" were written (``--add``) after ADDED's settings existed
        root = cls
        while root.variant_of:                 # a variant of a variant (literal+cells of QSMODE-literal)
            root = get_planner(root.variant_of)
        added = {} if want.get("added") else ADDED.get(root.name, {})
        if added:   # the settings as they were: the added ones at the defaults that keep the runs
            if any(rec["settings"].get(k) != v for k, v in added.items()):
                failed.append(f"{name}: an added setting is not at its default ({added})")
            rec["settings"] = {k: v for k, v in rec["settings"].items() if k not in added}
        o, s = outcome(rec)
        got[name] = {"outcome": o, "cost": rec["cost"]}
        if o != want["outcome"]:
            failed.append(f"{name}: outcome {o} != {want['outcome']} (cost {rec['cost']} / {want['cost']})")
        removed = REMOVED.get(cls.variant_of or cls.name, set()) | REMOVED.get(cls.name, set())
        if s != want["settings_digest"] and not removed:
            failed.append(f"{name}: settings changed")
    return failed, got


def write_for_this_cpu(path: str) -> None:
    """The sample's runs as they come out on this kind of CPU (tests/data/README.md): the entries of
    the x86-64-v4 file with this CPU's outcomes and costs, the settings digests kept, so that the
    settings are still checked against the sample's."""
    from rp2b.fingerprint import cpu_kind
    base = json.loads((HERE / "data" / "named_configuration_records.json").read_text())
    failed, got = compare(base)
    bad = [f for f in failed if "outcome" not in f]
    if bad:
        raise SystemExit("not written: " + "; ".join(bad))
    out = {n: {**e, **got.get(n, {})} for n, e in base.items()}
    Path(path).write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{path}: {len(got)} runs on this {cpu_kind()} CPU, {len(failed)} outcomes differ from the "
          f"x86-64-v4 file's", file=sys.stderr)


@pytest.mark.slow
def test_every_named_configuration_keeps_its_seeded_records():
    failed, _ = compare(_stored())
    assert not failed, "\n".join(failed)


def test_every_named_configuration_is_in_the_sample():
    """A configuration registered after the sample was written is listed here by name (none yet)."""
    from rp2b.registry import REGISTRY, load_all
    load_all()
    stored = {_current_name(n) for n in _stored()}
    added_since: set[str] = set()
    missing = [n for n, c in REGISTRY.items() if c.family != "test" and n not in stored | added_since]
    assert not missing, f"no sample record for {missing}: add them to the sample (see the module docstring)"


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--write":
        write(sys.argv[2])
    elif len(sys.argv) == 3 and sys.argv[1] == "--for-this-cpu":
        write_for_this_cpu(sys.argv[2])
    elif len(sys.argv) > 3 and sys.argv[1] == "--add":
        add(sys.argv[2], sys.argv[3:])
    else:
        raise SystemExit(__doc__)
