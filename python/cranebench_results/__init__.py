"""Reading cranebench's outputs in Python (numpy + h5py; pandas DataFrames when pandas exists).

    from cranebench_results import open_traces, read_metrics, list_runs

    with open_traces("out/traces.h5") as tr:          # HDF5 traces
        for info in tr.runs():                          # name, status, reason, failure time, ...
            print(info.name, info.status, info.reason)
        run = tr.run("harsh/proposed-asmc")
        t, delta = run.t, run["delta"]                  # [s], [rad]: run.units["delta"] == "rad"
        u_sw = run["u_sw"]                              # (N, 2) [N], columns ux, uy
        run.metrics["w0.t_red_0.02rad_s"]               # metrics of the run [s] (None: never)

    m = read_metrics("out/metrics.json")               # or metrics.csv, of a run or a sweep
    m.kind, m.run_names(), m[0]["metrics"]["w0.peak_swing_rad"]
    df = m.to_pandas()                                  # needs pandas
    list_runs("out")                                    # status of every run of a folder

Errors are :class:`ResultsError` subclasses naming the file and what is wrong:
:class:`MissingFileError` (also a FileNotFoundError), :class:`FormatError` (a ValueError: not a
cranebench output, or malformed), :class:`UnknownRunError` / :class:`UnknownNameError` (KeyErrors
listing the names the file holds).

Use Debian's interpreter, /usr/bin/python3 (python3-numpy, python3-h5py, optional python3-pandas).
"""
from ._common import (STATUSES, FormatError, MissingFileError, Records, ResultsError, RunInfo,
                      UnknownNameError, UnknownRunError, have_pandas, metric_unit)
from .metrics import MetricsTable, list_runs, read_metrics
from .traces import DATASET_ORDER, Run, TracesFile, open_traces

__version__ = "0.1.0"

__all__ = [
    "open_traces", "read_metrics", "list_runs", "metric_unit", "have_pandas",
    "TracesFile", "Run", "RunInfo", "MetricsTable", "Records", "DATASET_ORDER", "STATUSES",
    "ResultsError", "MissingFileError", "FormatError", "UnknownNameError", "UnknownRunError",
]
