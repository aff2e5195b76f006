#!/usr/bin/python3
"""scripts/lib/reward_accuracy.py (the per-round reward-model accuracy of `scripts/bench e2e`'s report): on
synthetic feedback.csv files of known values, the table takes the first round at or past each label count, gives
mean ± sample std over a method's runs, reads both run layouts (folders with config.yaml, flat
<method>-s<seed>-feedback.csv), skips files older than the accuracy columns with a message, refuses input with
nothing to show, and writes its plot."""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
TOOL = os.path.join(ROOT, "scripts", "lib", "reward_accuracy.py")
HEADER = "round,step,labelled_feedback,model_accuracy_before,model_accuracy_after,seconds\n"


def write_feedback(path, accuracies, per_round=10):
    with open(path, "w") as f:
        f.write(HEADER)
        for i, acc in enumerate(accuracies):
            f.write("%d,%d,%d,0.5,%s,1.0\n" % (i, 10000 + 20000 * i, per_round * (i + 1), acc))


def run_folder(parent, name, method, accuracies):
    folder = os.path.join(parent, name)
    os.makedirs(folder)
    with open(os.path.join(folder, "config.yaml"), "w") as f:
        f.write("task: walker-walk\nmethod: %s\nseed: 1\n" % method)
    write_feedback(os.path.join(folder, "feedback.csv"), accuracies)
    return folder


class RewardAccuracy(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="reward_accuracy_test_")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def tool(self, *args):
        p = subprocess.run(["/usr/bin/python3", TOOL] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=120)
        return p.returncode, p.stdout, p.stderr

    def test_table_values_both_layouts_and_plot(self):
        # The folder's name says "x" but its config says qpa: the config wins.
        a = run_folder(self.dir, "x-s1", "qpa", [0.6, 0.7, 0.8, 0.9])
        b = run_folder(self.dir, "x-s2", "qpa", [0.6, 0.5, 0.6, 0.7])
        flat = os.path.join(self.dir, "surf-s3-feedback.csv")
        write_feedback(flat, [0.55, 0.65, 0.75, 0.85])
        png, js = os.path.join(self.dir, "acc.png"), os.path.join(self.dir, "acc.json")
        code, out, err = self.tool(a, b, flat, "--labels", "15,40", "--out", png, "--json", js)
        self.assertEqual(code, 0, err)
        # 15 labels -> the round with 20 (second row); 40 -> the last. qpa: mean(0.7, 0.5) = 0.6, sample std 0.1414.
        self.assertIn("| qpa | 0.600 ± 0.141 (2) | 0.800 ± 0.141 (2) | 2 |", out)
        self.assertIn("| surf | 0.650 ± 0.000 (1) | 0.850 ± 0.000 (1) | 1 |", out)
        self.assertTrue(os.path.getsize(png) > 10000, "a real PNG")
        records = {r["name"]: r["value"] for r in json.load(open(js))}
        self.assertAlmostEqual(records["reward_acc_round/qpa/40"], 0.8)
        self.assertAlmostEqual(records["reward_acc_round_std/qpa/15"], 0.1414, places=4)

    def test_default_points_and_a_run_not_there_yet(self):
        a = run_folder(self.dir, "pebble-s1", "pebble", [0.6, 0.7, 0.8, 0.9])
        b = run_folder(self.dir, "pebble-s2", "pebble", [0.7])  # in progress: 10 labels so far
        code, out, err = self.tool(a, b)
        self.assertEqual(code, 0, err)
        self.assertIn("| method | 10 labels | 20 labels | 30 labels | 40 labels | runs |", out)
        self.assertIn("| pebble | 0.650 ± 0.071 (2) | 0.700 ± 0.000 (1) | 0.800 ± 0.000 (1) | 0.900 ± 0.000 (1) | 2 |",
                      out)

    def test_query_quality_table(self):
        # Two runs with the query columns (one round NaN, as a pixel run writes), one older run without them.
        for seed, ages in ((1, ["0", "2"]), (2, ["1", "nan"])):
            with open(os.path.join(self.dir, "qpa-s%d-feedback.csv" % seed), "w") as f:
                f.write("round,step,labelled_feedback,model_accuracy_after,query_model_accuracy,query_reward_gap,"
                        "query_episode_age,seconds\n")
                for i, age in enumerate(ages):
                    f.write("%d,%d,%d,0.7,0.5,0.25,%s,1.0\n" % (i, 1000 * (i + 1), 10 * (i + 1), age))
        write_feedback(os.path.join(self.dir, "pebble-s1-feedback.csv"), [0.6, 0.7])
        code, out, err = self.tool(*[os.path.join(self.dir, f) for f in sorted(os.listdir(self.dir))])
        self.assertEqual(code, 0, err)
        # ages: run 1 mean 1.0, run 2 mean 1.0 (the NaN round left out) -> 1.000 ± 0.000 over 2 runs.
        self.assertIn("| qpa | 0.500 ± 0.000 (2) | 0.250 ± 0.000 (2) | 1.000 ± 0.000 (2) | — |", out)
        self.assertNotIn("| pebble | —", out, "a run without the columns has no query row")
        # Per run: each run's own means (gap 0.25, accuracy 0.5), the run without the columns left out.
        self.assertIn("per run (mean over its rounds):\n| run | true reward gap per step | model accuracy on the "
                      "queries, before the update |\n|---|---|---|\n| qpa-s1 | 0.250 | 0.500 |\n"
                      "| qpa-s2 | 0.250 | 0.500 |\n", out)
        self.assertNotIn("| pebble-s1 |", out)

    def test_old_files_are_skipped_and_nothing_left_is_an_error(self):
        old = os.path.join(self.dir, "pebble-s1-feedback.csv")
        with open(old, "w") as f:
            f.write("round,step,labelled_feedback,seconds\n0,10000,10,1.0\n")
        sac = os.path.join(self.dir, "sac-s1")  # a sac run has no feedback.csv rows
        os.makedirs(sac)
        code, out, err = self.tool(old, sac)
        self.assertNotEqual(code, 0)
        self.assertIn("lacks the column(s) model_accuracy_after: skipped", err)
        self.assertIn("none of the runs has feedback rounds", err)
        code, out, err = self.tool(os.path.join(self.dir, "notes.txt"))
        self.assertNotEqual(code, 0)
        self.assertIn("neither a run folder nor", err)
        code, out, err = self.tool(run_folder(self.dir, "surf-s1", "surf", [0.6]), "--labels", "ten")
        self.assertNotEqual(code, 0)
        self.assertIn("--labels wants comma-separated integers", err)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "reward_accuracy", RewardAccuracy)
