#!/usr/bin/python3
"""Two processes on one scripts/multiseed folder: a multiseed holds a lock (flock) on each run's folder while it
runs it, so a second multiseed skips that run without touching its folder (no wipe, no second resume, no write
to its log), runs the others, names what it skipped and exits with 3; once the lock is free (the kernel
releases it however its holder ends), the same command runs the skipped run. --plan names a locked run as running
now."""
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
MULTISEED = os.path.join(ROOT, "scripts", "multiseed")
SHORT = ["--methods", "sac", "--preset", "smoke", "--set", "steps=2000"]
# long enough to be mid-run while the second multiseed looks at it; no periodic checkpoint
LONG = ["--methods", "sac", "--preset", "smoke", "--set", "steps=200000", "--set", "schedule.checkpoint_every=0"]


def multiseed(*args):
    p = subprocess.run([MULTISEED] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=600)
    return p.returncode, p.stdout.replace("\r", "\n")


def sizes(folder):
    """Every file of the folder with its size."""
    return {os.path.join(base, name): os.path.getsize(os.path.join(base, name))
            for base, _, files in os.walk(folder) for name in files}


class MultiseedLock(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="multiseed_lock_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_a_held_lock_skips_the_run_until_it_is_free(self):
        s1, s2 = os.path.join(self.dir, "sac-s1"), os.path.join(self.dir, "sac-s2")
        os.makedirs(s1)
        keep = os.path.join(s1, "keep.txt")  # a new start would empty the folder
        with open(keep, "w") as f:
            f.write("another process's file\n")
        # flock and its sleep both hold the lock (the sleep inherits it, as a run's surf_run does): end both.
        holder = subprocess.Popen(["flock", s1, "sleep", "300"], start_new_session=True)
        try:
            for _ in range(100):  # until flock holds it
                if subprocess.run(["flock", "-n", s1, "true"]).returncode != 0:
                    break
                time.sleep(0.05)
            code, out = multiseed("--out", self.dir, "--seeds", "1,2", "--plan", *SHORT)  # starts nothing
            self.assertEqual(code, 0, out)
            self.assertIn("sac              seed 1    new; running now (another process holds its lock)", out)
            self.assertNotIn("seed 2    new; running", out)
            code, out = multiseed("--out", self.dir, "--seeds", "1,2", *SHORT)
            self.assertEqual(code, 3, out[-2000:])
            self.assertIn("sac seed 1: %s is in use by another process, which holds a lock on it (fuser -v %s lists "
                          "it): skipped" % (s1, s1), out)
            self.assertIn("1 run(s) skipped, in use by another process: sac seed 1", out)
            self.assertIn("sac seed 2 finished", out)
            self.assertEqual(os.listdir(s1), ["keep.txt"], "a skipped run's folder must stay as it was")
            self.assertTrue(os.path.exists(os.path.join(s2, "run.log")))
        finally:
            os.killpg(holder.pid, signal.SIGKILL)
            holder.wait()
        # The holder is gone, so its lock is free: the same command now runs seed 1 and skips the finished seed 2.
        code, out = multiseed("--out", self.dir, "--seeds", "1,2", *SHORT)
        self.assertEqual(code, 0, out[-2000:])
        self.assertIn("sac seed 1 finished", out)
        self.assertIn("%s done already" % s2, out)
        self.assertNotIn("skipped", out)
        self.assertFalse(os.path.exists(keep), "a new start empties its folder")
        self.assertTrue(os.path.exists(os.path.join(s1, "run.log")))

    def test_a_second_multiseed_leaves_the_first_ones_run_alone(self):
        s1 = os.path.join(self.dir, "sac-s1")
        first = subprocess.Popen([MULTISEED, "--out", self.dir, "--seeds", "1", "--hours", "0.015"] + LONG,
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            log = os.path.join(s1, "run.log.tmp")
            for _ in range(600):  # until the first one's run has evaluated (it is stepping)
                if os.path.exists(os.path.join(s1, "eval.csv")) and \
                        len(open(os.path.join(s1, "eval.csv")).read().splitlines()) > 1:
                    break
                time.sleep(0.1)
            self.assertNotEqual(subprocess.run(["flock", "-n", s1, "true"]).returncode, 0, "the run is not locked")
            before = sizes(s1)
            with open(log) as f:
                log_before = f.read()
            # Another campaign with the same run: a new start would wipe the folder, a resume would append to it.
            code, out = multiseed("--out", self.dir, "--seeds", "1", *SHORT)
            self.assertEqual(code, 3, out[-2000:])
            self.assertIn("sac seed 1: %s is in use by another process" % s1, out)
            self.assertTrue(os.path.exists(s1))
            for path, size in before.items():  # nothing of the first run's was removed or cut
                self.assertTrue(os.path.exists(path), path)
                self.assertGreaterEqual(os.path.getsize(path), size, path)
            with open(log) as f:
                self.assertTrue(f.read().startswith(log_before))
        finally:
            out, _ = first.communicate(timeout=300)
        # The first one ran to its deadline undisturbed: stopped with a checkpoint, one run in its log.
        self.assertEqual(first.returncode, 3, out[-2000:])
        self.assertIn("sac seed 1 stopped at the deadline", out)
        self.assertTrue(os.path.exists(os.path.join(s1, "checkpoint", "experiment.ckpt")))
        with open(os.path.join(s1, "config.yaml")) as f:
            self.assertIn("steps: 200000", f.read())


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "multiseed_lock", MultiseedLock)
