"""Reading cranebench's metrics (``metrics.json``, ``metrics.csv``); summarising a folder.

Both files hold one record per run, in run order, for ``cranebench run`` (a *batch*) and for
``cranebench sweep`` (a *sweep*: every run also names its point and axis values). Whatever the file,
:func:`read_metrics` gives records of the same shape (a dict per run):

=================  ==========================================================================
key                value
=================  ==========================================================================
name               ``"<scenario>/<controller>"``, the run's name in traces.h5
scenario           str (a sweep's run: ``"<base>.<point>"``, e.g. ``"c1-waves.p0007"``)
controller         str, e.g. ``"proposed-asmc"``
gains              str, the gain set's name
status             ``"ok"``, ``"failed"`` or ``"cancelled"``
reason             str, why it failed; None when ok
failure_time_s     float [s] when it failed; None when ok
samples            int, controller samples simulated (None from a CSV, which does not hold it)
solver             dict of solver statistics (int, or float/None for local_error_*); a CSV holds
                   only ``steps`` and ``rhs_evaluations``
metrics            dict metric name -> float or None ("never" / not applicable); the name's suffix
                   is the unit (:func:`metric_unit`): ``w0.t_red_0.02rad_s`` [s],
                   ``w0.peak_swing_rad`` [rad], ``rms_tracking_error_m`` [m], ``max_abs_ux_N``
                   [N], ``chattering_ux_N_per_s`` [N/s]; ``w<i>.`` is metric window i (from t = 0
                   and from each perturbation, e.g. an impact)
timing             dict ``{"wall_time_s": float}`` (None from a CSV)
point              sweeps only: int, the point's index
point_name         sweeps only: str, ``"p0007"``
base               sweeps only: str, the base scenario
axis_values        sweeps only: dict axis name -> value (a number as float, a list, a str)
=================  ==========================================================================
"""
from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Optional

import numpy as np

from ._common import (FormatError, MissingFileError, Records, RunInfo, RunKeys,
                      UnknownRunError, existing_file, finite_or_none, parse_strict_json)
from .traces import open_traces

#: The leading columns of every metrics.csv (the metric columns follow).
CSV_FIXED_COLUMNS = ("scenario", "controller", "gains", "status", "reason", "failure_time_s",
                     "steps", "rhs_evaluations")
#: The columns a sweep's metrics.csv adds after the metrics (the axis names follow).
CSV_SWEEP_COLUMNS = ("point", "point_name", "base")


class MetricsTable(Records):
    """The records of a metrics file: a list of dicts (see the module docstring), plus

    ``path``          the file read
    ``format``        ``"json"`` or ``"csv"``
    ``kind``          ``"batch"`` (cranebench run) or ``"sweep"``
    ``version``       the cranebench version (metrics.json only; None from a CSV)
    ``sweep``         metrics.json of a sweep: its ``sweep`` member (description, shard,
                      points_expected, points_finished, complete); else None
    ``axes``          a sweep's axis names, in order ([] for a batch)
    ``metric_names``  every metric name, in order of first appearance
    """

    def __init__(self, records, path, fmt, kind, version=None, sweep=None, axes=(),
                 metric_names=()):
        super().__init__(records)
        self.path, self.format, self.kind = Path(path), fmt, kind
        self.version, self.sweep = version, sweep
        self.axes, self.metric_names = list(axes), list(metric_names)

    def run_names(self) -> list:
        """The runs' names (``"<scenario>/<controller>"``), in file order."""
        return [r["name"] for r in self]

    def get(self, name: str, controller: Optional[str] = None) -> dict:
        """The record of run ``name`` (or ``get(scenario, controller)``); raises
        :class:`UnknownRunError` listing the runs."""
        key = name if controller is None else f"{name}/{controller}"
        for r in self:
            if r["name"] == key:
                return r
        raise UnknownRunError(self.path, key, self.run_names())

    def by_key(self) -> dict:
        """``{(scenario, controller): record}``."""
        return {(r["scenario"], r["controller"]): r for r in self}

    def failed(self) -> list:
        """The records whose status is not ok."""
        return [r for r in self if r["status"] != "ok"]

    def values(self, field: str) -> np.ndarray:
        """One metric (``"w0.peak_swing_rad"``) or numeric field (``"failure_time_s"``, an axis
        name) over the records, as a float array with NaN for None."""
        out = []
        for r in self:
            flat = _flat(r)
            if field not in flat:
                raise FormatError(self.path, f"no metric or field '{field}'; metrics: "
                                  f"{', '.join(self.metric_names)}")
            v = flat[field]
            out.append(math.nan if v is None else v)
        return np.asarray(out, dtype=float)

    def runs(self) -> Records:
        """A :class:`RunInfo` per record."""
        return Records(_info(r, (str(self.path),)) for r in self)

    def _flat_rows(self):
        return [_flat(r) for r in self]

    def to_pandas(self):
        """A pandas DataFrame, one row per run, with the same columns from either file: name,
        scenario, controller, gains, status, reason, failure_time_s, samples, the solver
        statistics by name (steps, rhs_evaluations, and from a metrics.json the others),
        wall_time_s, each metric by name, and for a sweep point, point_name, base and each axis by
        name (``axis.<name>`` if it would clash). What a CSV does not hold (samples, wall_time_s)
        is None. Raises ImportError when pandas is missing."""
        return super().to_pandas()

    as_dataframe = to_pandas

    def __repr__(self):
        return f"<MetricsTable {str(self.path)!r} ({self.format}, {self.kind}): {len(self)} runs>"


def _flat(r: dict) -> dict:
    out = {k: r[k] for k in ("name", "scenario", "controller", "gains", "status", "reason",
                             "failure_time_s", "samples")}
    out.update(r["solver"])
    out["wall_time_s"] = (r.get("timing") or {}).get("wall_time_s")
    out.update(r["metrics"])
    if "point" in r:
        out.update({k: r[k] for k in ("point", "point_name", "base")})
        for axis, v in r["axis_values"].items():
            out[f"axis.{axis}" if axis in out else axis] = v
    return out


def _info(r: dict, sources) -> RunInfo:
    return RunInfo(r["name"], r["scenario"], r["controller"], r["gains"], r["status"],
                   r["reason"], r["failure_time_s"], r["samples"], None, tuple(sources))


def read_metrics(path) -> MetricsTable:
    """Reads a ``metrics.json`` or ``metrics.csv`` of ``cranebench run`` or ``cranebench sweep``
    (which one is detected), or the metrics of a folder (its metrics.json, else its metrics.csv).

    Returns a :class:`MetricsTable`: a list of one dict per run (module docstring), with
    ``to_pandas()`` when pandas is installed. Raises :class:`MissingFileError`, or
    :class:`FormatError` naming the file, the place and what is wrong.
    """
    p = Path(path)
    if p.is_dir():
        for name in ("metrics.json", "metrics.csv"):
            if (p / name).is_file():
                p = p / name
                break
        else:
            raise MissingFileError(p, "no metrics.json or metrics.csv in this folder")
    p = existing_file(p, "a cranebench metrics.json or metrics.csv")
    try:
        content = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise FormatError(p, f"not UTF-8 text ({e}), so not a cranebench metrics file") from None
    is_json = p.suffix.lower() == ".json" or (p.suffix.lower() != ".csv" and
                                              content.lstrip().startswith("{"))
    return _read_json(p, content) if is_json else _read_csv(p, content)


# ---------------------------------------------------------------------------------------------
# metrics.json


def _read_json(path: Path, content: str) -> MetricsTable:
    doc = parse_strict_json(content, path)
    if not isinstance(doc, dict) or not isinstance(doc.get("runs"), list):
        raise FormatError(path, "no 'runs' list: not a cranebench metrics.json")
    records, names, keys = [], {}, RunKeys(path)
    for i, run in enumerate(doc["runs"]):
        where = f"runs[{i}]"
        if not isinstance(run, dict):
            raise FormatError(path, f"{where}: not an object")
        get = _getter(path, where, run)
        rec = _record(get("scenario", str), get("controller", str), get("gains", str),
                      get("status", str), get("reason", str, True),
                      get("failure_time_s", float, True), get("samples", int),
                      get("solver", dict), get("metrics", dict), get("timing", dict, True))
        keys.add(rec["scenario"], rec["controller"], rec["gains"], where)
        for k, v in rec["metrics"].items():
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise FormatError(path, f"{where}.metrics.{k}: not a number or null: {v!r}")
            rec["metrics"][k] = None if v is None else float(v)
        names.update(dict.fromkeys(rec["metrics"]))
        if "point" in run:
            rec.update(point=get("point", int), point_name=get("point_name", str),
                       base=get("base", str),
                       axis_values={k: _axis_value(v) for k, v in get("axis_values", dict).items()})
        records.append(rec)
    sweep = doc.get("sweep")
    kind = "sweep" if sweep is not None or any("point" in r for r in records) else "batch"
    axes = list(records[0]["axis_values"]) if kind == "sweep" and records else []
    return MetricsTable(records, path, "json", kind, doc.get("cranebench_version"), sweep, axes,
                        names)


def _getter(path, where, obj):
    def get(key, kind, nullable=False):
        if key not in obj:
            raise FormatError(path, f"{where}: no '{key}' member: not a cranebench metrics.json")
        v = obj[key]
        if v is None and nullable:
            return None
        ok = isinstance(v, kind) and not isinstance(v, bool)
        if kind is float:
            ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        if not ok:
            raise FormatError(path, f"{where}.{key}: expected {kind.__name__}, got {v!r}")
        return float(v) if kind is float else v
    return get


def _axis_value(v):
    """Scalar numbers as float (a CSV cannot tell 1 from 1.0); lists and strings as they are."""
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v


def _record(scenario, controller, gains, status, reason, failure_time_s, samples, solver,
            metrics, timing):
    return {"name": f"{scenario}/{controller}", "scenario": scenario, "controller": controller,
            "gains": gains, "status": status, "reason": reason or None,
            "failure_time_s": finite_or_none(failure_time_s), "samples": samples,
            "solver": solver, "metrics": metrics, "timing": timing}


# ---------------------------------------------------------------------------------------------
# metrics.csv


def _read_csv(path: Path, content: str) -> MetricsTable:
    rows = list(csv.reader(io.StringIO(content, newline="")))
    if not rows or tuple(rows[0][:len(CSV_FIXED_COLUMNS)]) != CSV_FIXED_COLUMNS:
        raise FormatError(path, "the header does not begin with "
                          f"'{','.join(CSV_FIXED_COLUMNS)}': not a cranebench metrics.csv")
    header = rows[0]
    n_fixed = len(CSV_FIXED_COLUMNS)
    sweep_at = next((i for i in range(n_fixed, len(header))
                     if tuple(header[i:i + 3]) == CSV_SWEEP_COLUMNS), None)
    metric_names = header[n_fixed:sweep_at]
    axes = header[sweep_at + 3:] if sweep_at is not None else []
    records, keys = [], RunKeys(path)
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise FormatError(path, f"line {line}: {len(row)} fields, the header has "
                              f"{len(header)}")
        cell = dict(zip(header, row))

        def number(column, kind=float):
            v = cell[column]
            if v == "":
                return None
            try:
                value = kind(v)
            except ValueError:
                value = None
            if value is None or not math.isfinite(value):  # cranebench writes null as ""
                raise FormatError(path, f"line {line}, column '{column}': not "
                                  f"{'an integer' if kind is int else 'a finite number'}: {v!r}")
            return value

        keys.add(cell["scenario"], cell["controller"], cell["gains"], f"line {line}")
        rec = _record(cell["scenario"], cell["controller"], cell["gains"], cell["status"],
                      cell["reason"], number("failure_time_s"), None,
                      {"steps": number("steps", int),
                       "rhs_evaluations": number("rhs_evaluations", int)},
                      {m: number(m) for m in metric_names}, None)
        if sweep_at is not None:
            rec.update(point=number("point", int), point_name=cell["point_name"],
                       base=cell["base"],
                       axis_values={a: _axis_value(_json_or_text(row[sweep_at + 3 + k]))
                                    for k, a in enumerate(axes)})
        records.append(rec)
    return MetricsTable(records, path, "csv", "batch" if sweep_at is None else "sweep",
                        axes=axes, metric_names=metric_names)


def _json_or_text(cell: str):
    try:
        return json.loads(cell)
    except ValueError:
        return cell


# ---------------------------------------------------------------------------------------------
# A folder


def list_runs(folder) -> Records:
    """Summarises the runs of an output folder of ``cranebench run`` or ``cranebench sweep`` (or
    of one output file) from whatever it holds: metrics.json (else metrics.csv), traces.h5, and a
    sweep's ``traces/p*/traces.h5``. Returns a :class:`RunInfo` per run in run order, each with
    the files it was found in (``sources``) and, when a traces file holds it, its trace rows.

    Raises :class:`MissingFileError` when the folder does not exist or holds no cranebench
    output, :class:`FormatError` when a file is malformed or two files disagree on a run's
    status.
    """
    p = Path(folder)
    if not p.exists():
        raise MissingFileError(p, "no such file or folder")
    if p.is_file():
        metrics = [p] if p.suffix.lower() in (".json", ".csv") else []
        traces = [] if metrics else [p]
    else:
        metrics = [m for m in (p / "metrics.json", p / "metrics.csv") if m.is_file()][:1]
        traces = [t for t in [p / "traces.h5", *sorted(p.glob("traces/p*/traces.h5"))]
                  if t.is_file()]
    if not metrics and not traces:
        raise MissingFileError(p, "holds no cranebench output (looked for metrics.json, "
                               "metrics.csv, traces.h5, traces/p*/traces.h5)")
    merged = {}
    for m in metrics:
        for info in read_metrics(m).runs():
            merged[info.name] = info
    for t in traces:
        with open_traces(t) as tr:
            for info in tr.runs():
                old = merged.get(info.name)
                if old is None:
                    merged[info.name] = info
                    continue
                if old.status != info.status:
                    raise FormatError(p, f"run '{info.name}' is {old.status} in "
                                      f"{', '.join(old.sources)} but {info.status} in {t}")
                merged[info.name] = RunInfo(
                    old.name, old.scenario, old.controller, old.gains or info.gains, old.status,
                    old.reason or info.reason, old.failure_time_s, old.samples or info.samples,
                    info.trace_samples, old.sources + info.sources)
    return Records(merged.values())


__all__ = ["read_metrics", "list_runs", "MetricsTable", "CSV_FIXED_COLUMNS", "CSV_SWEEP_COLUMNS"]
