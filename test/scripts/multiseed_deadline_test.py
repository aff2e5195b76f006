#!/usr/bin/python3
"""scripts/multiseed --hours (a campaign time-boxed to a working session): at the deadline the running run gets
SIGTERM, saves a checkpoint after its step and exits, the runs not yet started are held back, the exit status
is 3 ("stopped, resumable"), and the run's log stays run.log.tmp, so re-running the same command without --hours
resumes it to its end (status 0, run.log with both parts); --status reports a stopped run without starting
anything. Bad --hours values are refused. --fit starts only the runs whose estimated time fits before the
deadline."""
import os
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
MULTISEED = os.path.join(ROOT, "scripts", "multiseed")
# smoke SAC of 30k steps: far longer than the 7.2 s deadline (≈ 600-1200 steps/s here), no periodic checkpoint.
RUN = ["--methods", "sac", "--preset", "smoke", "--set", "steps=30000", "--set", "schedule.checkpoint_every=0"]


def multiseed(*args):
    p = subprocess.run([MULTISEED] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=600)
    return p.returncode, p.stdout.replace("\r", "\n")


def last_step(eval_csv):
    with open(eval_csv) as f:
        return int(f.read().strip().splitlines()[-1].split(",")[0])


class MultiseedDeadline(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="multiseed_deadline_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_stop_at_the_deadline_then_resume(self):
        s1, s2 = os.path.join(self.dir, "sac-s1"), os.path.join(self.dir, "sac-s2")
        code, out = multiseed("--out", self.dir, "--seeds", "1,2", "--hours", "0.002", *RUN)
        self.assertEqual(code, 3, out[-2000:])
        self.assertIn("stopping politely at", out)
        self.assertIn("sac seed 1 stopped at the deadline (checkpoint saved; re-run to resume)", out)
        self.assertIn("sac seed 2 not started (deadline)", out)
        self.assertIn("2 run(s) stopped or not started at the deadline: sac seed 1, sac seed 2", out)
        self.assertTrue(os.path.exists(os.path.join(s1, "checkpoint", "experiment.ckpt")))
        self.assertTrue(os.path.exists(os.path.join(s1, "run.log.tmp")))
        self.assertFalse(os.path.exists(os.path.join(s1, "run.log")), "a stopped run must not count as done")
        self.assertFalse(os.path.exists(s2), "a run held back by the deadline leaves no folder")
        stopped_at = last_step(os.path.join(s1, "eval.csv"))
        self.assertLess(stopped_at, 30000)
        # --status: where the stopped run stands, without starting anything.
        code, out = multiseed("--out", self.dir, "--status")
        self.assertEqual(code, 0, out)
        self.assertIn("### sac-s1: walker-walk sac, 30000 steps, seed 1", out)
        self.assertIn("left at that rate", out)
        self.assertFalse(os.path.exists(s2))

        code, out = multiseed("--out", self.dir, "--seeds", "1", *RUN)
        self.assertEqual(code, 0, out[-2000:])
        self.assertIn("sac seed 1: resuming", out)
        self.assertIn("sac seed 1 finished", out)
        self.assertEqual(last_step(os.path.join(s1, "eval.csv")), 30000)
        with open(os.path.join(s1, "run.log")) as f:
            log = f.read()
        self.assertIn("stopped by Terminated", log)  # the first part, kept
        self.assertIn("RESULTS_DIR", log)            # and the end
        code, out = multiseed("--out", self.dir, "--seeds", "1", *RUN)
        self.assertEqual(code, 0)
        self.assertIn("done already", out)

    def test_fit_starts_only_the_runs_that_fit_before_the_deadline(self):
        # A finished sac run of 2 h here times sac; pebble has no finished run here, so its time is unknown.
        done = os.path.join(self.dir, "sac-s1")
        os.makedirs(done)
        with open(os.path.join(done, "eval.csv"), "w") as f:
            f.write("step,return_mean,wall_s\n1000,1.0,7200\n")
        with open(os.path.join(done, "run.log"), "w") as f:
            f.write("RESULTS_DIR=%s\n" % done)
        code, out = multiseed("--out", self.dir, "--methods", "sac,pebble", "--seeds", "2", "--hours", "0.5",
                              "--fit", "--preset", "smoke", "--set", "steps=1200")
        self.assertEqual(code, 3, out[-2000:])
        self.assertRegex(out, r"sac seed 2 not started \(--fit: needs ~120 min, (29|30) min left before the deadline\)")
        self.assertFalse(os.path.exists(os.path.join(self.dir, "sac-s2")), "a run held back by --fit leaves no folder")
        self.assertIn("pebble seed 2 finished", out)
        self.assertTrue(os.path.exists(os.path.join(self.dir, "pebble-s2", "run.log")))
        # Without a deadline --fit has nothing to fit in.
        code, out = multiseed("--out", self.dir, "--seeds", "2", "--fit", *RUN)
        self.assertEqual(code, 2, out)
        self.assertIn("--fit needs --hours", out)

    def test_a_log_appended_to_keeps_what_was_in_it(self):
        # `multiseed ... >> log` (a queue's log): the run's output must be appended too, not written over the file
        # from its start (a reopened /dev/stdout truncated it).
        log = os.path.join(self.dir, "queue.log")
        with open(log, "w") as f:
            f.write("an earlier line of the queue\n")
        p = subprocess.run(["bash", "-c", '"$0" "$@" >> "%s" 2>&1' % log, MULTISEED, "--out", self.dir,
                            "--seeds", "1", "--methods", "sac", "--preset", "smoke", "--set", "steps=1200"],
                           timeout=600)
        self.assertEqual(p.returncode, 0)
        with open(log) as f:
            text = f.read()
        self.assertTrue(text.startswith("an earlier line of the queue\n"), text[:500])
        self.assertIn("scripts/multiseed: sac seed 1 -> ", text)
        self.assertIn("surf_run: done in", text)
        self.assertIn("scripts/multiseed: sac seed 1 finished", text)

    def test_status_of_an_empty_folder(self):
        code, out = multiseed("--out", self.dir, "--status")
        self.assertEqual(code, 2)
        self.assertIn("no run folders in", out)

    def test_bad_hours(self):
        for bad in ("abc", "0", "-1", "1h"):
            code, out = multiseed("--out", self.dir, "--hours", bad, *RUN)
            self.assertEqual(code, 2, bad)
            self.assertIn("--hours must be a number > 0", out)
        self.assertEqual(os.listdir(self.dir), [])


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "multiseed_deadline", MultiseedDeadline)
