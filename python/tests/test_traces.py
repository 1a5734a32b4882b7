"""open_traces on real traces.h5 files of the cranebench binary."""
import math
import re
import shutil
import unittest

import numpy as np

import _support as S
from cranebench_results import (DATASET_ORDER, FormatError, MissingFileError, ResultsError,
                                UnknownNameError, UnknownRunError, have_pandas, open_traces,
                                read_metrics)

HARSH_RUNS = sorted(f"harsh/{c}" for c in S.CONTROLLERS)


class TracesOfABatch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = S.batch()
        cls.tr = open_traces(cls.out / "traces.h5")

    @classmethod
    def tearDownClass(cls):
        cls.tr.close()

    def test_lists_the_runs_with_their_status(self):
        self.assertEqual(self.tr.run_names(), HARSH_RUNS)
        self.assertEqual(list(self.tr), HARSH_RUNS)
        self.assertEqual(len(self.tr), 3)
        self.assertEqual(self.tr.scenarios(), ["harsh"])
        self.assertIn("harsh/proposed-asmc", self.tr)
        self.assertIn("/runs/harsh/proposed-asmc", self.tr)
        self.assertNotIn("harsh/passive", self.tr)
        self.assertEqual(self.tr.version, S.version())
        infos = self.tr.runs()
        self.assertEqual([i.name for i in infos], HARSH_RUNS)
        for i in infos:
            self.assertEqual((i.status, i.ok, i.failed, i.reason, i.failure_time_s),
                             ("ok", True, False, None, None), i.name)
            self.assertEqual(i.gains, "paper-saturated")
            self.assertEqual(i.sources, (str(self.out / "traces.h5"),))
        self.assertEqual([i.name for i in self.tr.runs("harsh")], HARSH_RUNS)

    def test_a_folder_stands_for_its_traces_file(self):
        with open_traces(self.out) as tr:
            self.assertEqual(tr.run_names(), HARSH_RUNS)

    def test_run_by_name_or_by_scenario_and_controller(self):
        self.assertIs(self.tr.run("harsh/ngo-hong-smc"), self.tr.run("harsh", "ngo-hong-smc"))
        self.assertIs(self.tr["harsh/ngo-hong-smc"], self.tr.run("/runs/harsh/ngo-hong-smc"))
        self.assertEqual([r.name for r in self.tr.select("harsh")], HARSH_RUNS)
        self.assertEqual([r.name for r in self.tr.select(controller="passive")], [])
        self.assertEqual([r.name for r in self.tr.select("harsh", "ngo-hong-smc")],
                         ["harsh/ngo-hong-smc"])

    def test_samples_match_duration_sample_period_and_trace_every(self):
        n = S.full_samples()  # 2 s at 1 kHz: 2001 samples
        rows = S.trace_rows(n, 10)  # the default --trace-every 10: 201 rows
        for name in HARSH_RUNS:
            run = self.tr.run(name)
            with self.subTest(run=name):
                self.assertEqual(run.samples, n)
                self.assertEqual(run.sample_period_s, S.SAMPLE_PERIOD_S)
                self.assertEqual(run.duration_s, S.DURATION_S)
                self.assertEqual(run.trace_every, 10)
                self.assertEqual(run.trace_samples, rows)
                self.assertEqual(run.datasets(), list(DATASET_ORDER))
                for d in run.datasets():
                    arr = run[d]
                    self.assertEqual(arr.dtype, np.float64)
                    self.assertEqual(arr.shape[0], rows, d)
                    self.assertEqual(arr.ndim, 1 if d == "t" else 2, d)
                    if arr.ndim == 2:
                        self.assertEqual(arr.shape[1], len(run.columns[d]), d)
                np.testing.assert_allclose(run.t, np.arange(rows) * 10 * S.SAMPLE_PERIOD_S,
                                           rtol=0, atol=1e-12)
                self.assertEqual(run.t[-1], S.DURATION_S)

    def test_shapes_of_the_documented_layout(self):
        run = self.tr.run("harsh/proposed-asmc")
        rows = run.trace_samples
        expected = {"t": (rows,), "q": (rows, 4), "qd": (rows, 4), "u_cmd": (rows, 2),
                    "u": (rows, 2), "u_eq": (rows, 2), "u_sw": (rows, 2), "sigma": (rows, 2),
                    "K": (rows, 1), "K_star": (rows, 1), "epsilon": (rows, 1),
                    "psi": (rows, 2), "psi_hat": (rows, 2), "target": (rows, 6),
                    "target_inertial": (rows, 2), "ship": (rows, 9),
                    "payload_position": (rows, 3), "disturbance": (rows, 7)}
        self.assertEqual({d: run[d].shape for d in run.datasets()}, expected)

    def test_units_are_read_per_dataset_and_per_column(self):
        run = self.tr.run("harsh/proposed-asmc")
        u = run.units
        self.assertEqual(u["delta"], "rad")
        self.assertEqual(u["theta"], "rad")
        self.assertEqual(u["x"], "m")
        self.assertEqual(u["q"], "m, m, rad, rad")
        self.assertEqual(u["q.delta"], "rad")
        self.assertEqual(u["t"], "s")
        self.assertEqual(u["delta_rate"], "rad/s")
        self.assertEqual(u["u_sw.ux"], "N")
        self.assertEqual(u["sigma1"], "m/s")
        self.assertEqual(u["psi_hat2"], "m/s^2")
        self.assertEqual(u["K_star"], "N")
        self.assertEqual(u["heave_acc"], "m/s^2")
        self.assertEqual(u["roll"], "rad")
        self.assertEqual(u["Qdelta"], "N*m")
        self.assertEqual(u["Fx"], "N")
        self.assertEqual(run.unit("target", "x_d_acc"), "m/s^2")
        self.assertEqual(run.unit("epsilon"), "m/s")
        self.assertIn("q.theta", list(u))
        self.assertEqual(len(u), len(list(u)))
        self.assertEqual(run.columns["q"], ["x", "y", "delta", "theta"])
        self.assertEqual(run.columns["u_sw"], ["ux", "uy"])

    def test_columns_by_name(self):
        run = self.tr.run("harsh/zhu-khayati-asmc")
        q = run["q"]
        np.testing.assert_array_equal(run["delta"], q[:, 2])
        np.testing.assert_array_equal(run["q.theta"], q[:, 3])
        np.testing.assert_array_equal(run.column("q", "x"), q[:, 0])
        np.testing.assert_array_equal(run.column("delta"), q[:, 2])
        np.testing.assert_array_equal(run["u_sw.uy"], run["u_sw"][:, 1])
        self.assertEqual(run["K"].shape, (run.trace_samples, 1))
        self.assertEqual(run.column("K").shape, (run.trace_samples,))
        np.testing.assert_array_equal(run.column("K_star"), run["K_star"][:, 0])
        self.assertTrue(run.has("delta") and "psi_hat1" in run and "u_eq.ux" in run)
        self.assertFalse(run.has("nope") or "ux" in run)
        self.assertIsNone(run.get("nope"))
        self.assertEqual(set(run.arrays()), set(DATASET_ORDER))
        with self.assertRaises(ValueError):
            run["q"][0, 0] = 1.0  # cached arrays are read-only

    def test_attributes(self):
        run = self.tr.run("harsh/proposed-asmc")
        self.assertEqual((run.name, run.scenario, run.controller), ("harsh/proposed-asmc",
                                                                    "harsh", "proposed-asmc"))
        self.assertEqual((run.status, run.ok, run.failed, run.reason, run.failure_time_s),
                         ("ok", True, False, None, None))
        self.assertEqual(run.gains_name, "paper-saturated")
        self.assertEqual(run.gains["force_limit_N"], 50)
        self.assertEqual(run.scenario_config["simulation"]["duration_s"], S.DURATION_S)
        self.assertEqual(run.scenario_config["controllers"], S.CONTROLLERS)
        self.assertTrue(run.scenario_file.endswith("harsh.json"), run.scenario_file)
        self.assertEqual(run.seeds, {})  # harsh has no random element
        self.assertIsInstance(run.solver_stats["steps"], int)
        self.assertGreater(run.solver_stats["rhs_evaluations"], 0)
        self.assertGreater(run.wall_time_s, 0)
        self.assertEqual(run.version, S.version())
        self.assertIsInstance(run.metrics["w0.peak_swing_rad"], float)
        self.assertIsNone(run.metrics["rms_tracking_error_after_5s_m"])  # a 2 s run: never
        self.assertEqual(run.attrs["status"], "ok")
        self.assertTrue(math.isnan(run.attrs["failure_time_s"]))
        self.assertEqual(run.attrs["samples"], run.samples)

    def test_trace_agrees_with_the_metrics_files(self):
        for name in ("metrics.json", "metrics.csv"):
            m = read_metrics(self.out / name)
            with self.subTest(file=name):
                self.assertEqual(sorted(m.run_names()), self.tr.run_names())
                for rec in m:
                    run = self.tr.run(rec["name"])
                    self.assertEqual(rec["status"], run.status)
                    self.assertEqual(rec["gains"], run.gains_name)
                    self.assertEqual(rec["metrics"], run.metrics)
                    self.assertEqual(rec["solver"]["steps"], run.solver_stats["steps"])
                    if rec["samples"] is not None:
                        self.assertEqual(rec["samples"], run.samples)

    def test_trace_agrees_with_its_full_rate_metrics(self):
        # Every traced sample is one the metrics saw: the decimated peak swing is at most the
        # full-rate one, and at 100 Hz it comes close.
        for name in HARSH_RUNS:
            run = self.tr.run(name)
            swing = np.hypot(run["delta"], run["theta"])
            peak = run.metrics["w0.peak_swing_rad"]
            self.assertLessEqual(swing.max(), peak + 1e-15, name)
            self.assertGreater(swing.max(), 0.99 * peak, name)
            self.assertEqual(run.metrics["w0.start_s"], 0.0)
            self.assertEqual(run.metrics["w0.end_s"], run.t[-1])
            self.assertLessEqual(np.abs(run["u.ux"]).max(), run.metrics["max_abs_ux_N"] + 1e-12)

    @unittest.skipUnless(have_pandas(), "pandas is not installed")
    def test_to_pandas(self):
        run = self.tr.run("harsh/ngo-hong-smc")
        df = run.to_pandas()
        self.assertEqual(df.index.name, "t")
        self.assertEqual(len(df), run.trace_samples)
        np.testing.assert_array_equal(df.index.to_numpy(), run.t)
        np.testing.assert_array_equal(df["q.delta"].to_numpy(), run["delta"])
        self.assertEqual(df.attrs["units"]["q.delta"], "rad")
        self.assertEqual(df.shape[1], sum(len(c) for d, c in run.columns.items() if d != "t"))
        self.assertEqual(len(self.tr.runs().to_pandas()), 3)


class DecimationAndSeeds(unittest.TestCase):
    def test_trace_every_7_on_a_noisy_rig(self):
        with open_traces(S.decimated() / "traces.h5") as tr:
            self.assertEqual(tr.run_names(), ["rig-harsh/ngo-hong-smc"])
            run = tr.run("rig-harsh/ngo-hong-smc")
            n = S.full_samples(1.0)
            self.assertEqual(run.samples, n)
            self.assertEqual(run.trace_every, 7)
            self.assertEqual(run.trace_samples, S.trace_rows(n, 7))  # 143
            self.assertEqual(run["q"].shape, (S.trace_rows(n, 7), 4))
            np.testing.assert_allclose(np.diff(run.t), 7 * S.SAMPLE_PERIOD_S, rtol=1e-9)
            self.assertEqual(run.seeds, {"/sensors/seed": 1})


class FailedRuns(unittest.TestCase):
    def test_runs_failing_at_the_first_sample(self):
        out = S.failed_at_start()
        with open_traces(out / "traces.h5") as tr:
            status = {i.name: i.status for i in tr.runs()}
            self.assertEqual(status, {"harsh/proposed-asmc": "failed",
                                      "harsh/zhu-khayati-asmc": "failed",
                                      "harsh/ngo-hong-smc": "ok"})
            for name in ("harsh/proposed-asmc", "harsh/zhu-khayati-asmc"):
                run = tr.run(name)
                self.assertTrue(run.failed and not run.ok)
                self.assertTrue(run.reason.startswith(
                    "control force non-finite or above 1e+09 N (u_cmd = ["), run.reason)
                self.assertEqual(run.failure_time_s, 0.0)
                self.assertEqual(run.samples, 1)
                self.assertEqual(run.trace_samples, 1)
                np.testing.assert_array_equal(run.t, [0.0])
                self.assertIsNone(run.trace_every)
                self.assertGreater(np.abs(run["u_cmd"]).max(), 1e9)
            smc = tr.run("harsh/ngo-hong-smc")
            self.assertEqual((smc.status, smc.reason, smc.failure_time_s), ("ok", None, None))
            self.assertEqual(smc.trace_samples, S.trace_rows(S.full_samples(), 10))
            m = read_metrics(out / "metrics.json")
            self.assertEqual([r["name"] for r in m.failed()],
                             ["harsh/proposed-asmc", "harsh/zhu-khayati-asmc"])
            for rec in m:
                run = tr.run(rec["name"])
                self.assertEqual((rec["status"], rec["reason"], rec["failure_time_s"]),
                                 (run.status, run.reason, run.failure_time_s))

    def test_a_diverging_run_keeps_its_samples_up_to_the_failure(self):
        with open_traces(S.diverging()) as tr:
            self.assertEqual(tr.run_names(), ["c1-waves/ngo-hong-smc", "c1-waves/passive"])
            ok = tr.run("c1-waves/passive")
            self.assertEqual((ok.status, ok.samples), ("ok", S.full_samples(1.0)))
            run = tr.run("c1-waves/ngo-hong-smc")
            self.assertEqual(run.status, "failed")
            self.assertTrue(run.reason.startswith("swing angle beyond 1.45 rad (divergence)"),
                            run.reason)
            self.assertGreater(run.failure_time_s, 0.0)
            self.assertLess(run.failure_time_s, 1.0)
            self.assertLess(run.samples, S.full_samples(1.0))
            self.assertEqual(run.trace_samples, S.trace_rows(run.samples, 10))
            self.assertLessEqual(run.t[-1], run.failure_time_s)
            self.assertEqual(run.trace_every, 10)
            info = {i.name: i for i in tr.runs()}["c1-waves/ngo-hong-smc"]
            self.assertEqual((info.reason, info.failure_time_s, info.samples),
                             (run.reason, run.failure_time_s, run.samples))


class TracesErrors(unittest.TestCase):
    def test_missing_file(self):
        path = S.scratch("missing") / "traces.h5"
        with self.assertRaises(MissingFileError) as cm:
            open_traces(path)
        self.assertIsInstance(cm.exception, FileNotFoundError)
        self.assertEqual(str(cm.exception), f"{path}: no such file (a cranebench traces.h5)")
        self.assertEqual(cm.exception.path, str(path))

    def test_folder_without_traces(self):
        d = S.scratch("no-traces")
        with self.assertRaisesRegex(MissingFileError, "no traces.h5 in this folder"):
            open_traces(d)

    def test_not_an_hdf5_file(self):
        path = S.scratch("text") / "traces.h5"
        path.write_text("scenario,controller\n")
        with self.assertRaises(FormatError) as cm:
            open_traces(path)
        self.assertIsInstance(cm.exception, ValueError)
        self.assertEqual(str(cm.exception),
                         f"{path}: not an HDF5 file, so not a cranebench traces.h5")

    def test_hdf5_file_that_is_not_a_cranebench_output(self):
        import h5py
        d = S.scratch("foreign")
        with h5py.File(d / "a.h5", "w") as f:
            f["data"] = np.zeros(3)
        with self.assertRaisesRegex(FormatError, r"a\.h5: no /runs group: not a cranebench"):
            open_traces(d / "a.h5")
        with h5py.File(d / "b.h5", "w") as f:
            f.create_group("runs/harsh/x")
        with self.assertRaisesRegex(FormatError, r"b\.h5: /runs/harsh/x is not a run group "
                                    r"\(no 'status' attribute\)"):
            open_traces(d / "b.h5")

    def test_a_damaged_chunk_is_a_format_error_naming_file_and_dataset(self):
        import h5py
        d = S.scratch("damaged")
        path = d / "traces.h5"
        shutil.copyfile(S.batch() / "traces.h5", path)
        with h5py.File(path, "r") as f:
            chunk = f["runs/harsh/proposed-asmc/q"].id.get_chunk_info(0)
        with open(path, "r+b") as f:  # garbage in the middle of the deflated chunk
            f.seek(chunk.byte_offset + chunk.size // 2)
            f.write(bytes(range(256)) * max(1, chunk.size // 512))
        with open_traces(path) as tr:
            run = tr.run("harsh/proposed-asmc")
            with self.assertRaises(FormatError) as cm:
                run["q"]
            self.assertIsInstance(cm.exception, ValueError)
            self.assertRegex(str(cm.exception), "^" + re.escape(
                f"{path}: /runs/harsh/proposed-asmc/q: cannot read the data, the file is "
                "damaged ("))

    def test_unknown_run_lists_the_known_ones(self):
        with open_traces(S.batch()) as tr:
            with self.assertRaises(UnknownRunError) as cm:
                tr.run("harsh/pasive")
            e = cm.exception
            self.assertIsInstance(e, KeyError)
            self.assertEqual(str(e), f"{tr.path}: no run 'harsh/pasive'; runs: "
                             + ", ".join(HARSH_RUNS))
            self.assertEqual(e.known, HARSH_RUNS)
            self.assertIsNone(tr.get("harsh/pasive"))
            with self.assertRaisesRegex(UnknownNameError, "no scenario 'c1-waves'; scenarios: "
                                        "harsh"):
                tr.runs("c1-waves")

    def test_unknown_and_ambiguous_array_names(self):
        with open_traces(S.batch()) as tr:
            run = tr.run("harsh/proposed-asmc")
            with self.assertRaisesRegex(UnknownNameError, r"/runs/harsh/proposed-asmc: no "
                                        r"dataset or column 'dleta'; datasets: t, q, qd, "):
                run["dleta"]
            with self.assertRaisesRegex(KeyError, r"column 'ux' is in 4 datasets, name one of: "
                                        r"u_cmd\.ux, u\.ux, u_eq\.ux, u_sw\.ux"):
                run.units["ux"]
            with self.assertRaisesRegex(UnknownNameError, r"q has 4 columns \(x, y, delta, "
                                        r"theta\): name one"):
                run.column("q")

    def test_arrays_after_close(self):
        tr = open_traces(S.batch())
        run = tr.run("harsh/proposed-asmc")
        tr.close()
        self.assertTrue(tr.closed)
        self.assertEqual(run.status, "ok")  # attributes stay
        with self.assertRaisesRegex(ResultsError, "the traces file was closed"):
            run["q"]


if __name__ == "__main__":
    unittest.main()


class LawLibraryRuns(unittest.TestCase):
    """A run of a law loaded from a library: its group has every dataset of a built-in law's run
    and, under law_signals/, the signals the law declares, read like any dataset."""

    def test_its_signals_are_datasets_with_their_units(self):
        with open_traces(S.plugin_run() / "traces.h5") as tr:
            self.assertEqual(tr.run_names(), ["c3-initial-swing/ngo-hong-smc",
                                              "c3-initial-swing/pd-swing"])
            run = tr.run("c3-initial-swing", "pd-swing")
            builtin = tr.run("c3-initial-swing", "ngo-hong-smc")
            signals = [d for d in run.columns if d.startswith("law_signals/")]
            self.assertTrue(signals)
            self.assertEqual([d for d in run.columns if d not in signals], list(builtin.columns))
            for d in signals:
                data = run[d]
                self.assertEqual(data.shape[0], run.trace_samples, d)
                self.assertTrue(np.all(np.isfinite(data)), d)
                self.assertTrue(run.unit(d), d)
            self.assertEqual(len([d for d in builtin.columns if d.startswith("law_signals/")]), 0)
