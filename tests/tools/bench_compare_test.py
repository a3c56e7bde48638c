#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of experiments/bench/compare.py on hand-made Google Benchmark JSON files."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "experiments",
                      "bench", "compare.py")


def run(name, value, unit="ms", run_type="iteration", aggregate=None):
    b = {"name": name if aggregate is None else f"{name}_{aggregate}", "run_name": name,
         "run_type": run_type, "real_time": value, "cpu_time": value * 2, "time_unit": unit,
         "iterations": 1}
    if aggregate:
        b["aggregate_name"] = aggregate
    return b


class CompareTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, benchmarks):
        path = os.path.join(self.dir.name, name)
        with open(path, "w", encoding="utf-8") as f:
            json.dump({"context": {}, "benchmarks": benchmarks}, f)
        return path

    def compare(self, a, b, *extra):
        p = subprocess.run([sys.executable, SCRIPT, a, b, *extra], capture_output=True,
                           text=True, check=False)
        return p.returncode, p.stdout, p.stderr

    def test_flags_slowdown_over_threshold_only(self):
        a = self.write("a.json", [run("BM_A", 100), run("BM_B", 100)])
        b = self.write("b.json", [run("BM_A", 111), run("BM_B", 109)])
        code, out, _ = self.compare(a, b)
        self.assertEqual(code, 1)
        rows = {l.split("|")[1].strip(): l for l in out.splitlines() if l.startswith("| BM_")}
        self.assertIn("REGRESSION", rows["BM_A"])
        self.assertNotIn("REGRESSION", rows["BM_B"])
        self.assertIn("1 regression(s)", out)

    def test_no_regression_exits_zero_and_reports_improvement(self):
        a = self.write("a.json", [run("BM_A", 100)])
        b = self.write("b.json", [run("BM_A", 50)])
        code, out, _ = self.compare(a, b)
        self.assertEqual(code, 0)
        self.assertIn("faster", out)

    def test_units_are_converted(self):
        a = self.write("a.json", [run("BM_A", 1.0, "ms")])
        b = self.write("b.json", [run("BM_A", 1050.0, "us")])
        code, out, _ = self.compare(a, b)
        self.assertEqual(code, 0)
        self.assertIn("| 1.05 |", out)

    def test_median_aggregate_wins_over_mean_and_plain_runs_use_median(self):
        # Baseline: three plain repetitions 100, 100, 400 -> median 100 (mean would be 200).
        a = self.write("a.json", [run("BM_A", 100), run("BM_A", 100), run("BM_A", 400)])
        b = self.write("b.json", [run("BM_A", 150), run("BM_A", 300, run_type="aggregate",
                                                          aggregate="mean"),
                                  run("BM_A", 105, run_type="aggregate", aggregate="median")])
        code, out, _ = self.compare(a, b)
        self.assertEqual(code, 0, out)
        self.assertIn("| 1.05 |", out)

    def test_metric_and_threshold_options(self):
        a = self.write("a.json", [run("BM_A", 100)])
        b = self.write("b.json", [run("BM_A", 104)])
        self.assertEqual(self.compare(a, b, "--threshold", "0.03")[0], 1)
        self.assertEqual(self.compare(a, b, "--metric", "cpu_time")[0], 0)

    def test_benchmarks_in_one_run_only_are_listed_not_flagged(self):
        a = self.write("a.json", [run("BM_A", 100), run("BM_Old", 1)])
        b = self.write("b.json", [run("BM_A", 100), run("BM_New", 1000)])
        code, out, _ = self.compare(a, b)
        self.assertEqual(code, 0)
        self.assertIn("only in baseline", out)
        self.assertIn("only in candidate", out)

    def test_bad_input_is_one_line_error_exit_2(self):
        good = self.write("a.json", [run("BM_A", 100)])
        bad = os.path.join(self.dir.name, "bad.json")
        with open(bad, "w", encoding="utf-8") as f:
            f.write('{"benchmarks": [')
        code, _, err = self.compare(good, bad)
        self.assertEqual(code, 2)
        self.assertIn("bad.json", err)
        self.assertEqual(len(err.strip().splitlines()), 1)
        code, _, err = self.compare(good, os.path.join(self.dir.name, "missing.json"))
        self.assertEqual(code, 2)
        self.assertIn("missing.json", err)
        other = self.write("other.json", [])
        with open(other, "w", encoding="utf-8") as f:
            json.dump({"foo": 1}, f)
        self.assertEqual(self.compare(good, other)[0], 2)


if __name__ == "__main__":
    unittest.main()
