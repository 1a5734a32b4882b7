"""read_metrics and list_runs on real outputs of `cranebench run` and `cranebench sweep`."""
import json
import shutil
import unittest

import numpy as np

import _support as S
from cranebench_results import (FormatError, MissingFileError, UnknownRunError, have_pandas,
                                list_runs, metric_unit, open_traces, read_metrics)

BATCH_NAMES = [f"harsh/{c}" for c in S.CONTROLLERS]  # run order: the scenario's controllers
SWEEP_NAMES = [f"c4-impact.p{p:04d}/{c}" for p in range(S.SWEEP_POINTS) for c in S.CONTROLLERS]
RECORD_KEYS = ["name", "scenario", "controller", "gains", "status", "reason", "failure_time_s",
               "samples", "solver", "metrics", "timing"]
SWEEP_KEYS = RECORD_KEYS + ["point", "point_name", "base", "axis_values"]


def both(folder):
    return read_metrics(folder / "metrics.json"), read_metrics(folder / "metrics.csv")


class BothFormats(unittest.TestCase):
    """Reads `outputs()`'s metrics.json and metrics.csv once for the class."""
    outputs = None

    @classmethod
    def setUpClass(cls):
        cls.out = cls.outputs()
        cls.json, cls.csv = both(cls.out)


class BatchMetrics(BothFormats):
    outputs = staticmethod(S.batch)

    def test_file_properties(self):
        self.assertEqual((self.json.format, self.json.kind), ("json", "batch"))
        self.assertEqual((self.csv.format, self.csv.kind), ("csv", "batch"))
        self.assertEqual(self.json.version, S.version())
        self.assertIsNone(self.csv.version)
        for m in (self.json, self.csv):
            self.assertIsInstance(m, list)
            self.assertEqual(len(m), 3)
            self.assertEqual(m.axes, [])
            self.assertIsNone(m.sweep)
            self.assertEqual(m.run_names(), BATCH_NAMES)
            self.assertEqual(m.metric_names, list(m[0]["metrics"]))
            self.assertEqual(m.metric_names[:2], ["w0.start_s", "w0.end_s"])
            self.assertEqual(m.metric_names[-1], "max_k_N")

    def test_typed_records(self):
        for m in (self.json, self.csv):
            for rec in m:
                with self.subTest(format=m.format, run=rec["name"]):
                    self.assertEqual(list(rec), RECORD_KEYS)
                    self.assertEqual((rec["scenario"], rec["gains"], rec["status"]),
                                     ("harsh", "paper-saturated", "ok"))
                    self.assertIsNone(rec["reason"])
                    self.assertIsNone(rec["failure_time_s"])
                    self.assertIsInstance(rec["solver"]["steps"], int)
                    self.assertIsInstance(rec["solver"]["rhs_evaluations"], int)
                    for k, v in rec["metrics"].items():
                        self.assertTrue(v is None or type(v) is float, (k, v))
                    self.assertIsNone(rec["metrics"]["w0.t_red_0.02rad_s"])  # never, in 2 s
                    if m.format == "json":
                        self.assertEqual(rec["samples"], S.full_samples())
                        self.assertGreater(rec["timing"]["wall_time_s"], 0)
                        self.assertIn("error_test_failures", rec["solver"])
                    else:
                        self.assertIsNone(rec["samples"])
                        self.assertIsNone(rec["timing"])
                        self.assertEqual(list(rec["solver"]), ["steps", "rhs_evaluations"])

    def test_json_and_csv_hold_the_same_values(self):
        for a, b in zip(self.json, self.csv):
            for k in ("name", "scenario", "controller", "gains", "status", "reason",
                      "failure_time_s", "metrics"):
                self.assertEqual(a[k], b[k], (a["name"], k))
            self.assertEqual(a["solver"]["steps"], b["solver"]["steps"])
            self.assertEqual(a["solver"]["rhs_evaluations"], b["solver"]["rhs_evaluations"])

    def test_a_folder_is_read_from_its_metrics_json(self):
        m = read_metrics(self.out)
        self.assertEqual((m.format, m.path), ("json", self.out / "metrics.json"))
        only_csv = S.scratch("only-csv")
        shutil.copy(self.out / "metrics.csv", only_csv)
        self.assertEqual(read_metrics(only_csv).format, "csv")

    def test_lookups(self):
        rec = self.json.get("harsh/ngo-hong-smc")
        self.assertIs(rec, self.json.get("harsh", "ngo-hong-smc"))
        self.assertIs(self.json.by_key()[("harsh", "ngo-hong-smc")], rec)
        self.assertEqual(self.json.failed(), [])
        peaks = self.csv.values("w0.peak_swing_rad")
        self.assertEqual(peaks.shape, (3,))
        np.testing.assert_array_equal(peaks, [r["metrics"]["w0.peak_swing_rad"] for r in self.csv])
        self.assertTrue(np.isnan(self.json.values("w0.t_red_0.02rad_s")).all())
        self.assertEqual([i.name for i in self.json.runs()], BATCH_NAMES)

    def test_metric_units(self):
        self.assertEqual(metric_unit("w0.t_red_0.02rad_s"), "s")
        self.assertEqual(metric_unit("w1.t_red_delta_0.05rad_s"), "s")
        self.assertEqual(metric_unit("w0.peak_swing_rad"), "rad")
        self.assertEqual(metric_unit("rms_tracking_error_after_5s_m"), "m")
        self.assertEqual(metric_unit("max_abs_ux_N"), "N")
        self.assertEqual(metric_unit("chattering_uy_N_per_s"), "N/s")
        self.assertEqual(metric_unit("final_k_star_N"), "N")
        for name in self.json.metric_names:
            self.assertIn(metric_unit(name), ("s", "rad", "m", "N", "N/s"), name)

    @unittest.skipUnless(have_pandas(), "pandas is not installed")
    def test_to_pandas(self):
        for m in (self.json, self.csv):
            df = m.to_pandas()
            self.assertEqual(list(df["name"]), BATCH_NAMES)
            for col in ("status", "steps", "rhs_evaluations", "failure_time_s", "samples",
                        *m.metric_names):
                self.assertIn(col, df.columns)
            np.testing.assert_array_equal(df["w0.peak_swing_rad"].to_numpy(),
                                          m.values("w0.peak_swing_rad"))
            self.assertEqual(list(df.columns), list(m.as_dataframe().columns))


class FailedRunMetrics(unittest.TestCase):
    def test_failed_runs_are_records_with_their_reason(self):
        for m in both(S.failed_at_start()):
            with self.subTest(format=m.format):
                self.assertEqual([r["name"] for r in m.failed()], BATCH_NAMES[:2])
                for rec in m.failed():
                    self.assertEqual(rec["status"], "failed")
                    self.assertTrue(rec["reason"].startswith("control force non-finite"))
                    self.assertEqual(rec["failure_time_s"], 0.0)
                smc = m.get("harsh/ngo-hong-smc")
                self.assertEqual((smc["status"], smc["reason"], smc["failure_time_s"]),
                                 ("ok", None, None))


class SweepMetrics(BothFormats):
    outputs = staticmethod(S.sweep)

    def test_a_sweep_is_detected_in_both_formats(self):
        for m in (self.json, self.csv):
            self.assertEqual(m.kind, "sweep", m.format)
            self.assertEqual(m.axes, S.SWEEP_AXES)
            self.assertEqual(m.run_names(), SWEEP_NAMES)
        self.assertEqual(self.json.sweep["points_expected"], S.SWEEP_POINTS)
        self.assertEqual(self.json.sweep["points_finished"], S.SWEEP_POINTS)
        self.assertTrue(self.json.sweep["complete"])
        self.assertIsNone(self.csv.sweep)

    def test_points_and_typed_axis_values(self):
        values = [([2, -2, 0], 0.5), ([2, -2, 0], 1.0), ([6, -6, 0], 0.5), ([6, -6, 0], 1.0)]
        for m in (self.json, self.csv):
            for i, rec in enumerate(m):
                p = i // len(S.CONTROLLERS)
                with self.subTest(format=m.format, run=rec["name"]):
                    self.assertEqual(list(rec), SWEEP_KEYS)
                    self.assertEqual((rec["point"], rec["point_name"], rec["base"]),
                                     (p, f"p{p:04d}", "c4-impact"))
                    self.assertEqual(rec["axis_values"],
                                     dict(zip(S.SWEEP_AXES, values[p])))
                    self.assertIs(type(rec["axis_values"]["mass"]), float)
                    self.assertEqual(rec["gains"], "retuned")
                    # The impact at 1 s opens a second metric window.
                    self.assertEqual(rec["metrics"]["w1.start_s"], 1.0)

    def test_json_and_csv_hold_the_same_values(self):
        for a, b in zip(self.json, self.csv):
            for k in ("name", "status", "metrics", "point", "point_name", "base", "axis_values"):
                self.assertEqual(a[k], b[k], (a["name"], k))

    def test_each_points_traces_hold_its_runs(self):
        for p in range(S.SWEEP_POINTS):
            with open_traces(self.out / "traces" / f"p{p:04d}") as tr:
                self.assertEqual(tr.run_names(),
                                 sorted(n for n in SWEEP_NAMES if f".p{p:04d}/" in n))
                for name in tr:
                    run = tr.run(name)
                    self.assertEqual(run.samples, S.full_samples())
                    self.assertEqual(run.trace_samples, S.trace_rows(run.samples, 10))
                    self.assertEqual(run.metrics, self.json.get(name)["metrics"])
                    self.assertEqual(run.scenario_config["plant"]["payload_mass_kg"],
                                     self.json.get(name)["axis_values"]["mass"])

    @unittest.skipUnless(have_pandas(), "pandas is not installed")
    def test_to_pandas(self):
        for m in (self.json, self.csv):
            df = m.to_pandas()
            self.assertEqual(len(df), len(SWEEP_NAMES))
            for col in ("point", "point_name", "base", *S.SWEEP_AXES):
                self.assertIn(col, df.columns)
            self.assertEqual(sorted(set(df["mass"])), [0.5, 1.0])
            self.assertEqual(df.groupby("controller").size().to_dict(),
                             {c: S.SWEEP_POINTS for c in S.CONTROLLERS})


class ListRuns(unittest.TestCase):
    def test_a_run_folder(self):
        out = S.failed_at_start()
        runs = list_runs(out)
        self.assertEqual([r.name for r in runs], BATCH_NAMES)
        self.assertEqual([r.status for r in runs], ["failed", "failed", "ok"])
        for r in runs:
            self.assertEqual(r.sources, (str(out / "metrics.json"), str(out / "traces.h5")))
            self.assertEqual(r.trace_samples, 1 if r.failed else S.trace_rows(S.full_samples(), 10))
            self.assertEqual(r.samples, 1 if r.failed else S.full_samples())
            self.assertEqual(r.failure_time_s, 0.0 if r.failed else None)
            self.assertEqual(r.reason is None, r.ok)
        if have_pandas():
            df = runs.to_pandas()
            self.assertEqual(list(df["status"]), ["failed", "failed", "ok"])

    def test_a_sweep_folder(self):
        out = S.sweep()
        runs = list_runs(out)
        self.assertEqual([r.name for r in runs], SWEEP_NAMES)
        for r in runs:
            p = r.scenario.rsplit(".", 1)[1]
            self.assertEqual(r.sources, (str(out / "metrics.json"),
                                         str(out / "traces" / p / "traces.h5")))
            self.assertEqual(r.trace_samples, S.trace_rows(S.full_samples(), 10))

    def test_whatever_the_folder_holds(self):
        src = S.batch()
        d = S.scratch("partial")
        shutil.copy(src / "metrics.csv", d)
        runs = list_runs(d)
        self.assertEqual([r.name for r in runs], BATCH_NAMES)
        self.assertEqual({(r.trace_samples, r.samples) for r in runs}, {(None, None)})
        (d / "metrics.csv").unlink()
        shutil.copy(src / "traces.h5", d)
        runs = list_runs(d)
        self.assertEqual([r.name for r in runs], sorted(BATCH_NAMES))
        self.assertEqual({r.samples for r in runs}, {S.full_samples()})
        self.assertEqual([r.name for r in list_runs(d / "traces.h5")], sorted(BATCH_NAMES))

    def test_empty_and_missing_folders(self):
        d = S.scratch("empty")
        with self.assertRaises(MissingFileError) as cm:
            list_runs(d)
        self.assertEqual(str(cm.exception), f"{d}: holds no cranebench output (looked for "
                         "metrics.json, metrics.csv, traces.h5, traces/p*/traces.h5)")
        with self.assertRaisesRegex(MissingFileError, "nowhere: no such file or folder"):
            list_runs(d / "nowhere")

    def test_files_that_disagree(self):
        src = S.batch()
        d = S.scratch("disagree")
        shutil.copy(src / "traces.h5", d)
        doc = json.loads((src / "metrics.json").read_text())
        doc["runs"][1]["status"] = "failed"
        (d / "metrics.json").write_text(json.dumps(doc))
        with self.assertRaisesRegex(FormatError, r"run 'harsh/zhu-khayati-asmc' is failed in "
                                    r".*metrics\.json but ok in .*traces\.h5"):
            list_runs(d)


class MetricsErrors(unittest.TestCase):
    def setUp(self):
        self.dir = S.scratch(self.id().rsplit(".", 1)[-1])

    def write(self, name, content):
        path = self.dir / name
        path.write_text(content)
        return path

    def assertFormatError(self, path, message):
        with self.assertRaises(FormatError) as cm:
            read_metrics(path)
        self.assertIsInstance(cm.exception, ValueError)
        self.assertEqual(str(cm.exception), f"{path}: {message}")

    def test_missing(self):
        with self.assertRaises(MissingFileError) as cm:
            read_metrics(self.dir / "metrics.json")
        self.assertIsInstance(cm.exception, FileNotFoundError)
        self.assertEqual(str(cm.exception), f"{self.dir / 'metrics.json'}: no such file (a "
                         "cranebench metrics.json or metrics.csv)")
        with self.assertRaisesRegex(MissingFileError, "no metrics.json or metrics.csv in this "
                                    "folder"):
            read_metrics(self.dir)

    def test_json_that_is_not_cranebench_metrics(self):
        self.assertFormatError(self.write("a.json", '{"a": 1}'),
                               "no 'runs' list: not a cranebench metrics.json")
        self.assertFormatError(self.write("b.json", '{"runs": [}'),
                               "not valid JSON (Expecting value: line 1 column 11 (char 10))")
        doc = json.loads((S.batch() / "metrics.json").read_text())
        del doc["runs"][1]["status"]
        self.assertFormatError(self.write("c.json", json.dumps(doc)),
                               "runs[1]: no 'status' member: not a cranebench metrics.json")
        doc = json.loads((S.batch() / "metrics.json").read_text())
        doc["runs"][0]["metrics"]["max_k_N"] = "big"
        self.assertFormatError(self.write("d.json", json.dumps(doc)),
                               "runs[0].metrics.max_k_N: not a number or null: 'big'")
        doc["runs"][0]["samples"] = 1.5
        self.assertFormatError(self.write("e.json", json.dumps(doc)),
                               "runs[0].samples: expected int, got 1.5")

    def test_csv_that_is_not_cranebench_metrics(self):
        self.assertFormatError(self.write("a.csv", "x,y\n1,2\n"),
                               "the header does not begin with 'scenario,controller,gains,status,"
                               "reason,failure_time_s,steps,rhs_evaluations': not a cranebench "
                               "metrics.csv")
        lines = (S.batch() / "metrics.csv").read_text().splitlines()
        self.assertFormatError(self.write("b.csv", "\n".join(
                                   lines[:2] + [",".join(lines[2].split(",")[:7])])),
                               f"line 3: 7 fields, the header has {lines[0].count(',') + 1}")
        bad = lines[1].split(",")
        bad[6] = "many"
        self.assertFormatError(self.write("c.csv", "\n".join([lines[0], ",".join(bad)])),
                               "line 2, column 'steps': not an integer: 'many'")
        self.assertFormatError(self.write("d.bin", "\x00\x01"),
                               "the header does not begin with 'scenario,controller,gains,status,"
                               "reason,failure_time_s,steps,rhs_evaluations': not a cranebench "
                               "metrics.csv")

    def test_what_check_refuses_is_refused(self):
        """One rule for the reader and `cranebench check`'s reader of metrics files."""
        text = (S.batch() / "metrics.json").read_text()
        doc = json.loads(text)
        nan = text.replace('"max_k_N": null', '"max_k_N": NaN', 1)
        self.assertNotEqual(nan, text)
        twice = dict(doc, runs=doc["runs"] + doc["runs"][:1])
        keys = text.replace('"runs": [', '"runs": [], "runs": [', 1)
        huge = text.replace('"samples": 2001', '"samples": 1e400', 1)
        self.assertNotEqual(huge, text)
        cases = [("nan.json", nan, "not valid JSON (NaN is not JSON)"),
                 ("twice.json", json.dumps(twice),
                  "runs[3]: run 'harsh/proposed-asmc/paper-saturated' appears twice (also at "
                  "runs[0]): one of them would hide the other"),
                 ("keys.json", keys, "not valid JSON (duplicate key 'runs')"),
                 ("huge.json", huge, "not valid JSON (number 1e400 is out of the range of a "
                  "double)")]
        for name, content, message in cases:
            with self.subTest(name):
                path = self.write(name, content)
                self.assertFormatError(path, message)
                S.cranebench("check", path, "--baseline", path, expect=2)
        lines = (S.batch() / "metrics.csv").read_text().splitlines()
        self.assertFormatError(self.write("twice.csv", "\n".join(lines + lines[1:2])),
                               "line 5: run 'harsh/proposed-asmc/paper-saturated' appears twice "
                               "(also at line 2): one of them would hide the other")
        bad = lines[1].split(",")
        bad[8] = "nan"  # the first metric column
        self.assertFormatError(self.write("nan.csv", "\n".join([lines[0], ",".join(bad)])),
                               f"line 2, column '{lines[0].split(',')[8]}': not a finite number: "
                               "'nan'")

    def test_unknown_run(self):
        m = read_metrics(S.batch() / "metrics.csv")
        with self.assertRaises(UnknownRunError) as cm:
            m.get("harsh/passive")
        self.assertIsInstance(cm.exception, KeyError)
        self.assertEqual(str(cm.exception), f"{m.path}: no run 'harsh/passive'; runs: "
                         + ", ".join(BATCH_NAMES))
        with self.assertRaisesRegex(FormatError, "no metric or field 'peak'; metrics: w0.start_s"):
            m.values("peak")


class WithoutPandas(unittest.TestCase):
    def test_everything_but_dataframes_works_without_pandas(self):
        code = f"""
import cranebench_results as c
assert not c.have_pandas()
m = c.read_metrics({str(S.batch() / 'metrics.csv')!r})
assert len(m) == 3 and m[0]["metrics"]["w0.start_s"] == 0.0
with c.open_traces({str(S.batch())!r}) as tr:
    assert tr.run("harsh/proposed-asmc")["delta"].shape == (201,)
    for call in (m.to_pandas, tr.run("harsh/proposed-asmc").to_pandas, tr.runs().to_pandas):
        try:
            call()
        except ImportError as e:
            assert "python3-pandas" in str(e), e
        else:
            raise AssertionError("to_pandas without pandas")
print("done")
"""
        r = S.without_pandas(code)
        self.assertEqual((r.returncode, r.stdout.strip()), (0, "done"), r.stderr)


if __name__ == "__main__":
    unittest.main()
