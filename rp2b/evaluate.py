"""Score paths from outside planners: ``python -m rp2b evaluate FILE|-`` (docs/evaluate.md).

Input formats (chosen by ``--format``, else by the file name, else by the
first bytes):

- JSON: a list of entries ``{"map": "M22", "waypoints": [[x, y], ...],
  "spline_points": 100, "beta": 100}`` (the last two optional);
- JSON Lines (``.jsonl``, ``.ndjson``): one such entry per line;
- ``.npz``: ``map`` (a map id) and ``waypoints`` (P, nd, 2), optionally
  ``spline_points`` and ``beta``; ``.npy``: the (P, nd, 2) array alone, with
  the map given by ``--map``.

JSON input gives JSON Lines out, one ``{"map", "cost", "length",
"violation"}`` per entry in input order; array input gives a CSV table
``index,map,cost,length,violation``. Numbers are written in their shortest
decimal form that reads back as the same double.

Everything is checked before anything is written: a bad entry stops the run
with :class:`EvaluateInputError` naming the source, the entry and the field,
and no output. Coordinates must be finite numbers; a path whose cost, length
or violation comes out non-finite (coordinates so large that the spline
overflows) is refused too, unless ``clip`` clips every coordinate to the
map's bounds first. So no output ever holds NaN or infinity.

The work is done per group of entries that share (map, waypoint count,
spline points, beta): the group's waypoints become one numpy array, checked
with numpy and scored in one call of the batch kernel. The per-entry checks
in Python are only the cheap ones (fields, map id, options); the exact
per-coordinate check (:func:`_check_waypoints`) runs on every entry only when
the text may hold a JSON boolean, and otherwise on the entries of a group
that did not convert cleanly, to name the culprit (docs/evaluate.md).
"""
from __future__ import annotations

import gc
import json
import math
import zipfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from itertools import chain
from pathlib import Path

import numpy as np

from .cost import DEFAULT_BETA, DEFAULT_SPLINE_POINTS, CostModel
from .maps import Map, MapError, get_map

__all__ = ["EvaluateInputError", "FORMATS", "Batch", "detect_format", "read_batch", "score_batch",
           "format_json_lines", "format_table", "evaluate_bytes", "evaluate_file"]

FORMATS = ("json", "jsonl", "npz", "npy")
ENTRY_FIELDS = ("map", "waypoints", "spline_points", "beta")
ARRAY_FIELDS = ("map", "waypoints", "spline_points", "beta")
TABLE_HEADER = "index,map,cost,length,violation"

_EXTENSIONS = {".json": "json", ".jsonl": "jsonl", ".ndjson": "jsonl", ".npz": "npz", ".npy": "npy"}


class EvaluateInputError(ValueError):
    """Bad input to evaluate; the message names the source, the entry and the field."""


@dataclass
class Group:
    """Entries sharing (map, nd, spline points, beta): their positions and waypoints."""

    map: Map
    spline_points: int
    beta: float
    index: list[int] = field(default_factory=list)
    waypoints: list = field(default_factory=list)
    X: np.ndarray | None = None


@dataclass
class Batch:
    """What was read: the groups, the entry count and how entries are named in messages."""

    source: str
    format: str
    n: int
    groups: list[Group]
    labels: object  # callable: entry position -> "entry 3" / "line 4" / "waypoints[3]"


# ----------------------------------------------------------------------------- format

def detect_format(raw: bytes, name: str | None, forced: str | None = None) -> str:
    """``forced``, else the file extension (.json, .jsonl, .ndjson, .npz, .npy), else the content."""
    if forced:
        return forced
    if name:
        fmt = _EXTENSIONS.get(Path(name).suffix.lower())
        if fmt:
            return fmt
    if raw.startswith(b"\x93NUMPY"):
        return "npy"
    if raw.startswith(b"PK"):
        return "npz"
    head = raw.lstrip()[:1]
    return "jsonl" if head == b"{" else "json"


# ----------------------------------------------------------------------------- JSON and JSON Lines

def _loads(raw: bytes):
    import orjson
    return orjson.loads(raw)


def _parse_json(raw: bytes, source: str):
    """The document; a JSON error is reported at its line and column."""
    try:
        return _loads(raw)
    except ValueError:
        pass
    # orjson refuses NaN, Infinity and overflowing numbers such as 1e400 as
    # syntax; the standard parser reads them as floats, so the entry holding
    # one is named by the finiteness check instead of a bare position.
    try:
        return json.loads(raw)
    except json.JSONDecodeError as e:
        raise EvaluateInputError(f"{source}: malformed JSON at line {e.lineno}, column {e.colno}: {e.msg}") from None
    except UnicodeDecodeError as e:
        raise EvaluateInputError(f"{source}: not UTF-8 text ({e.reason} at byte {e.start})") from None


def _parse_json_lines(raw: bytes, source: str) -> tuple[list, "list[int] | range"]:
    """The entries of a JSON Lines document and their line numbers (blank lines skipped)."""
    body = raw.strip()
    lead = raw[:len(raw) - len(raw.lstrip())].count(b"\n")
    if body and b"\n\n" not in body:
        # the common case, no blank line: one parse of the lines made a list
        try:
            data = _loads(b"[" + body.replace(b"\n", b",") + b"]")
            if len(data) == body.count(b"\n") + 1:
                return data, range(lead + 1, lead + 1 + len(data))
        except ValueError:
            pass
    lines = raw.split(b"\n")
    numbers = [i + 1 for i, line in enumerate(lines) if line.strip()]
    body = [lines[i - 1] for i in numbers]
    try:
        # one parse of the whole document: the lines joined into a list
        data = _loads(b"[" + b",".join(body) + b"]")
        if len(data) == len(body):
            return data, numbers
    except ValueError:
        pass
    data = []
    for n, line in zip(numbers, body):
        try:
            data.append(_parse_json(line, f"{source}, line {n}"))
        except EvaluateInputError as e:
            raise EvaluateInputError(str(e).replace("at line 1, column", "at column")) from None
    return data, numbers


def _check_waypoints(w, where: str) -> None:
    """The exact check of one entry's waypoints: a list of [x, y] pairs of finite numbers."""
    if not isinstance(w, list):
        raise EvaluateInputError(f"{where}, field 'waypoints': expected a list of [x, y] number pairs "
                                 f"(may be empty), got {type(w).__name__}")
    for j, p in enumerate(w):
        if not (isinstance(p, list) and len(p) == 2):
            raise EvaluateInputError(f"{where}, field 'waypoints': expected a list of [x, y] number pairs "
                                     f"(may be empty); point {j} is {p!r}")
        for c in p:
            if isinstance(c, bool) or not isinstance(c, (int, float)):
                raise EvaluateInputError(f"{where}, field 'waypoints': expected a list of [x, y] number pairs "
                                         f"(may be empty); point {j} holds {c!r}")
            try:
                finite = math.isfinite(c)
            except OverflowError:  # an integer beyond the float range
                finite = False
            if not finite:
                raise EvaluateInputError(f"{where}, field 'waypoints': point {j} has the non-finite coordinate "
                                         f"{c!r}; expected finite numbers")


def _group_entries(data, source: str, label, pool, check_all: bool) -> tuple[list[Group], int, bool]:
    """Cheap per-entry checks and grouping; waypoints are kept as parsed (lists).

    Also returns the number of strings the entries hold outside their
    waypoints (field names and map ids) and whether a map id holds a quote.
    """
    groups: dict[tuple, Group] = {}
    maps: dict[str, Map] = {}
    n_strings = 0
    for i, e in enumerate(data):
        if not isinstance(e, dict):
            raise EvaluateInputError(f"{source}, {label(i)}: expected an object with 'map' and 'waypoints'")
        if len(e) > 2 or "map" not in e or "waypoints" not in e:
            unknown = set(e) - set(ENTRY_FIELDS)
            if unknown:
                raise EvaluateInputError(f"{source}, {label(i)}: unknown field(s) {', '.join(sorted(unknown))}; "
                                         f"expected {', '.join(ENTRY_FIELDS)}")
            for k in ("map", "waypoints"):
                if k not in e:
                    raise EvaluateInputError(f"{source}, {label(i)}, field '{k}': missing required field")
        mid = e["map"]
        m = maps.get(mid) if mid.__class__ is str else None
        if m is None:
            if not isinstance(mid, str):
                raise EvaluateInputError(f"{source}, {label(i)}, field 'map': expected a map id (a string), "
                                         f"got {mid!r}")
            try:
                m = maps[mid] = get_map(mid, pool)
            except MapError as err:
                raise EvaluateInputError(f"{source}, {label(i)}, field 'map': {err}") from None
        ns = e.get("spline_points", DEFAULT_SPLINE_POINTS)
        if ns.__class__ is not int or ns < 2:
            raise EvaluateInputError(f"{source}, {label(i)}, field 'spline_points': expected an integer >= 2, "
                                     f"got {ns!r}")
        beta = e.get("beta", DEFAULT_BETA)
        if (beta.__class__ is not float or not math.isfinite(beta) or beta < 0) and \
                (beta.__class__ is not int or beta < 0):
            raise EvaluateInputError(f"{source}, {label(i)}, field 'beta': expected a non-negative number, "
                                     f"got {beta!r}")
        w = e["waypoints"]
        if w.__class__ is not list:
            _check_waypoints(w, f"{source}, {label(i)}")
        if check_all:
            _check_waypoints(w, f"{source}, {label(i)}")
        key = (m.id, len(w), ns, float(beta))
        g = groups.get(key)
        if g is None:
            g = groups[key] = Group(m, ns, float(beta))
        g.index.append(i)
        g.waypoints.append(w)
        n_strings += len(e) + 1  # the field names and the map id
    quoted_names = any('"' in k for k in maps)  # field names are checked: they hold no quote
    return list(groups.values()), n_strings, quoted_names


def _group_arrays(groups: list[Group], source: str, label, data, strings_possible: bool) -> None:
    """Each group's waypoints as one (n, nd, 2) float array, checked with numpy.

    Unless the document may hold a string among the coordinates
    (``strings_possible``), the coordinates are streamed into the array
    (``np.fromiter``, half the time of ``np.array`` on nested lists) after a
    check that every point is a list of two; otherwise ``np.array`` infers
    the type and refuses strings and nulls by the dtype it finds.
    """
    for g in groups:
        n, nd = len(g.index), len(g.waypoints[0])
        X = None
        try:
            if not strings_possible:
                points = chain.from_iterable(g.waypoints)
                if set(map(type, points)) <= {list} and set(map(len, chain.from_iterable(g.waypoints))) <= {2}:
                    coords = chain.from_iterable(chain.from_iterable(g.waypoints))
                    X = np.fromiter(coords, np.float64, count=n * nd * 2).reshape(n, nd, 2)
            else:
                A = np.array(g.waypoints)
                if A.dtype.kind in "iuf" and (A.shape == (n, nd, 2) or (nd == 0 and A.shape == (n, 0))):
                    X = np.ascontiguousarray(A, dtype=np.float64).reshape(n, nd, 2)
        except (ValueError, TypeError, OverflowError):
            X = None
        if X is None:
            # name the first bad entry of the group exactly
            for i in g.index:
                _check_waypoints(data[i]["waypoints"], f"{source}, {label(i)}")
            raise AssertionError("a group failed to convert but every entry passed the exact check")
        bad = ~np.isfinite(X)
        if bad.any():
            i = g.index[int(np.argmax(bad.any(axis=(1, 2))))]
            _check_waypoints(data[i]["waypoints"], f"{source}, {label(i)}")
        g.X = X
        g.waypoints = []


def _read_json_batch(raw: bytes, source: str, fmt: str, pool) -> Batch:
    if fmt == "json":
        data = _parse_json(raw, source)
        if not isinstance(data, list):
            hint = " (one entry per line is JSON Lines: .jsonl or --format jsonl)" if isinstance(data, dict) else ""
            raise EvaluateInputError(f"{source}: expected a JSON list of entries, got {type(data).__name__}{hint}")

        def label(i):
            return f"entry {i}"
    else:
        data, numbers = _parse_json_lines(raw, source)

        def label(i):
            return f"line {numbers[i]}"
    # numpy turns a JSON true/false among numbers into 1/0 without a trace, so
    # a document that may hold a boolean takes the exact check of every entry.
    # Every JSON true holds a "u" and every false an "f"; numbers and the
    # field names hold neither, so only a map id with one of these letters
    # takes the exact check needlessly (a memchr over the text: 10 ms for 50 MB).
    check_all = b"u" in raw or b"f" in raw
    groups, n_strings, quoted_names = _group_entries(data, source, label, pool, check_all)
    # Every '"' byte of a JSON text delimits a string or is an escaped quote
    # inside one. The entries' own strings are their field names and map ids;
    # when none of those holds a quote, the text has exactly 2 * n_strings of
    # them unless some coordinate is a string (which np.fromiter would read
    # as a number).
    strings_possible = quoted_names or raw.count(b'"') != 2 * n_strings
    _group_arrays(groups, source, label, data, strings_possible)
    return Batch(source, fmt, len(data), groups, label)


# ----------------------------------------------------------------------------- .npz and .npy

def _array_scalar(v, source: str, key: str, kind: str):
    a = np.asarray(v)
    if a.ndim != 0:
        raise EvaluateInputError(f"{source}, field '{key}': expected a single value, got an array of shape {a.shape}")
    x = a.item()
    if kind == "map":
        if not isinstance(x, str):
            raise EvaluateInputError(f"{source}, field 'map': expected a map id (a string), got {x!r}")
    elif kind == "int":
        if a.dtype.kind not in "iu" or x < 2:
            raise EvaluateInputError(f"{source}, field '{key}': expected an integer >= 2, got {x!r}")
    elif a.dtype.kind not in "iuf" or not math.isfinite(x) or x < 0:
        raise EvaluateInputError(f"{source}, field '{key}': expected a non-negative number, got {x!r}")
    return x


def _read_array_batch(raw, source: str, fmt: str, pool, map_id: str | None) -> Batch:
    """``raw``: the bytes, or an ``.npz`` file open for reading (read by ``np.load`` itself)."""
    import io
    try:
        loaded = np.load(io.BytesIO(raw) if isinstance(raw, (bytes, bytearray)) else raw, allow_pickle=False)
    except ValueError as e:
        raise EvaluateInputError(f"{source}: not a readable .{fmt} file without pickled objects ({e})") from None
    except (OSError, EOFError, zipfile.BadZipFile) as e:
        raise EvaluateInputError(f"{source}: not a readable .{fmt} file ({e})") from None
    ns, beta = DEFAULT_SPLINE_POINTS, DEFAULT_BETA
    if isinstance(loaded, np.ndarray):
        if fmt != "npy":
            raise EvaluateInputError(f"{source}: holds a single array (.npy), expected an .npz archive")
        W = loaded
        if map_id is None:
            raise EvaluateInputError(f"{source}: a .npy file holds only the waypoints; give the map with --map")
    else:
        with loaded as z:
            unknown = set(z.files) - set(ARRAY_FIELDS)
            if unknown:
                raise EvaluateInputError(f"{source}: unknown field(s) {', '.join(sorted(unknown))}; "
                                         f"expected {', '.join(ARRAY_FIELDS)}")
            if "waypoints" not in z.files:
                raise EvaluateInputError(f"{source}, field 'waypoints': missing required field")
            try:
                W = z["waypoints"]
                stored = _array_scalar(z["map"], source, "map", "map") if "map" in z.files else None
                if "spline_points" in z.files:
                    ns = int(_array_scalar(z["spline_points"], source, "spline_points", "int"))
                if "beta" in z.files:
                    beta = float(_array_scalar(z["beta"], source, "beta", "number"))
            except ValueError as e:
                if isinstance(e, EvaluateInputError):
                    raise
                raise EvaluateInputError(f"{source}: cannot read the archive without pickled objects ({e})") from None
        if stored is not None and map_id is not None and stored != map_id:
            raise EvaluateInputError(f"{source}, field 'map': the file names {stored!r} but --map gives {map_id!r}")
        map_id = stored if stored is not None else map_id
        if map_id is None:
            raise EvaluateInputError(f"{source}, field 'map': missing required field (or give --map)")
    try:
        m = get_map(map_id, pool)
    except MapError as e:
        raise EvaluateInputError(f"{source}, field 'map': {e}") from None
    if W.dtype.kind not in "iuf" or W.ndim != 3 or W.shape[2] != 2:
        raise EvaluateInputError(f"{source}, field 'waypoints': expected a (P, nd, 2) array of numbers, "
                                 f"got shape {W.shape} of {W.dtype}")
    X = np.ascontiguousarray(W, dtype=np.float64)
    bad = ~np.isfinite(X)
    if bad.any():
        i, j, k = (int(v) for v in np.argwhere(bad)[0])
        raise EvaluateInputError(f"{source}, waypoints[{i}]: point {j} has the non-finite coordinate "
                                 f"{float(X[i, j, k])!r}; expected finite numbers")

    def label(i):
        return f"waypoints[{i}]"
    g = Group(m, ns, float(beta), index=list(range(len(X))), X=X)
    return Batch(source, fmt, len(X), [g] if len(X) else [], label)


@contextmanager
def _no_cyclic_gc():
    """Parsing creates millions of lists and no reference cycles: without the
    cyclic collector, which would otherwise rescan the growing heap again and
    again, parsing 60,000 paths takes a quarter of the time (docs/evaluate.md)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def read_batch(raw: bytes, source: str, *, fmt: str | None = None, name: str | None = None, pool=None,
               map_id: str | None = None) -> Batch:
    """Parse and check ``raw`` (any of :data:`FORMATS`) into scoring groups."""
    fmt = detect_format(raw, name, fmt)
    if fmt in ("json", "jsonl"):
        if map_id is not None:
            raise EvaluateInputError(f"{source}: --map applies to .npz/.npy input; JSON entries name their map")
        with _no_cyclic_gc():
            return _read_json_batch(raw, source, fmt, pool)
    return _read_array_batch(raw, source, fmt, pool, map_id)


# ----------------------------------------------------------------------------- scoring and output

def score_batch(batch: Batch, *, violation_mode: str = "sum", clip: bool = False):
    """(map ids, cost, length, violation) in entry order; refuses non-finite results."""
    cost, length, viol = np.empty(batch.n), np.empty(batch.n), np.empty(batch.n)
    map_of = np.empty(batch.n, dtype=object)
    for g in batch.groups:
        X = g.X
        if clip:
            b = g.map.bounds
            X = np.empty_like(X)
            np.clip(g.X[..., 0], b.xmin, b.xmax, out=X[..., 0])
            np.clip(g.X[..., 1], b.ymin, b.ymax, out=X[..., 1])
        c, L, v = CostModel(g.map, g.spline_points, g.beta, violation_mode).evaluate(X)
        bad = ~(np.isfinite(c) & np.isfinite(L) & np.isfinite(v))
        if bad.any():
            k = int(np.argmax(bad))
            what = [n for n, a in (("cost", c), ("length", L), ("violation", v)) if not np.isfinite(a[k])]
            big = float(np.abs(X[k]).max(initial=0.0))
            raise EvaluateInputError(
                f"{batch.source}, {batch.labels(g.index[k])}: the {' and '.join(what)} of this path is not finite "
                f"(largest |coordinate| {big:g}, map bounds {_bounds_text(g.map)}); refused. "
                "--clip clips the coordinates to the map bounds before scoring")
        idx = np.asarray(g.index)
        cost[idx], length[idx], viol[idx] = c, L, v
        map_of[idx] = g.map.id
    return map_of, cost, length, viol


def _bounds_text(m: Map) -> str:
    b = m.bounds
    return f"[{b.xmin:g}, {b.xmax:g}] x [{b.ymin:g}, {b.ymax:g}]"


def _numbers(a: np.ndarray) -> list[bytes]:
    """Each float in its shortest round-trip decimal form (orjson's writer: 0.00001 where
    Python's repr writes 1e-05; both read back as the same double)."""
    import orjson
    text = orjson.dumps(a, option=orjson.OPT_SERIALIZE_NUMPY)[1:-1]
    return text.split(b",") if len(a) else []


def format_json_lines(map_of, cost, length, viol) -> bytes:
    """One ``{"map", "cost", "length", "violation"}`` JSON object per line, in entry order."""
    quoted = {m: json.dumps(m).encode() for m in set(map_of.tolist())}
    maps = [quoted[m] for m in map_of.tolist()]
    fmt = b'{"map": %s, "cost": %s, "length": %s, "violation": %s}\n'
    return b"".join([fmt % row for row in zip(maps, _numbers(cost), _numbers(length), _numbers(viol))])


def _plain_id(m: str) -> bool:
    """A map id that the table writes as it is and orjson writes between two quotes, unescaped,
    and that holds none of the bytes :func:`format_table` looks for in orjson's text."""
    return m.isprintable() and not any(ch in m for ch in ',"\\[]')


def format_table(map_of, cost, length, viol) -> bytes:
    """CSV: header ``index,map,cost,length,violation``, one row per path."""
    ids = map_of.tolist()
    distinct = set(ids)
    if ids and all(_plain_id(m) for m in distinct):
        # The common case, in one orjson call instead of a format per row:
        # [[0,"M50",c,l,v],[1,...]] becomes the rows once the brackets between
        # rows are newlines and the quotes are gone (no number holds a quote,
        # a bracket or a comma-bracket, nor does any id here).
        import orjson
        text = orjson.dumps(list(zip(range(len(ids)), ids, cost.tolist(), length.tolist(), viol.tolist())))
        text = text.replace(b"],[", b"\n").replace(b'"', b"")
        return b"".join((TABLE_HEADER.encode(), b"\n", memoryview(text)[2:-2], b"\n"))  # one copy fewer
    quoted = {m: (json.dumps(m) if any(ch in m for ch in ',"\n') else m).encode() for m in distinct}
    maps = [quoted[m] for m in ids]
    rows = [b"%d,%s,%s,%s,%s\n" % row
            for row in zip(range(len(maps)), maps, _numbers(cost), _numbers(length), _numbers(viol))]
    return TABLE_HEADER.encode() + b"\n" + b"".join(rows)


def evaluate_bytes(raw: bytes, source: str, *, fmt: str | None = None, name: str | None = None, pool=None,
                   map_id: str | None = None, violation_mode: str = "sum", clip: bool = False) -> bytes:
    """The whole command: read, check, score, and the output (UTF-8 bytes)."""
    batch = read_batch(raw, source, fmt=fmt, name=name, pool=pool, map_id=map_id)
    return _output(batch, violation_mode, clip)


def _output(batch: Batch, violation_mode: str, clip: bool) -> bytes:
    scored = score_batch(batch, violation_mode=violation_mode, clip=clip)
    return format_json_lines(*scored) if batch.format in ("json", "jsonl") else format_table(*scored)


def evaluate_file(f, source: str, *, fmt: str | None = None, pool=None, map_id: str | None = None,
                  violation_mode: str = "sum", clip: bool = False) -> bytes:
    """:func:`evaluate_bytes` of ``f``, a file open for binary reading whose name is ``source``:
    the same output and the same errors. An ``.npz`` archive is read by ``np.load`` from the
    file, without a copy of the whole file in memory first (20 ms of CPU for the benchmark's
    19 MB); anything else is read whole. Errors reading the file raise OSError."""
    head = f.read(len(b"\x93NUMPY"))  # the format by name or magic needs no more (detect_format)
    if detect_format(head, source, fmt) == "npz":
        f.seek(0)
        return _output(_read_array_batch(f, source, "npz", pool, map_id), violation_mode, clip)
    return evaluate_bytes(head + f.read(), source, fmt=fmt, name=source, pool=pool, map_id=map_id,
                          violation_mode=violation_mode, clip=clip)
