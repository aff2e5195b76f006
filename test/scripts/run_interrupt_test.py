#!/usr/bin/python3
"""surf_run stops politely (src/common/stop_request.cpp): SIGINT or SIGTERM in the middle of a run without periodic
checkpoints (schedule.checkpoint_every=0) makes it save a checkpoint after the current step and exit with 128 +
the signal, naming the step and the resume command; `--resume` then ends with the uninterrupted run's checkpoints,
eval.csv and feedback.csv byte for byte (fp32, apart from wall times). Through scripts/run, whose tee must not die
of the signal first, and straight on surf_run."""
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
SURF_RUN = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_run")
# smoke SURF: rounds at steps 1000 and 2000; no checkpoint but the last (and the stop's).
ARGS = ["--preset", "smoke", "--method", "surf", "--precision", "fp32", "--seed", "3", "--commit", "test",
        "--set", "steps=3000", "--set", "schedule.checkpoint_every=0", "--progress-every", "0.05"]
FILES = ["agent.ckpt", "replay.ckpt", "reward.ckpt", "labelled_pairs.ckpt"]


def read(path):
    with open(path, "rb") as f:
        return f.read()


def rows_without_last_column(path):
    with open(path) as f:
        return [line.rsplit(",", 1)[0] for line in f]


class RunInterrupt(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.home = tempfile.mkdtemp(prefix="surf_run_interrupt_")
        cls.whole = os.path.join(cls.home, "whole")
        subprocess.run([SURF_RUN] + ARGS + ["--out", cls.whole], check=True, stdout=subprocess.DEVNULL)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.home, ignore_errors=True)

    def interrupt(self, command, sig, after_step):
        """Starts `command`, sends `sig` once its progress passes `after_step`; returns (status, output)."""
        p = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
        output, sent = [], False
        for line in p.stdout:
            output.append(line)
            m = re.search(r"step (\d+)/3000", line)
            if not sent and m and int(m.group(1)) > after_step:
                os.kill(p.pid, sig) if command[0] == SURF_RUN else os.killpg(p.pid, sig)
                sent = True
        status = p.wait(120)
        self.assertTrue(sent, "the run ended before the signal was sent:\n" + "".join(output[-5:]))
        return status, "".join(output)

    def expect_resumed_run_equals_whole(self, folder, status, output, sig, after_step):
        self.assertEqual(status, 128 + sig, output[-2000:])
        m = re.search(r"surf_run: stopped by .* at step (\d+) of 3000; continue with: scripts/run --resume (\S+)",
                      output)
        self.assertIsNotNone(m, output[-2000:])
        stopped_at = int(m.group(1))
        self.assertGreater(stopped_at, after_step)
        self.assertLess(stopped_at, 3000)
        self.assertEqual(m.group(2), folder)
        resumed = subprocess.run([SURF_RUN, "--resume", folder, "--progress-every", "0"], stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, timeout=300)
        self.assertEqual(resumed.returncode, 0, resumed.stdout[-2000:])
        self.assertIn("resuming walker-walk surf seed 3 at step %d of 3000" % stopped_at, resumed.stdout)
        for name in FILES:
            self.assertTrue(read(os.path.join(folder, "checkpoint", name)) ==
                            read(os.path.join(self.whole, "checkpoint", name)), name + " differs")
        for name in ("eval.csv", "feedback.csv"):
            self.assertEqual(rows_without_last_column(os.path.join(folder, name)),
                             rows_without_last_column(os.path.join(self.whole, name)), name)
        return stopped_at

    def test_sigint_through_scripts_run(self):
        folder = os.path.join(self.home, "sigint")
        status, output = self.interrupt([os.path.join(ROOT, "scripts", "run")] + ARGS + ["--out", folder],
                                        signal.SIGINT, 1200)
        self.assertIn("stopping after the current step", output)
        at = self.expect_resumed_run_equals_whole(folder, status, output, signal.SIGINT, 1200)
        print("SIGINT through scripts/run: stopped at step %d, resumed to the whole run's bytes" % at)

    def test_sigterm_on_surf_run_between_the_rounds(self):
        folder = os.path.join(self.home, "sigterm")
        status, output = self.interrupt([SURF_RUN] + ARGS + ["--out", folder], signal.SIGTERM, 2100)
        at = self.expect_resumed_run_equals_whole(folder, status, output, signal.SIGTERM, 2100)
        print("SIGTERM on surf_run: stopped at step %d, resumed to the whole run's bytes" % at)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "run_interrupt", RunInterrupt)
