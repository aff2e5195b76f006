#!/usr/bin/python3
"""surf_run locks its run folder (flock on the folder, surf/common/folder_lock.h) for as long as it runs: a
`scripts/run --resume DIR` or `scripts/run --out DIR` while another process holds DIR's lock (a campaign's
multiseed, a second resume typed by hand) refuses at once, exit status 1, naming the holder's folder, and leaves
every file of DIR as it was. A lock surf_run inherits from the process that started it (multiseed's, here
flock(1)'s) is its own: the run goes."""
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
RUN = os.path.join(ROOT, "scripts", "run")
SMOKE = ["--method", "sac", "--preset", "smoke", "--set", "steps=2000", "--progress-every", "0"]


def run(*args, prefix=()):
    p = subprocess.run(list(prefix) + [RUN] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=600)
    return p.returncode, p.stdout


def contents(folder):
    """Every file of the folder with its size and modification time."""
    found = {}
    for base, _, files in os.walk(folder):
        for name in files:
            st = os.stat(os.path.join(base, name))
            found[os.path.join(base, name)] = (st.st_size, st.st_mtime_ns)
    return found


class RunLock(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="run_lock_")
        self.holder = None

    def tearDown(self):
        if self.holder:  # flock and its sleep
            os.killpg(self.holder.pid, signal.SIGKILL)
            self.holder.wait()
        shutil.rmtree(self.dir, ignore_errors=True)

    def hold(self, folder):
        """Another process takes folder's lock (flock(1) and the sleep it starts, which inherits it)."""
        self.holder = subprocess.Popen(["flock", folder, "sleep", "300"], stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL, start_new_session=True)
        for _ in range(200):
            if subprocess.run(["flock", "-n", folder, "true"]).returncode != 0:
                return
            time.sleep(0.05)
        self.fail("flock never took the lock")

    def test_a_resume_of_a_held_folder_refuses_and_changes_nothing(self):
        folder = os.path.join(self.dir, "run")
        code, out = run("--out", folder, *SMOKE)
        self.assertEqual(code, 0, out[-2000:])
        before = contents(folder)
        self.hold(folder)
        code, out = run("--resume", folder, "--progress-every", "0")
        self.assertEqual(code, 1, out[-2000:])
        self.assertIn("surf_run: error: %s is in use by another process, which holds a lock on it" % folder, out)
        self.assertEqual(contents(folder), before)

    def test_a_new_run_into_a_held_folder_refuses(self):
        folder = os.path.join(self.dir, "new")
        os.makedirs(folder)
        self.hold(folder)
        code, out = run("--out", folder, *SMOKE)
        self.assertEqual(code, 1, out[-2000:])
        self.assertIn("is in use by another process", out)
        self.assertEqual(os.listdir(folder), [], "nothing may be written into a held folder")

    def test_an_inherited_lock_is_the_runs_own(self):
        folder = os.path.join(self.dir, "inherited")
        os.makedirs(folder)
        code, out = run("--out", folder, *SMOKE, prefix=["flock", folder])
        self.assertEqual(code, 0, out[-2000:])
        self.assertTrue(os.path.exists(os.path.join(folder, "eval.csv")))
        self.assertEqual(subprocess.run(["flock", "-n", folder, "true"]).returncode, 0, "the lock went with the run")


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "run_lock", RunLock)
