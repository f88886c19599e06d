"""The one planner interface shared by every algorithm of the benchmark.

A planner is a class with
- ``name``, ``family`` ("rl-de" for QSMODE and relatives, "metaheuristic",
  "classical"), ``reference`` (the paper it follows) and ``kind``:
  ``"waypoint"`` planners search the nd interior waypoints and are scored on
  the spline (cost.md); ``"polyline"`` planners return their own polyline;
- ``defaults``: the numbers that define it (paper Table 1), in one place; a
  run overrides any of them by name (:meth:`Planner.__init__` refuses unknown
  names, listing the valid ones);
- ``solve(problem, rng)``: the search. Waypoint planners score candidates
  only through ``problem.evaluate`` (whole populations at a time), which
  raises :class:`~rp2b.problem.BudgetExhausted` when the budget is spent; the
  runner catches it. Polyline planners return a :class:`PolylinePlan`.

Population algorithms are most naturally written ask/tell (pycma, pymoo):
subclass :class:`AskTellPlanner` and implement ``setup``, ``ask`` and
``tell``. ``self.iterations`` counts iterations; ``self.info`` holds any extra
per-run numbers a planner wants recorded (reward queries are counted by the
problem).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .problem import Problem

__all__ = ["Planner", "AskTellPlanner", "PolylinePlan", "SettingsError", "parse_setting"]


class SettingsError(ValueError):
    """Unknown or invalid planner setting."""


def parse_setting(text: str) -> Any:
    """Turn a command-line value ('0.5', 'true', '[1, 2]', 'abc') into Python."""
    import yaml
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def _coerce(name: str, key: str, value: Any, default: Any) -> Any:
    if isinstance(value, str) and not isinstance(default, str):
        value = parse_setting(value)
    if default is None or value is None:
        return value
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
        raise SettingsError(f"planner {name}: setting {key!r} expects true or false, got {value!r}")
    if isinstance(default, int) and not isinstance(default, bool):
        if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
            return int(value)
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise SettingsError(f"planner {name}: setting {key!r} expects an integer, got {value!r}")
    if isinstance(default, float):
        if isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
            return float(value)
        raise SettingsError(f"planner {name}: setting {key!r} expects a number, got {value!r}")
    if isinstance(default, str):
        if isinstance(value, str):
            return value
        raise SettingsError(f"planner {name}: setting {key!r} expects a string, got {value!r}")
    if isinstance(default, (list, tuple)):
        if isinstance(value, (list, tuple)):
            return list(value)
        raise SettingsError(f"planner {name}: setting {key!r} expects a list, got {value!r}")
    return value


@dataclass
class PolylinePlan:
    """What a polyline planner returns: its path from start (first point) to
    where it stopped (the goal if it got there)."""

    points: np.ndarray
    reached_goal: bool
    iterations: int
    info: dict = field(default_factory=dict)


class Planner:
    """Base class of every planner (see the module docstring)."""

    name: ClassVar[str] = ""
    family: ClassVar[str] = ""
    reference: ClassVar[str] = ""
    kind: ClassVar[str] = "waypoint"
    defaults: ClassVar[dict[str, Any]] = {}
    #: Allowed values for string settings, e.g. {"mode": ("a", "b")}.
    choices: ClassVar[dict[str, tuple]] = {}
    #: The studies a planner takes part in without being named (``"main"``: the main study of
    #: ``planners: all`` and its family's suite; ``"rl"``, ``"rl-ablation"``: the rl study's
    #: configurations; ``"fidelity"``, ``"paper-like"``: the readings of docs/fidelity.md). Empty:
    #: it runs by name only (an earlier default kept for its records, say).
    studies: ClassVar[tuple[str, ...]] = ("main",)
    #: For a registered variant (:func:`rp2b.registry.register_variant`): the planner it varies and
    #: the settings it changes.
    variant_of: ClassVar[str] = ""
    variant_settings: ClassVar[dict[str, Any]] = {}

    def __init__(self, **settings: Any):
        unknown = sorted(set(settings) - set(self.defaults))
        if unknown:
            valid = ", ".join(sorted(self.defaults)) or "(none)"
            raise SettingsError(f"planner {self.name}: unknown setting(s) {', '.join(unknown)}; valid: {valid}")
        resolved = dict(self.defaults)
        for k, v in settings.items():
            resolved[k] = _coerce(self.name, k, v, self.defaults[k])
            if k in self.choices and resolved[k] not in self.choices[k]:
                raise SettingsError(f"planner {self.name}: setting {k!r} must be one of "
                                    f"{', '.join(map(str, self.choices[k]))}, got {resolved[k]!r}")
        self.settings: dict[str, Any] = resolved
        self.iterations = 0
        self.info: dict[str, Any] = {}
        self.check()

    def check(self) -> None:
        """Refuse a combination of settings that cannot run (raise :class:`SettingsError` naming the
        setting). Called when the planner is built, so a config with a bad combination fails before
        any job starts (the pipeline builds every configured planner). Each value alone is checked
        against ``defaults`` and ``choices`` before."""

    def solve(self, problem: Problem, rng: np.random.Generator) -> PolylinePlan | None:  # pragma: no cover
        raise NotImplementedError

    def settings_json(self) -> str:
        return json.dumps(self.settings, sort_keys=True, default=str)

    @classmethod
    def describe(cls) -> dict:
        return {"name": cls.name, "family": cls.family, "kind": cls.kind, "reference": cls.reference,
                "studies": list(cls.studies), "variant_of": cls.variant_of,
                "variant_settings": dict(cls.variant_settings)}


class AskTellPlanner(Planner):
    """A population planner written as ``setup`` / ``ask`` / ``tell``.

    ``ask()`` returns a batch of candidates (P, dim); the problem scores them
    (exactly within budget) and ``tell(X, f)`` receives the costs. The loop
    ends when the problem raises BudgetExhausted or ``self.done`` is set.
    """

    done: bool = False

    def setup(self, problem: Problem, rng: np.random.Generator) -> None:  # pragma: no cover
        raise NotImplementedError

    def ask(self) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:  # pragma: no cover
        raise NotImplementedError

    def solve(self, problem: Problem, rng: np.random.Generator) -> None:
        self.problem = problem
        self.rng = rng
        self.done = False
        self.setup(problem, rng)
        while not self.done:
            X = self.ask()
            f = problem.evaluate(X)
            self.tell(X, f)
            self.iterations += 1
