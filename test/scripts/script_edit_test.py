#!/usr/bin/python3
"""scripts/multiseed and scripts/run survive an in-place edit of their own file while they run (an editor or a
script writing the same file during a campaign of days; git replaces files, which is safe anyway): bash reads a
script as it goes, so both are one function read in full before it runs. Each
is copied next to itself (so it finds lib/env.sh), started on a short smoke run, and its copy is overwritten
mid-run with lines that would print INJECTED and exit 42 if bash read any more of it; the run must end as
usual (status 0, its own closing lines) and nothing injected may run."""
import os
import shutil
import subprocess
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SCRIPTS = os.path.join(ROOT, "scripts")
RUN = ["--method", "sac", "--preset", "smoke", "--set", "steps=12000", "--set", "schedule.checkpoint_every=0"]
INJECTED = "echo INJECTED; exit 42\n" * 2000  # longer than the script: every offset lands in one of them


class ScriptEdit(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="script_edit_test_")
        self.copies = []

    def tearDown(self):
        for c in self.copies:
            if os.path.exists(c):
                os.remove(c)
        shutil.rmtree(self.dir, ignore_errors=True)

    def run_edited(self, script, args, started):
        """Runs a copy of scripts/<script> with `args`; once `started` (a path) exists, overwrites the copy."""
        copy = os.path.join(SCRIPTS, ".%s_edit_test_%d" % (script, os.getpid()))
        self.copies.append(copy)
        shutil.copy2(os.path.join(SCRIPTS, script), copy)
        p = subprocess.Popen(["bash", copy] + args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.time() + 120
        while not os.path.exists(started) and time.time() < deadline and p.poll() is None:
            time.sleep(0.05)
        self.assertIsNone(p.poll(), "the run ended before the edit: make it longer")
        with open(copy, "w") as f:  # in place, as an editor or git checkout writing the same inode would
            f.write(INJECTED)
        out, _ = p.communicate(timeout=300)
        return p.returncode, out.replace("\r", "\n")

    def test_multiseed(self):
        code, out = self.run_edited("multiseed", ["--out", self.dir, "--seeds", "1"] + RUN[2:] +
                                    ["--methods", "sac"], os.path.join(self.dir, "sac-s1", "run.log.tmp"))
        self.assertNotIn("INJECTED", out)
        self.assertEqual(code, 0, out[-2000:])
        self.assertIn("sac seed 1 finished", out)
        self.assertIn("plot_runs: wrote", out)
        self.assertTrue(os.path.exists(os.path.join(self.dir, "sac-s1", "run.log")))

    def test_run(self):
        folder = os.path.join(self.dir, "run")
        code, out = self.run_edited("run", RUN + ["--out", folder], os.path.join(folder, "config.yaml"))
        self.assertNotIn("INJECTED", out)
        self.assertEqual(code, 0, out[-2000:])
        self.assertIn("RESULTS_DIR", out)
        self.assertTrue(os.path.exists(os.path.join(folder, "learning_curve.png")), "the plot after surf_run")


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "script_edit", ScriptEdit)
