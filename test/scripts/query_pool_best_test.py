#!/usr/bin/python3
"""scripts/lib/query_pool_best.py: at each round, the best true return among the training episodes that ended in
the window before it (the round's own step included, the window's first step not); runs without train.csv are
left out; the table sorts by final return and correlates; the plot is drawn."""
import os
import shutil
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts", "lib"))
import query_pool_best  # noqa: E402


def run_folder(root, name, episodes, rounds):
    folder = os.path.join(root, name)
    os.makedirs(folder)
    with open(os.path.join(folder, "train.csv"), "w") as f:
        f.write("episode,step,true_return,model_return\n")
        for i, (step, ret) in enumerate(episodes):
            f.write("%d,%d,%g,0\n" % (i, step, ret))
    with open(os.path.join(folder, "feedback.csv"), "w") as f:
        f.write("round,step,asked,labelled\n")
        for i, step in enumerate(rounds):
            f.write("%d,%d,10,10\n" % (i, step))
    return folder


class QueryPoolBest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="query_pool_best_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_the_window_ends_at_the_round_and_starts_after_its_first_step(self):
        folder = run_folder(self.dir, "a", [(1000, 50), (2000, 70), (9000, 10), (10000, 1500), (11000, 999),
                                            (20000, 40)], [10000, 20000, 40000])
        rounds = query_pool_best.per_round(folder, window=10000)
        self.assertEqual(rounds[:2], [(10000, 1500), (20000, 999)])
        self.assertNotEqual(rounds[2][1], rounds[2][1], "no episode in (30000, 40000]: nan")
        self.assertIsNone(query_pool_best.per_round(os.path.join(self.dir, "missing")))

    def test_table_and_plot(self):
        runs, finals = [], {}
        for i, (best, final) in enumerate([(300, 350), (600, 580), (900, 950)]):
            name = "ppe s%d" % (i + 1)
            runs.append((name, run_folder(self.dir, "r%d" % i, [(5000, best), (6000, best - 100)], [10000])))
            finals[name] = final
        runs.append(("qpa s1", os.path.join(self.dir, "imported")))  # no train.csv: left out
        finals["qpa s1"] = 500
        lines = query_pool_best.table(runs, finals)
        self.assertEqual(lines[2:5], ["| ppe s1 | 300 | 350 | +50 |", "| ppe s2 | 600 | 580 | -20 |",
                                      "| ppe s3 | 900 | 950 | +50 |"])
        self.assertTrue(lines[-1].startswith("Pearson over 3 runs: 0.99"), lines[-1])
        self.assertIn("median +50, range -20 … +50", lines[-1])
        out = os.path.join(self.dir, "pool_best.png")
        self.assertEqual(query_pool_best.plot(runs, finals, out, "t"), 3)
        self.assertTrue(os.path.getsize(out) > 0)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "query_pool_best", QueryPoolBest)
