#!/usr/bin/python3
"""scripts/multiseed --order and --plan: --order methods runs every seed of a method before the next, --order
seeds runs seed 1 of every method first; --plan lists the runs in that order as done / resume / new, with the run
time each needs by the folder's finished runs of its method and the campaign's time left per --jobs
(scripts/lib/campaign_plan.py), and starts nothing; the runs then start in the order the plan printed. A bad
--order is refused."""
import os
import re
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
MULTISEED = os.path.join(ROOT, "scripts", "multiseed")


def multiseed(*args):
    p = subprocess.run([MULTISEED] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=600)
    return p.returncode, p.stdout.replace("\r", "\n")


def plan_rows(text):
    """(method, seed, state, estimate) per line of --plan."""
    rows = []
    for line in text.splitlines():
        m = re.match(r"^\s*(\d+)\s+(\S+)\s+seed (\S+)\s+(.*?)   (.*)$", line)
        if m:
            rows.append((m.group(2), m.group(3), m.group(4).strip(), m.group(5).strip()))
    return rows


class MultiseedOrder(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="multiseed_order_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def write(self, relative, text):
        path = os.path.join(self.dir, relative)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)

    def test_plan_lists_both_orders_with_each_runs_state_and_time(self):
        # sac-s1 and sac-s3 finished (their logs have the results line) in 3600 s and 1800 s; pebble-s2 stopped
        # with a checkpoint at step 20000 of 100000; the rest new.
        for seed, wall in (("1", 3600), ("3", 1800)):
            self.write("sac-s%s/eval.csv" % seed, "step,mean_return,wall_s\n10000,1.0,%d\n100000,2.0,%d\n"
                       % (wall / 10, wall))
            self.write("sac-s%s/run.log" % seed, "...\nRESULTS_DIR=somewhere\n")
        self.write("pebble-s2/config.yaml", "task: walker-walk\nmethod: pebble\nsteps: 100000\n")
        self.write("pebble-s2/checkpoint/experiment.ckpt", "x")
        self.write("pebble-s2/eval.csv", "step,mean_return,wall_s\n10000,1.0,300\n20000,2.0,600\n")
        code, out = multiseed("--out", self.dir, "--methods", "sac,pebble", "--seeds", "1,2,3", "--jobs", "2",
                              "--plan")
        self.assertEqual(code, 0, out)
        self.assertEqual(plan_rows(out), [
            ("sac", "1", "done", "took 1.0 h"),
            ("sac", "2", "new", "~45 min (mean of 2 finished sac runs here)"),
            ("sac", "3", "done", "took 30 min"),
            ("pebble", "1", "new", "time unknown (no finished pebble run here)"),
            ("pebble", "2", "resume (last evaluation at step 20000 of 100000)",
             "time unknown (no finished pebble run here)"),
            ("pebble", "3", "new", "time unknown (no finished pebble run here)")])
        self.assertIn("6 runs: 2 done, 1 to resume, 3 new; ~45 min of run time left, ~22 min of machine time with "
                      "--jobs 2, not counting the runs of pebble", out)
        # Once a pebble run has finished (in 1500 s; imported from an earlier campaign, so without run.log), the
        # resumable one needs 80 % of that.
        self.write("pebble-s1/eval.csv", "step,mean_return,wall_s\n100000,2.0,1500\n")
        self.write("pebble-s1/imported.md", "from an earlier campaign\n")
        code, out = multiseed("--out", self.dir, "--methods", "sac,pebble", "--seeds", "1,2,3", "--order", "seeds",
                              "--plan")
        self.assertEqual(code, 0, out)
        self.assertEqual([r[:2] for r in plan_rows(out)], [("sac", "1"), ("pebble", "1"), ("sac", "2"),
                                                           ("pebble", "2"), ("sac", "3"), ("pebble", "3")])
        self.assertEqual(plan_rows(out)[1][2:], ("done (imported, imported.md)", "took 25 min"))
        self.assertEqual(plan_rows(out)[3][3], "~20 min left (mean of 1 finished pebble run here)")
        self.assertIn("6 runs: 3 done, 1 to resume, 2 new; ~1.5 h of run time left, ~1.5 h of machine time with "
                      "--jobs 1\n", out)
        self.assertEqual(sorted(os.listdir(self.dir)), ["pebble-s1", "pebble-s2", "sac-s1", "sac-s3"],
                         "--plan must start nothing")

    def test_runs_start_in_the_planned_order(self):
        args = ["--out", self.dir, "--methods", "sac,pebble", "--seeds", "1,2", "--order", "seeds",
                "--preset", "smoke"]
        # sac-s2 was imported from an earlier campaign: it counts as done and is not run again.
        self.write("sac-s2/eval.csv", "step,mean_return,wall_s\n100000,2.0,1500\n")
        self.write("sac-s2/imported.md", "from an earlier campaign\n")
        code, planned = multiseed(*(args + ["--plan"]))
        self.assertEqual(code, 0, planned)
        self.assertEqual([r[2] for r in plan_rows(planned)], ["new", "new", "done (imported, imported.md)", "new"])
        self.assertIn("4 runs: 1 done, 0 to resume, 3 new; ~25 min of run time left, ~25 min of machine time with "
                      "--jobs 1, not counting the runs of pebble", planned)
        code, out = multiseed(*args)
        self.assertEqual(code, 0, out[-2000:])
        self.assertIn("sac-s2 done already", out)
        started = re.findall(r"scripts/multiseed: (\S+) seed (\S+) -> ", out)
        self.assertEqual(started, [r[:2] for r in plan_rows(planned) if r[2] == "new"])
        self.assertEqual(started, [("sac", "1"), ("pebble", "1"), ("pebble", "2")])
        code, out = multiseed(*(args + ["--plan"]))
        self.assertEqual([r[2].split(" ")[0] for r in plan_rows(out)], ["done"] * 4, out)

    def test_bad_order_is_refused(self):
        code, out = multiseed("--out", self.dir, "--order", "random", "--plan")
        self.assertEqual(code, 2)
        self.assertIn("--order must be methods or seeds, got 'random'", out)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "multiseed_order", MultiseedOrder)
