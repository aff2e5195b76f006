#!/usr/bin/python3
"""scripts/multiseed --order and --plan: --order methods runs every seed of a method before the next, --order
seeds runs seed 1 of every method first; --plan lists the runs in that order as done / resume / new and starts
nothing; the runs then start in the order the plan printed. A bad --order is refused."""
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
    """(method, seed, state) per line of --plan."""
    rows = []
    for line in text.splitlines():
        m = re.match(r"^\s*(\d+)\s+(\S+)\s+seed (\S+)\s+(.*)$", line)
        if m:
            rows.append((m.group(2), m.group(3), m.group(4).strip()))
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

    def test_plan_lists_both_orders_with_each_runs_state(self):
        # sac-s1 finished (its log has the results line), pebble-s2 stopped with a checkpoint, the rest new.
        self.write("sac-s1/eval.csv", "step,return\n10000,1.0\n")
        self.write("sac-s1/run.log", "...\nRESULTS_DIR=somewhere\n")
        self.write("pebble-s2/config.yaml", "method: pebble\n")
        self.write("pebble-s2/checkpoint/experiment.ckpt", "x")
        self.write("pebble-s2/eval.csv", "step,return\n10000,1.0\n20000,2.0\n")
        code, out = multiseed("--out", self.dir, "--methods", "sac,pebble", "--seeds", "1,2", "--plan")
        self.assertEqual(code, 0, out)
        self.assertEqual(plan_rows(out), [("sac", "1", "done"), ("sac", "2", "new"), ("pebble", "1", "new"),
                                          ("pebble", "2", "resume (last evaluation at step 20000)")])
        code, out = multiseed("--out", self.dir, "--methods", "sac,pebble", "--seeds", "1,2", "--order", "seeds",
                              "--plan")
        self.assertEqual(code, 0, out)
        self.assertEqual([r[:2] for r in plan_rows(out)], [("sac", "1"), ("pebble", "1"), ("sac", "2"),
                                                           ("pebble", "2")])
        self.assertEqual(sorted(os.listdir(self.dir)), ["pebble-s2", "sac-s1"], "--plan must start nothing")

    def test_runs_start_in_the_planned_order(self):
        args = ["--out", self.dir, "--methods", "sac,pebble", "--seeds", "1,2", "--order", "seeds",
                "--preset", "smoke"]
        code, planned = multiseed(*(args + ["--plan"]))
        self.assertEqual(code, 0, planned)
        code, out = multiseed(*args)
        self.assertEqual(code, 0, out[-2000:])
        started = re.findall(r"scripts/multiseed: (\S+) seed (\S+) -> ", out)
        self.assertEqual(started, [r[:2] for r in plan_rows(planned)])
        self.assertEqual(started, [("sac", "1"), ("pebble", "1"), ("sac", "2"), ("pebble", "2")])
        code, out = multiseed(*(args + ["--plan"]))
        self.assertEqual([r[2] for r in plan_rows(out)], ["done"] * 4, out)

    def test_bad_order_is_refused(self):
        code, out = multiseed("--out", self.dir, "--order", "random", "--plan")
        self.assertEqual(code, 2)
        self.assertIn("--order must be methods or seeds, got 'random'", out)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "multiseed_order", MultiseedOrder)
