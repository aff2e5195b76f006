#!/usr/bin/python3
"""surf_state_coverage counts a run's visited states (replay.ckpt, row i = step i) and its labelled pairs' judged
steps (labelled_pairs.ckpt, in the window of the round that asked them) in a 2-D histogram of two observation
coordinates; scripts/lib/state_coverage.py keeps the counts in the run folder and derives walker's standing /
walking shares. On smoke runs: every window's total is its step count and its bins add up to it; the labelled
steps are pairs x 2 x the judged window, all in the rounds' window; a coordinate against itself lands on the
diagonal only; labelled states fall only where visited states are; the two files agree; bad input is refused by
name."""
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
RUN = os.path.join(ROOT, "scripts", "run")
TOOL = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_state_coverage")
sys.path.insert(0, os.path.join(ROOT, "scripts", "lib"))
import state_coverage  # noqa: E402


def sh(*cmd):
    p = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    return p.returncode, p.stdout


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


class StateCoverage(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="state_coverage_")
        cls.surf = os.path.join(cls.dir, "surf")
        cls.sac = os.path.join(cls.dir, "sac")
        for folder, method in ((cls.surf, "surf"), (cls.sac, "sac")):
            code, out = sh(RUN, "--method", method, "--preset", "smoke", "--out", folder, "--progress-every", "0")
            assert code == 0, out[-3000:]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def tool(self, *args, run=None):
        out = os.path.join(self.dir, "out.csv")
        code, text = sh(TOOL, "--run", run or self.surf, "--out", out, *args)
        return code, text, out

    def test_windows_count_every_step_and_every_labelled_step(self):
        code, text, out = self.tool("--x", "height", "--y", "velocity:1")
        self.assertEqual(code, 0, text)
        self.assertIn("3000 replay states (3000 inside the windows), 20 labelled pairs in 2 rounds", text)
        table = rows(out)
        totals = {(r["source"], r["window_start"], r["window_end"]): int(r["count"]) for r in table
                  if r["x_lo"] == "all"}
        # Rounds at steps 1000 and 2000 (smoke preset): before, the rounds' window [1000, 2001), after.
        self.assertEqual(totals, {("replay", "0", "1000"): 1000, ("replay", "1000", "2001"): 1001,
                                  ("replay", "2001", "3000"): 999, ("labelled", "0", "1000"): 0,
                                  ("labelled", "1000", "2001"): 20 * 2 * 50, ("labelled", "2001", "3000"): 0})
        for key, total in totals.items():
            self.assertEqual(sum(int(r["count"]) for r in table if r["x_lo"] != "all" and
                                 (r["source"], r["window_start"], r["window_end"]) == key), total, key)

    def test_a_coordinate_against_itself_is_on_the_diagonal(self):
        code, text, out = self.tool("--x", "velocity:1", "--y", "velocity:1", "--x-range", "-3:3", "--y-range",
                                    "-3:3", "--x-bins", "24", "--y-bins", "24", "--windows", "0,3000")
        self.assertEqual(code, 0, text)
        cells = [r for r in rows(out) if r["x_lo"] != "all"]
        self.assertGreater(len(cells), 3, "the smoke run's speeds fill several bins")
        for r in cells:
            self.assertEqual((r["x_lo"], r["x_hi"]), (r["y_lo"], r["y_hi"]), r)

    def test_labelled_states_lie_where_the_policy_went(self):
        # The labels of the rounds at 1000 and 2000 are cut from episodes before them: [0, 2001).
        code, text, out = self.tool("--x", "height", "--y", "orientations:0", "--y-range", "-1:1",
                                    "--windows", "0,2001")
        self.assertEqual(code, 0, text)
        visited = {(r["x_lo"], r["y_lo"]) for r in rows(out) if r["source"] == "replay" and r["x_lo"] != "all"}
        labelled = {(r["x_lo"], r["y_lo"]) for r in rows(out) if r["source"] == "labelled" and r["x_lo"] != "all"}
        self.assertTrue(labelled)
        self.assertLessEqual(labelled, visited)

    def test_the_kept_files_agree_and_a_sac_run_gets_the_schedules_phases(self):
        for folder in (self.surf, self.sac):
            self.assertTrue(state_coverage.measure_once(folder), folder)
            spec = state_coverage.TASKS["walker-walk"]
            phases = state_coverage.phase_fractions(folder, spec)
            self.assertEqual([p[:2] for p in phases], [(0, 1000), (1000, 2001), (2001, 3000)])
            by_step = state_coverage.read_by_step(os.path.join(folder, state_coverage.BY_STEP_FILE))
            hist = state_coverage.read_histogram(os.path.join(folder, state_coverage.HISTOGRAM_FILE))
            for source in ("replay", "labelled"):
                fine = [r for r in by_step if r["source"] == source]
                standing = sum(c[4] for (s, _), cells in hist["cells"].items() if s == source for c in cells
                               if c[0] >= spec["x_min"] - 1e-9)
                walking = sum(c[4] for (s, _), cells in hist["cells"].items() if s == source for c in cells
                              if c[0] >= spec["x_min"] - 1e-9 and c[2] >= spec["y_min"] - 1e-9)
                self.assertEqual(sum(r["standing"] for r in fine), standing, (folder, source))
                self.assertEqual(sum(r["walking"] for r in fine), walking, (folder, source))
                self.assertEqual(sum(r["states"] for r in fine), sum(t for (s, _), t in hist["totals"].items()
                                                                      if s == source), (folder, source))
            self.assertEqual([r["window_start"] for r in by_step if r["source"] == "replay"], [0])  # 10k windows
        self.assertEqual(phases[1][4], None, "a sac run has no labelled states")
        lines = state_coverage.table([("surf s1", self.surf), ("sac s1", self.sac)], {"surf s1": 1.0})
        self.assertEqual(len(lines), 4)
        self.assertTrue(state_coverage.plot([("surf s1", self.surf), ("sac s1", self.sac)], {},
                                            os.path.join(self.dir, "coverage.png"), "smoke"))
        self.assertTrue(os.path.exists(os.path.join(self.dir, "coverage_by_step.png")))

    def test_a_graph_runs_labels_are_read_from_reward_node(self):
        # A graph run keeps its learner's files in <run>/reward_node/ (rostest graph_ppe: equal to the in-process
        # run's); the same store moved there gives the same counts.
        code, text, out = self.tool("--x", "height", "--y", "velocity:1")
        self.assertEqual(code, 0, text)
        direct = open(out).read()
        graph = os.path.join(self.dir, "graph_layout")
        shutil.copytree(self.surf, graph)
        os.makedirs(os.path.join(graph, "reward_node"))
        os.rename(os.path.join(graph, "checkpoint", "labelled_pairs.ckpt"),
                  os.path.join(graph, "reward_node", "labelled_pairs.ckpt"))
        code, text, out = self.tool("--x", "height", "--y", "velocity:1", run=graph)
        self.assertEqual(code, 0, text)
        self.assertIn("20 labelled pairs in 2 rounds", text)
        self.assertEqual(open(out).read(), direct)

    def test_refusals(self):
        cases = [
            (("--x", "orientations", "--y", "height"), 1, "block orientations of walker-walk has 14 values: give "
                                                           "one as orientations:i"),
            (("--x", "velocity:9", "--y", "height"), 1, "block velocity of walker-walk has 9 values, index 0..8"),
            (("--x", "speed", "--y", "height"), 1, "orientations"),  # the error lists the task's blocks
            (("--x", "height", "--y", "height", "--windows", "5,3"), 2, "--windows: steps must increase"),
            (("--x", "height", "--y", "height", "--x-range", "2:1"), 2, "--x-range: '2:1' is not LO:HI"),
            (("--x", "height"), 2, "give --x COORD and --y COORD"),
        ]
        for args, status, message in cases:
            code, text, _ = self.tool(*args)
            self.assertEqual(code, status, (args, text))
            self.assertIn(message, text, args)
        code, text, _ = self.tool("--x", "height", "--y", "height", run=self.dir)
        self.assertEqual(code, 1, text)
        self.assertIn("no config.yaml in %s (not a run folder)" % self.dir, text)
        # Rounds that do not add up to the stored pairs cannot be matched to them.
        copy = os.path.join(self.dir, "copy")
        shutil.copytree(self.surf, copy)
        table = rows(os.path.join(copy, "feedback.csv"))
        table[1]["labelled"] = "9"
        with open(os.path.join(copy, "feedback.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
            w.writeheader()
            w.writerows(table)
        code, text, out = self.tool("--x", "height", "--y", "height", run=copy)
        self.assertEqual(code, 1, text)
        self.assertIn("holds 20 pairs (20 added), feedback.csv's rounds labelled 19", text)
        self.assertFalse(os.path.exists(out + ".tmp"))
        code, text = sh(TOOL, "--help")
        self.assertEqual(code, 0)
        self.assertIn("usage: surf_state_coverage", text)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "state_coverage", StateCoverage)
