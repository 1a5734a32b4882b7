"""Reading cranebench's HDF5 traces (``traces.h5``).

Layout (docs/outputs.md; written by output/run_outputs.cpp and sim/run_recorder.cpp): one group
per run, ``/runs/<scenario>/<controller>``, holding IEEE doubles, each dataset with a ``units``
attribute (one unit, or one per column, comma-separated) and a ``columns`` attribute (the column
names). Every ``trace_every``-th controller sample is kept (``--trace-every``, default 10, so
100 Hz at the 1 kHz controller rate); the run's metrics were computed at the full rate.

===================  =======  ===========================================================
dataset              shape    columns [units]
===================  =======  ===========================================================
t                    (N,)     time [s]
q                    (N, 4)   x, y [m], delta, theta [rad]
qd                   (N, 4)   x_rate, y_rate [m/s], delta_rate, theta_rate [rad/s]
u_cmd, u             (N, 2)   ux, uy: commanded and applied (limited, delayed) force [N]
u_eq, u_sw           (N, 2)   ux, uy: equivalent and switching parts of the command [N]
sigma                (N, 2)   sigma1, sigma2: sliding variables [m/s]
K, K_star            (N, 1)   adaptive gains [N]
epsilon              (N, 1)   boundary-layer width [m/s]
psi, psi_hat         (N, 2)   Psi and its estimate [m/s^2]
target               (N, 6)   x_d, y_d [m], their rates [m/s] and accelerations [m/s^2]
target_inertial      (N, 2)   X_d, Y_d [m]
ship                 (N, 9)   roll, pitch [rad] and heave [m], each with rate and acceleration
payload_position     (N, 3)   X, Y, Z inertial [m]
disturbance          (N, 7)   payload force Fx, Fy, Fz [N]; generalized Qx, Qy [N],
                              Qdelta, Qtheta [N*m]
===================  =======  ===========================================================

The units are always read from the file, never assumed: ``run.units["delta"] == "rad"``.
A run that failed before its first sample has no datasets at all; one that failed later has the
samples up to its failure.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Optional

import numpy as np

try:
    import h5py
except ImportError as e:  # pragma: no cover - environment problem
    raise ImportError("cranebench_results needs h5py (Debian: python3-h5py; use /usr/bin/python3)"
                      ) from e

from ._common import (FormatError, HasStatus, Records, ResultsError, RunInfo, UnknownNameError,
                      UnknownRunError, _listing, existing_file, finite_or_none, parse_json_text,
                      require_pandas, seeds_of, text)

#: The datasets of a run in the order cranebench writes them (sim/run_recorder.cpp, TraceDatasets()).
DATASET_ORDER = ("t", "q", "qd", "u_cmd", "u", "u_eq", "u_sw", "sigma", "K", "K_star", "epsilon",
                 "psi", "psi_hat", "target", "target_inertial", "ship", "payload_position",
                 "disturbance")


def open_traces(path) -> "TracesFile":
    """Opens a cranebench ``traces.h5`` (or the ``traces.h5`` of a folder) for reading.

    Use it as a context manager (``with open_traces("out/traces.h5") as tr: ...``) or call
    ``close()``; the arrays of a :class:`Run` are read from the open file on first use.

    Raises :class:`MissingFileError` (no such file), :class:`FormatError` (not HDF5, or no
    ``/runs`` group of run groups: not a cranebench traces file).
    """
    return TracesFile(path)


class TracesFile(Mapping):
    """A cranebench ``traces.h5``: a read-only mapping from run name (``"harsh/proposed-asmc"``)
    to :class:`Run`.

    ``path``     the file
    ``version``  the cranebench version that wrote it (root attribute ``version``)
    """

    def __init__(self, path):
        self.path = existing_file(path, "a cranebench traces.h5", "traces.h5")
        if not h5py.is_hdf5(self.path):
            raise FormatError(self.path, "not an HDF5 file, so not a cranebench traces.h5")
        try:
            self._file = h5py.File(self.path, "r")
        except OSError as e:
            raise FormatError(self.path, f"cannot be opened as HDF5 ({e})") from None
        try:
            self._groups = self._find_runs()
        except BaseException:
            self._file.close()
            raise
        self.version = text(self._file.attrs["version"]) if "version" in self._file.attrs else None
        self._runs = {}

    def _find_runs(self) -> dict:
        runs = self._file.get("runs")
        if not isinstance(runs, h5py.Group):
            raise FormatError(self.path, "no /runs group: not a cranebench traces.h5")
        groups = {}
        for scenario, sg in runs.items():
            if not isinstance(sg, h5py.Group):
                raise FormatError(self.path, f"/runs/{scenario} is not a group: not a cranebench "
                                  "traces.h5")
            for controller, g in sg.items():
                if not isinstance(g, h5py.Group) or "status" not in g.attrs:
                    raise FormatError(self.path, f"/runs/{scenario}/{controller} is not a run "
                                      "group (no 'status' attribute): not a cranebench traces.h5")
                groups[f"{scenario}/{controller}"] = g
        return groups

    # -- the mapping

    def __getitem__(self, name) -> "Run":
        return self.run(name)

    def __iter__(self):
        self._require_open()
        return iter(self._groups)

    def __len__(self):
        return len(self._groups)

    def __contains__(self, name):
        return isinstance(name, str) and self._key(name) in self._groups

    # -- runs

    def run_names(self) -> list:
        """Every run's name, ``"<scenario>/<controller>"``, sorted by name: HDF5 lists the groups of
        these files by name (it records no creation order); metrics.json has the run order."""
        return list(self._groups)

    def scenarios(self) -> list:
        """The scenario names (``/runs/<scenario>``), sorted."""
        return list(dict.fromkeys(n.split("/", 1)[0] for n in self._groups))

    def run(self, name: str, controller: Optional[str] = None) -> "Run":
        """The run ``name`` (``"harsh/proposed-asmc"``, also ``"/runs/harsh/proposed-asmc"``),
        or ``run("harsh", "proposed-asmc")``. Raises :class:`UnknownRunError` listing the runs."""
        self._require_open()
        key = self._key(name if controller is None else f"{name}/{controller}")
        if key not in self._groups:
            raise UnknownRunError(self.path, key, list(self._groups))
        if key not in self._runs:
            self._runs[key] = Run(self, key, self._groups[key])
        return self._runs[key]

    def runs(self, scenario: Optional[str] = None) -> Records:
        """A :class:`RunInfo` per run (status, reason, failure time, samples, trace rows), sorted
        by name; only those of ``scenario`` when given (an unknown one raises
        :class:`UnknownNameError`)."""
        if scenario is not None and scenario not in self.scenarios():
            raise UnknownNameError(self.path, f"no scenario '{scenario}'; scenarios: "
                                   f"{_listing(self.scenarios())}")
        return Records(self.run(n).info for n in self._groups
                       if scenario is None or n.split("/", 1)[0] == scenario)

    def select(self, scenario: Optional[str] = None, controller: Optional[str] = None) -> list:
        """The :class:`Run` objects of one scenario and/or one controller (all when neither is
        given), sorted by name; e.g. ``tr.select("harsh")`` for the figures of one scenario."""
        return [self.run(n) for n in self._groups
                if scenario in (None, n.split("/", 1)[0])
                and controller in (None, n.split("/", 1)[1])]

    # -- lifetime

    def close(self):
        self._file.close()

    @property
    def closed(self) -> bool:
        return not self._file.id.valid

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return f"<TracesFile {str(self.path)!r}: {len(self)} runs>"

    def _require_open(self):
        if self.closed:
            raise ResultsError(self.path, "the traces file was closed")

    @staticmethod
    def _key(name: str) -> str:
        name = name.strip("/")
        return name[len("runs/"):] if name.startswith("runs/") else name


class _DatasetInfo:
    __slots__ = ("name", "columns", "units", "column_units", "shape")

    def __init__(self, path, group_name, dataset):
        self.name = dataset.name.rsplit("/", 1)[-1]
        self.shape = dataset.shape
        self.columns = [text(c) for c in dataset.attrs.get("columns", [])]
        self.units = text(dataset.attrs.get("units", ""))
        ncols = 1 if len(self.shape) == 1 else self.shape[1]
        where = f"{group_name}/{self.name}"
        if len(self.columns) != ncols:
            raise FormatError(path, f"{where}: {len(self.columns)} names in 'columns' for "
                              f"{ncols} columns")
        units = [u.strip() for u in self.units.split(",")]
        if len(units) == 1:
            units = units * ncols
        if len(units) != ncols:
            raise FormatError(path, f"{where}: 'units' ({self.units!r}) gives {len(units)} units "
                              f"for {ncols} columns")
        self.column_units = units


class Run(HasStatus):
    """One run (``/runs/<scenario>/<controller>``): its attributes, read at once, and its trace
    arrays, read on first use (float64 numpy arrays; do not modify them, they are cached).

    Arrays, by name (``run[name]``; see the module docstring for the datasets):
      - a dataset name gives the dataset as stored: ``run["t"]`` (N,), ``run["q"]`` (N, 4),
        ``run["K"]`` (N, 1);
      - a column name gives that column as a 1-D array: ``run["delta"]`` is ``run["q"][:, 2]``;
        a name that several datasets use (``ux``) must be qualified, ``run["u_sw.ux"]``.
    ``run.units[name]`` is the unit of the same name (``"rad"`` for ``"delta"``; a dataset's
    whole ``units`` attribute, ``"m, m, rad, rad"`` for ``"q"``); ``run.columns[dataset]`` its
    column names.

    Attributes (from the run group's attributes):
      name, scenario, controller   ``"harsh/proposed-asmc"``, ``"harsh"``, ``"proposed-asmc"``
      status, ok, failed           ``"ok"``/``"failed"``/``"cancelled"``, status == ok, != ok
      reason                       why it failed (None when ok)
      failure_time_s               simulated time of the failure [s] (None when ok)
      samples                      controller samples simulated (full rate)
      wall_time_s                  wall-clock time of the run [s]
      gains_name, gains            the gain set's name and its resolved values (dict; every key
                                   carries its unit as a suffix, e.g. ``force_limit_N``)
      scenario_config              the resolved scenario (dict; keys carry units, e.g.
                                   ``simulation.duration_s``)
      scenario_file                the scenario file the run was loaded from
      seeds                        every ``seed`` of the scenario by JSON pointer, e.g.
                                   ``{"/sensors/seed": 1}`` (empty when it has none)
      solver_stats                 dict: steps, rhs_evaluations, error_test_failures, ...
      metrics                      dict: the run's metrics (names carry units, see
                                   :func:`metric_unit`); None for "never" / not applicable
      version                      the cranebench version that wrote it
      attrs                        every attribute, decoded (str, float, int)
    Derived: ``t`` [s], ``trace_samples`` (rows), ``sample_period_s`` [s], ``duration_s`` [s],
    ``trace_every``.
    """

    def __init__(self, traces: TracesFile, name: str, group):
        self._traces = traces
        self._group = group
        self._cache = {}
        self.name = name
        path = traces.path
        self.attrs = {k: (text(v) if isinstance(v, (str, bytes)) else v.item()
                          if hasattr(v, "item") else v) for k, v in group.attrs.items()}
        a = self.attrs
        self.scenario = a.get("scenario", name.split("/", 1)[0])
        self.controller = a.get("controller", name.split("/", 1)[1])
        self.status = a["status"]
        self.reason = a.get("reason") or None
        self.failure_time_s = finite_or_none(a.get("failure_time_s"))
        self.samples = int(a["samples"]) if "samples" in a else None
        self.wall_time_s = finite_or_none(a.get("wall_time_s"))
        self.gains_name = a.get("gains_name")
        self.scenario_file = a.get("scenario_file")
        self.version = a.get("version")
        where = f"/runs/{name}"

        def parsed(attribute, default):
            if attribute not in a:
                return default
            return parse_json_text(a[attribute], f"{where} attribute '{attribute}'", path)

        self.scenario_config = parsed("scenario_json", {})
        self.gains = parsed("gains_json", {})
        self.solver_stats = parsed("solver_stats", {})
        self.metrics = parsed("metrics_json", {})
        self.seeds = seeds_of(self.scenario_config)
        self._datasets = {}
        names = [k for k, v in group.items() if isinstance(v, h5py.Dataset)]
        order = {n: i for i, n in enumerate(DATASET_ORDER)}
        for n in sorted(names, key=lambda n: (order.get(n, len(order)), n)):
            self._datasets[n] = _DatasetInfo(path, where, group[n])
        # A law loaded from a library traces its declared signals as law_signals/<name>.
        signals = group.get("law_signals")
        if isinstance(signals, h5py.Group):
            for n in sorted(k for k, v in signals.items() if isinstance(v, h5py.Dataset)):
                self._datasets[f"law_signals/{n}"] = _DatasetInfo(path, f"{where}/law_signals",
                                                                  signals[n])
        self.columns = {n: list(d.columns) for n, d in self._datasets.items()}
        self.units = _Units(self)

    @property
    def info(self) -> RunInfo:
        """This run's :class:`RunInfo`."""
        return RunInfo(self.name, self.scenario, self.controller, self.gains_name, self.status,
                       self.reason, self.failure_time_s, self.samples, self.trace_samples,
                       (str(self._traces.path),))

    # -- arrays

    def datasets(self) -> list:
        """The dataset names in layout order (empty when the run recorded no sample)."""
        return list(self._datasets)

    def has(self, name: str) -> bool:
        """Whether ``run[name]`` would find an array."""
        try:
            self._resolve(name)
        except UnknownNameError:
            return False
        return True

    __contains__ = has

    def __getitem__(self, name: str) -> np.ndarray:
        dataset, index = self._resolve(name)
        data = self._read(dataset)
        return data if index is None else data[:, index] if data.ndim == 2 else data

    def get(self, name: str, default=None):
        """``run[name]``, or ``default`` when the run has no such array."""
        try:
            return self[name]
        except UnknownNameError:
            return default

    def column(self, dataset: str, column: Optional[str] = None) -> np.ndarray:
        """A 1-D array: column ``column`` of ``dataset`` (``column("q", "delta")``), the only
        column of a one-column dataset (``column("K")``), or the column named ``dataset``
        (``column("delta")``)."""
        if column is not None:
            return self[f"{dataset}.{column}"]
        d, index = self._resolve(dataset)
        if index is None:
            info = self._datasets[d]
            if len(info.columns) != 1:
                raise UnknownNameError(self._traces.path, f"/runs/{self.name}/{d} has "
                                       f"{len(info.columns)} columns ({', '.join(info.columns)}): "
                                       "name one")
            index = 0
        data = self._read(d)
        return data[:, index] if data.ndim == 2 else data

    def unit(self, dataset: str, column: Optional[str] = None) -> str:
        """The unit of ``run.column(dataset, column)``."""
        return self.units[dataset if column is None else f"{dataset}.{column}"]

    @property
    def t(self) -> np.ndarray:
        """The trace's time vector [s] (empty when the run recorded no sample)."""
        return self._read("t") if "t" in self._datasets else np.zeros(0)

    @property
    def trace_samples(self) -> int:
        """Rows of the trace: ``(samples - 1) // trace_every + 1`` (0 without datasets)."""
        return self._datasets["t"].shape[0] if "t" in self._datasets else 0

    @property
    def sample_period_s(self) -> Optional[float]:
        """The controller's sample period [s] (``simulation.sample_period_s``)."""
        return finite_or_none(self.scenario_config.get("simulation", {}).get("sample_period_s"))

    @property
    def duration_s(self) -> Optional[float]:
        """The scenario's duration [s] (``simulation.duration_s``; a failed run stops sooner)."""
        return finite_or_none(self.scenario_config.get("simulation", {}).get("duration_s"))

    @property
    def trace_every(self) -> Optional[int]:
        """The decimation: every how many controller samples a trace row was kept, from the
        spacing of ``t`` and the sample period (None with fewer than two rows)."""
        dt = self.sample_period_s
        if self.trace_samples < 2 or not dt:
            return None
        t = self.t
        return int(round((t[1] - t[0]) / dt))

    def arrays(self) -> dict:
        """Every dataset, read: ``{name: array}`` in layout order."""
        return {n: self._read(n) for n in self._datasets}

    def to_pandas(self):
        """The trace as a pandas DataFrame indexed by ``t`` [s], one column per dataset column,
        named ``"<dataset>.<column>"`` (``"q.delta"``); the units are in ``df.attrs["units"]``.
        Raises ImportError when pandas is missing."""
        pd = require_pandas()
        data, units = {}, {}
        for n, info in self._datasets.items():
            if n == "t":
                continue
            values = self._read(n).reshape(self.trace_samples, -1)
            for i, c in enumerate(info.columns):
                data[f"{n}.{c}"] = values[:, i]
                units[f"{n}.{c}"] = info.column_units[i]
        df = pd.DataFrame(data, index=pd.Index(self.t, name="t"))
        df.attrs["units"] = units
        return df

    as_dataframe = to_pandas

    def __repr__(self):
        return (f"<Run {self.name!r} {self.status}: {self.trace_samples} trace rows, "
                f"{len(self._datasets)} datasets>")

    # -- internals

    def _read(self, dataset: str) -> np.ndarray:
        if dataset not in self._cache:
            self._traces._require_open()
            try:
                arr = np.asarray(self._group[dataset][()], dtype=float)
            except OSError as e:  # a damaged chunk: h5py's "Can't read data (inflate() failed)"
                raise FormatError(self._traces.path, f"{self._group.name}/{dataset}: cannot "
                                  f"read the data, the file is damaged ({e})") from None
            arr.setflags(write=False)
            self._cache[dataset] = arr
        return self._cache[dataset]

    def _resolve(self, name: str):
        """(dataset, column index or None for the whole dataset)."""
        if name in self._datasets:
            return name, None
        if "." in name:
            d, c = name.split(".", 1)
            if d in self._datasets and c in self._datasets[d].columns:
                return d, self._datasets[d].columns.index(c)
        owners = [(d, info.columns.index(name)) for d, info in self._datasets.items()
                  if name in info.columns]
        if len(owners) == 1:
            return owners[0]
        where = f"/runs/{self.name}"
        if owners:
            raise UnknownNameError(self._traces.path, f"{where}: column '{name}' is in "
                                   f"{len(owners)} datasets, name one of: "
                                   f"{', '.join(f'{d}.{name}' for d, _ in owners)}")
        if not self._datasets:
            raise UnknownNameError(self._traces.path, f"{where}: no '{name}': the run has no "
                                   f"trace datasets (status {self.status}, "
                                   f"{self.samples} samples)")
        raise UnknownNameError(self._traces.path, f"{where}: no dataset or column '{name}'; "
                               f"datasets: {_listing(self._datasets)}")


class _Units(Mapping):
    """``run.units[name]``: a dataset's ``units`` attribute, or one column's unit."""

    def __init__(self, run: Run):
        self._run = run

    def __getitem__(self, name: str) -> str:
        dataset, index = self._run._resolve(name)
        info = self._run._datasets[dataset]
        return info.units if index is None else info.column_units[index]

    def __iter__(self):
        for d, info in self._run._datasets.items():
            yield d
            for c in info.columns:
                yield f"{d}.{c}"

    def __len__(self):
        return sum(1 + len(i.columns) for i in self._run._datasets.values())


__all__ = ["open_traces", "TracesFile", "Run", "DATASET_ORDER"]
