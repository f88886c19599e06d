"""The planner registry: one name, one class; adding a planner touches one module.

``@register`` on a :class:`~rp2b.planner.Planner` subclass adds it under its
``name`` and refuses a clash (nevergrad-style). :func:`register_variant` adds
a named configuration, a registered planner with some settings changed, under
its own name, in the spirit of nevergrad's configured optimizers: every named
configuration of the project is one (the literal readings of the paper, the
earlier defaults kept for their records, the rl study's ablations, the
fidelity readings of docs/fidelity.md). A planner's ``studies`` say where it
runs without being named (:attr:`rp2b.planner.Planner.studies`: the main
study, the rl study, the fidelity study, or by name only), so no experiment
needs an exclude list. :func:`load_all` imports every module of the
packages ``planners``, ``baselines.metaheuristics`` and ``baselines.classical``
plus any extra modules named in the ``RP2B_PLUGINS`` environment variable
(comma separated) or passed in, so a new module dropped into one of those
packages is found without editing any list. Modules whose name starts with
an underscore are shared helpers and are not imported here (so heavy
dependencies such as torch load only when a planner needs them).

Names are forgiving: :func:`canonical_name` (used by :func:`get_planner`,
the command line and the pipeline config) accepts a registered name in any
case and the ASCII spellings of ``*`` (``astar``, ``a_star``, ``A-star`` for
``A*``; ``rrtstar``, ``rrt_star`` for ``RRT*``), and returns the registered
name, which is what records and tables carry.
"""
from __future__ import annotations

import importlib
import os
import pkgutil
import re
import warnings
from typing import Iterable

from .planner import Planner

__all__ = ["ALIASES", "IMPORT_ERRORS", "REGISTRY", "STUDIES", "register", "register_variant", "get_planner",
           "planner_names", "load_all", "UnknownPlanner", "PLANNER_PACKAGES", "canonical_name", "name_key",
           "aliases", "aliases_of"]

REGISTRY: dict[str, type[Planner]] = {}

PLANNER_PACKAGES = ("planners", "baselines.metaheuristics", "baselines.classical")


class UnknownPlanner(KeyError):
    def __str__(self) -> str:
        return str(self.args[0])


def register(cls: type[Planner]) -> type[Planner]:
    """Class decorator: register a planner under ``cls.name``."""
    name = getattr(cls, "name", "")
    if not name:
        raise ValueError(f"{cls.__qualname__} has no name")
    if name in REGISTRY and REGISTRY[name] is not cls:
        raise ValueError(f"a planner named {name!r} is already registered ({REGISTRY[name].__module__})")
    twins = [n for n, c in REGISTRY.items() if n != name and c is not cls and name_key(n) == name_key(name)]
    if twins:
        raise ValueError(f"a planner named {name!r} would share its spelling with the registered {twins[0]!r} "
                         "(names are matched in any case, with * written as star)")
    REGISTRY[name] = cls
    return cls


#: Other names of registered planners: {alias: registered name} (a reading that also has a
#: descriptive name, such as CMAES-paper-like for CMAES-step-0.3m-no-restart).
ALIASES: dict[str, str] = {}

#: The studies a planner's ``studies`` may name (rp2b.planner.Planner.studies).
STUDIES = ("main", "rl", "rl-ablation", "fidelity", "paper-like")


def register_variant(name: str, base: type[Planner], reference: str | None = None,
                     family: str | None = None, studies: tuple[str, ...] = (),
                     aliases: tuple[str, ...] = (), **settings) -> type[Planner]:
    """Register ``base`` with some defaults changed, under a new name: a named configuration.

    ``studies`` says where it runs without being named (default: nowhere, by name only; see
    :attr:`rp2b.planner.Planner.studies`); ``aliases`` are other names it answers to. The settings
    are checked by building the planner, so a bad value or combination fails here, at import.
    """
    from .planner import SettingsError
    unknown = set(settings) - set(base.defaults)
    if unknown:
        raise ValueError(f"variant {name}: {base.name} has no setting(s) {', '.join(sorted(unknown))}")
    bad = [s for s in studies if s not in STUDIES]
    if bad:
        raise ValueError(f"variant {name}: unknown stud(y/ies) {', '.join(bad)}; known: {', '.join(STUDIES)}")
    try:
        resolved = base(**settings).settings       # the values as a run takes them (-2 -> -2.0 for a float)
    except SettingsError as e:
        raise ValueError(f"variant {name}: {e}") from None
    settings = {k: resolved[k] for k in settings}
    attrs = {"name": name, "defaults": {**base.defaults, **settings}, "__module__": base.__module__,
             "reference": reference if reference is not None else base.reference,
             "family": family if family is not None else base.family,
             "studies": tuple(studies), "variant_of": base.name, "variant_settings": dict(settings)}
    cls = type(name.replace("-", "_").replace("*", "star").replace("+", "_plus_").replace(".", "_"),
               (base,), attrs)
    register(cls)
    for a in aliases:
        taken = [n for n in list(REGISTRY) + list(ALIASES) if name_key(n) == name_key(a)]
        if taken and ALIASES.get(a) != name:
            raise ValueError(f"variant {name}: alias {a!r} is already a registered name or alias ({taken[0]})")
        ALIASES[a] = name
    return cls


_loaded: set[str] = set()
#: Modules that failed to import during :func:`load_all`, with the error. A
#: broken module does not take the other planners down with it; the CLI
#: lists these and the test suite requires the dict to be empty.
IMPORT_ERRORS: dict[str, str] = {}


def load_all(extra: Iterable[str] = ()) -> dict[str, type[Planner]]:
    """Import every planner module (see the module docstring) and return the registry."""
    mods = list(extra) + [m for m in os.environ.get("RP2B_PLUGINS", "").split(",") if m.strip()]
    for pkg_name in PLANNER_PACKAGES:
        if pkg_name in _loaded:
            continue
        try:
            pkg = importlib.import_module(pkg_name)
        except ModuleNotFoundError as e:
            if e.name == pkg_name or pkg_name.startswith(str(e.name) + "."):
                continue
            raise
        for info in pkgutil.iter_modules(pkg.__path__):
            if info.name.startswith("_"):
                continue
            name = f"{pkg_name}.{info.name}"
            try:
                importlib.import_module(name)
            except Exception as e:  # noqa: BLE001 - reported, see IMPORT_ERRORS
                IMPORT_ERRORS[name] = f"{type(e).__name__}: {e}"
                warnings.warn(f"planner module {name} failed to import: {e}", RuntimeWarning, stacklevel=2)
        _loaded.add(pkg_name)
    for m in mods:
        importlib.import_module(m.strip())
    return REGISTRY


def name_key(name: str) -> str:
    """The form two spellings of one planner name share: lower case, ``*`` as
    ``star``, without ``_``, ``-`` and spaces ("A*", "a_star", "ASTAR" -> "astar")."""
    return re.sub(r"[\s_-]+", "", str(name).lower().replace("*", "star"))


def aliases(name: str) -> list[str]:
    """The ASCII spellings shown for a registered name that a shell needs quoted ("A*" -> astar, a_star)."""
    if "*" not in name:
        return []
    low = name.lower()
    return [low.replace("*", "star"), low.replace("*", "_star")]


def canonical_name(name: str) -> str:
    """The registered name that ``name`` stands for (exact, then any case or alias).

    Raises :class:`UnknownPlanner` listing the registered names (and the
    candidates, should two registered names share one spelling).
    """
    load_all()
    if name in REGISTRY:
        return name
    if not isinstance(name, str):
        raise UnknownPlanner(f"planner name must be a string, got {name!r}")
    key = name_key(name)
    hits = [n for n in REGISTRY if name_key(n) == key]
    hits += [t for a, t in ALIASES.items() if name_key(a) == key and t not in hits]
    if len(hits) == 1:
        return hits[0]
    if len(hits) > 1:
        raise UnknownPlanner(f"planner name {name!r} is ambiguous: it matches {', '.join(hits)}")
    listed = ", ".join(f"{n} ({'/'.join(aliases(n))})" if aliases(n) else n for n in planner_names())
    raise UnknownPlanner(f"unknown planner {name!r}; registered: {listed}")


def get_planner(name: str) -> type[Planner]:
    return REGISTRY[canonical_name(name)]


def planner_names(family: str | None = None, study: str | None = None) -> list[str]:
    """Registered names, in registration order, of one family and/or taking part in one study."""
    load_all()
    return [n for n, c in REGISTRY.items() if (family is None or c.family == family)
            and (study is None or study in c.studies)]


def aliases_of(name: str) -> list[str]:
    """The other names (:data:`ALIASES`) of a registered planner."""
    return [a for a, t in ALIASES.items() if t == name]
