"""Shared pieces of the reader: exceptions, run summaries, record lists and small helpers."""
from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path
from typing import Any, Iterable, Optional, Sequence

#: The values of a run's ``status`` in every cranebench output.
STATUSES = ("ok", "failed", "cancelled")


# ---------------------------------------------------------------------------------------------
# Exceptions


class ResultsError(Exception):
    """Base of every error of this package. ``path`` is the file or folder concerned (or None)."""

    def __init__(self, path: Optional[os.PathLike | str], message: str):
        self.path = None if path is None else str(path)
        self.message = message
        super().__init__(message if path is None else f"{path}: {message}")

    def __str__(self) -> str:  # KeyError would otherwise print the repr of the message
        return self.args[0]


class MissingFileError(ResultsError, FileNotFoundError):
    """The file (or a folder's expected output file) does not exist."""


class FormatError(ResultsError, ValueError):
    """The file exists but is not a cranebench output, or is malformed (the message says what)."""


class UnknownNameError(ResultsError, KeyError):
    """A run, dataset, column or metric name that the file does not hold (the message lists the
    known ones)."""


class UnknownRunError(UnknownNameError):
    """A run name the file does not hold; ``known`` lists the runs it does hold."""

    def __init__(self, path, name: str, known: Sequence[str]):
        self.name = name
        self.known = list(known)
        super().__init__(path, f"no run '{name}'; runs: {_listing(known)}")


def _listing(names: Iterable[str], limit: int = 40) -> str:
    names = list(names)
    if not names:
        return "(none)"
    text = ", ".join(names[:limit])
    return text + (f", ... ({len(names)} in all)" if len(names) > limit else "")


# ---------------------------------------------------------------------------------------------
# Run summaries and record lists


class HasStatus:
    """``ok`` and ``failed`` from a ``status`` attribute."""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def failed(self) -> bool:
        """True for any status but ok (failed, cancelled)."""
        return self.status != "ok"


@dataclasses.dataclass(frozen=True)
class RunInfo(HasStatus):
    """One run as the outputs record it (a row of :meth:`TracesFile.runs` or :func:`list_runs`).

    name            ``"<scenario>/<controller>"``, e.g. ``"harsh/proposed-asmc"`` (a sweep's run:
                    ``"c1-waves.p0007/proposed-asmc"``): the HDF5 group below ``/runs``
    scenario, controller, gains
                    the scenario's name, the control law, the gain set's name (None if unknown)
    status          ``"ok"``, ``"failed"`` or ``"cancelled"``
    reason          why the run failed (None for an ok run)
    failure_time_s  simulated time of the failure [s] (None for an ok run)
    samples         controller samples simulated, at the full rate (None if unknown)
    trace_samples   rows of the run's HDF5 trace (None when no traces.h5 was read)
    sources         the files the summary was read from
    """

    name: str
    scenario: str
    controller: str
    gains: Optional[str]
    status: str
    reason: Optional[str]
    failure_time_s: Optional[float]
    samples: Optional[int]
    trace_samples: Optional[int]
    sources: tuple = ()

    def as_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["sources"] = list(self.sources)
        return d


class Records(list):
    """A list of records (dicts or :class:`RunInfo`) that can become a pandas DataFrame."""

    def _flat_rows(self) -> list:
        return [r.as_dict() if isinstance(r, RunInfo) else dict(r) for r in self]

    def to_pandas(self):
        """A pandas DataFrame, one row per record. Raises ImportError when pandas is missing."""
        return require_pandas().DataFrame(self._flat_rows())

    as_dataframe = to_pandas


def require_pandas():
    """The pandas module, or an ImportError that says it is optional."""
    try:
        import pandas
    except ImportError as e:
        raise ImportError("cranebench_results: DataFrames need pandas (Debian: python3-pandas); "
                          "everything else works without it") from e
    return pandas


def have_pandas() -> bool:
    """Whether pandas can be imported (DataFrame methods work)."""
    try:
        require_pandas()
    except ImportError:
        return False
    return True


# ---------------------------------------------------------------------------------------------
# Helpers


def existing_file(path, what: str, default_name: Optional[str] = None) -> Path:
    """``path`` as a Path to an existing file; a folder stands for ``folder/default_name``."""
    p = Path(path)
    if p.is_dir() and default_name is not None:
        if not (p / default_name).is_file():
            raise MissingFileError(p, f"no {default_name} in this folder ({what})")
        p = p / default_name
    if not p.exists():
        raise MissingFileError(p, f"no such file ({what})")
    if not p.is_file():
        raise FormatError(p, f"not a regular file ({what})")
    return p


def text(value) -> str:
    """An attribute value as str (h5py gives str for UTF-8 strings, bytes for ASCII ones)."""
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if hasattr(value, "shape") and getattr(value, "shape", None) == ():
        return text(value[()])
    return str(value)


def finite_or_none(value) -> Optional[float]:
    """float(value), or None for None and NaN (cranebench writes NaN or null for "none")."""
    if value is None:
        return None
    v = float(value)
    return None if math.isnan(v) else v


def parse_json_text(value, where: str, path) -> Any:
    try:
        return json.loads(value)
    except (TypeError, ValueError) as e:
        raise FormatError(path, f"{where}: not valid JSON ({e})") from None


def _strict_object(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicate key {key!r}")
        out[key] = value
    return out


def _finite_float(text):
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"number {text} is out of the range of a double")
    return value


def _not_json(name):
    raise ValueError(f"{name} is not JSON")


def parse_strict_json(content: str, path) -> Any:
    """JSON text as cranebench reads it (``check`` and every loader): no duplicate keys, no NaN or
    Infinity, no number beyond the range of a double. Python's json would take all three."""
    try:
        return json.loads(content, object_pairs_hook=_strict_object, parse_float=_finite_float,
                          parse_constant=_not_json)
    except ValueError as e:
        raise FormatError(path, f"not valid JSON ({e})") from None


class RunKeys:
    """The rule of ``check``'s reader of metrics files: no run (scenario, controller, gains) twice,
    since one would hide the other."""

    def __init__(self, path):
        self.path, self.seen = path, {}

    def add(self, scenario, controller, gains, where: str):
        key = f"{scenario}/{controller}/{gains}"
        if key in self.seen:
            raise FormatError(self.path, f"{where}: run '{key}' appears twice (also at "
                              f"{self.seen[key]}): one of them would hide the other")
        self.seen[key] = where


_METRIC_UNIT_SUFFIXES = (("_N_per_s", "N/s"), ("_rad", "rad"), ("_s", "s"), ("_m", "m"),
                         ("_N", "N"))


def metric_unit(name: str) -> str:
    """The unit of a metric from its name's suffix: ``"w0.t_red_0.02rad_s"`` -> ``"s"``,
    ``"w0.peak_swing_rad"`` -> ``"rad"``, ``"rms_tracking_error_m"`` -> ``"m"``,
    ``"max_abs_ux_N"`` -> ``"N"``, ``"chattering_ux_N_per_s"`` -> ``"N/s"``; ``""`` if none."""
    for suffix, unit in _METRIC_UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return ""


def seeds_of(config: Any, pointer: str = "") -> dict:
    """Every ``seed`` member of a resolved scenario, by JSON pointer: ``{"/sensors/seed": 1}``."""
    out = {}
    if isinstance(config, dict):
        for k, v in config.items():
            p = f"{pointer}/{str(k).replace('~', '~0').replace('/', '~1')}"
            if k == "seed" and isinstance(v, int) and not isinstance(v, bool):
                out[p] = v
            else:
                out.update(seeds_of(v, p))
    elif isinstance(config, list):
        for i, v in enumerate(config):
            out.update(seeds_of(v, f"{pointer}/{i}"))
    return out
