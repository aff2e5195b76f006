#!/usr/bin/python3
"""Stopping a scripts/multiseed campaign by hand: SIGTERM to its process group (with --hours, where each run sits
in its timeout's own process group), SIGINT as a terminal's Ctrl-C sends it with two runs going, and SIGTERM to
multiseed alone all reach every running surf_run exactly once. Each saves a checkpoint after its step and exits;
multiseed waits for them, starts no more runs, reports them as stopped (not failed) and exits with 128 + the
signal; no surf_run of the campaign is left running. The same holds through scripts/bench e2e, which then
reports what exists. A second request during a long step (a reward round) ends surf_run at once; the run counts
as stopped. A run whose surf_run is stopped from outside counts as stopped, and no further run starts (exit
status 3)."""
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
MULTISEED = os.path.join(ROOT, "scripts", "multiseed")
# smoke SAC of 200k steps: minutes at ≈ 600-1200 steps/s, so it is always mid-run when stopped; evaluations
# every 1000 steps show that it is stepping; no periodic checkpoint, so the one found is the stop's.
RUN = ["--methods", "sac", "--preset", "smoke", "--set", "steps=200000", "--set", "schedule.checkpoint_every=0"]


def surf_runs_of(folder):
    """pids of surf_run processes whose command line names folder."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if argv and argv[0].endswith(b"surf_run") and any(folder.encode() in a for a in argv):
            found.append(int(pid))
    return found


def evaluated(run_folder):
    """True once the run has written an evaluation row (it is stepping, its signal handler in place)."""
    try:
        with open(os.path.join(run_folder, "eval.csv")) as f:
            return len(f.read().strip().splitlines()) >= 2
    except OSError:
        return False


class MultiseedStop(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="multiseed_stop_")

    def tearDown(self):
        for pid in surf_runs_of(self.dir):  # never leave a run behind, whatever failed
            os.kill(pid, signal.SIGKILL)
        shutil.rmtree(self.dir, ignore_errors=True)

    def start(self, *args):
        return subprocess.Popen([MULTISEED, "--out", self.dir] + list(args), stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, start_new_session=True)

    def wait_until(self, condition, what, timeout=300):
        end = time.time() + timeout
        while not condition():
            self.assertLess(time.time(), end, "timed out waiting until " + what)
            time.sleep(0.2)

    def finish(self, p):
        out, _ = p.communicate(timeout=300)
        return p.returncode, out.replace("\r", "\n")

    def assert_stopped_with_checkpoint(self, seed, out):
        folder = os.path.join(self.dir, "sac-s%d" % seed)
        self.assertIn("sac seed %d stopped by a signal (checkpoint saved; re-run to resume)" % seed, out)
        self.assertTrue(os.path.exists(os.path.join(folder, "checkpoint", "experiment.ckpt")), out[-3000:])
        self.assertFalse(os.path.exists(os.path.join(folder, "run.log")), "a stopped run must not count as done")
        with open(os.path.join(folder, "run.log.tmp")) as f:
            self.assertEqual(f.read().count("surf_run: stopped by Terminated"), 1, "exactly one request reached it")
        # bash's notice of a job killed by a signal: scripts/run must wait for surf_run and exit with its status.
        self.assertNotIn("Terminated", [line.strip() for line in out.splitlines()], out[-3000:])

    def test_group_sigterm_with_a_deadline(self):
        p = self.start("--seeds", "1,2", "--hours", "1", *RUN)
        s1 = os.path.join(self.dir, "sac-s1")
        self.wait_until(lambda: evaluated(s1), "seed 1 evaluates")
        os.killpg(p.pid, signal.SIGTERM)
        code, out = self.finish(p)
        self.assertEqual(code, 143, out[-3000:])
        self.assertIn("SIGTERM: stopping the running runs politely", out)
        self.assert_stopped_with_checkpoint(1, out)
        self.assertIn("sac seed 2 not started (SIGTERM)", out)
        self.assertIn("2 run(s) stopped or not started by SIGTERM: sac seed 1, sac seed 2", out)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "sac-s2")))
        self.assertEqual(surf_runs_of(self.dir), [], "a run outlived its stopped campaign")

    def test_ctrl_c_with_two_runs_going(self):
        p = self.start("--seeds", "1,2,3", "--jobs", "2", *RUN)
        folders = [os.path.join(self.dir, "sac-s%d" % s) for s in (1, 2)]
        self.wait_until(lambda: all(map(evaluated, folders)), "seeds 1 and 2 evaluate")
        os.killpg(p.pid, signal.SIGINT)  # what a terminal sends its foreground group on Ctrl-C
        code, out = self.finish(p)
        self.assertEqual(code, 130, out[-3000:])
        self.assert_stopped_with_checkpoint(1, out)
        self.assert_stopped_with_checkpoint(2, out)
        self.assertIn("sac seed 3 not started (SIGINT)", out)
        self.assertEqual(surf_runs_of(self.dir), [])

    def test_sigterm_to_multiseed_alone(self):
        p = self.start("--seeds", "1", *RUN)
        self.wait_until(lambda: evaluated(os.path.join(self.dir, "sac-s1")), "seed 1 evaluates")
        os.kill(p.pid, signal.SIGTERM)
        code, out = self.finish(p)
        self.assertEqual(code, 143, out[-3000:])
        self.assert_stopped_with_checkpoint(1, out)
        self.assertEqual(surf_runs_of(self.dir), [])

    def test_a_second_request_during_a_reward_round(self):
        # A round of SURF reward training far longer than the test: the first request waits for it, the second
        # must end surf_run at once. timeout passes on only its first signal, so multiseed sends the second to
        # the run's process group. The run counts as stopped (its last periodic checkpoint stands), not failed.
        p = self.start("--seeds", "1", "--hours", "1", "--methods", "surf", "--preset", "smoke",
                       "--set", "steps=200000", "--set", "schedule.checkpoint_every=500",
                       "--set", "reward.surf_update=1000000")
        log = os.path.join(self.dir, "surf-s1", "run.log.tmp")

        def logged(text):
            try:
                with open(log) as f:
                    return text in f.read()
            except OSError:
                return False
        self.wait_until(lambda: logged("training the reward model"), "the first reward round starts")
        os.kill(p.pid, signal.SIGTERM)
        self.wait_until(lambda: logged("stopping after the current step"), "surf_run has the first request", 60)
        time.sleep(2)
        self.assertEqual(len(surf_runs_of(self.dir)), 1, "the round goes on after one request")
        os.kill(p.pid, signal.SIGTERM)
        out, _ = p.communicate(timeout=60)
        out = out.replace("\r", "\n")
        self.assertEqual(p.returncode, 143, out[-3000:])
        self.assertIn("SIGTERM again: passing it on", out)
        self.assertIn("surf seed 1 quit at once on a second SIGTERM (no checkpoint at the stop; re-run to resume "
                      "from its last checkpoint)", out)
        self.assertNotIn("FAILED", out)
        self.assertIn("1 run(s) stopped or not started by SIGTERM: surf seed 1", out)
        self.assertTrue(os.path.exists(os.path.join(self.dir, "surf-s1", "checkpoint", "experiment.ckpt")))
        self.assertEqual(surf_runs_of(self.dir), [], "surf_run outlived the second request")

    def test_a_run_stopped_from_outside(self):
        p = self.start("--seeds", "1,2", *RUN)
        s1 = os.path.join(self.dir, "sac-s1")
        self.wait_until(lambda: evaluated(s1), "seed 1 evaluates")
        runs = surf_runs_of(s1)
        self.assertEqual(len(runs), 1)
        os.kill(runs[0], signal.SIGTERM)
        code, out = self.finish(p)
        self.assertEqual(code, 3, out[-3000:])
        self.assert_stopped_with_checkpoint(1, out)
        self.assertIn("was stopped by a signal multiseed did not send: starting no more runs", out)
        self.assertIn("sac seed 2 not started (a run stopped from outside)", out)
        self.assertNotIn("FAILED", out)

    def test_ctrl_c_through_bench_e2e(self):
        # bench e2e passes the request on (multiseed has its own process group): the run still sees one.
        p = subprocess.Popen([os.path.join(ROOT, "scripts", "bench"), "e2e", "--out", self.dir, "--seeds", "1"] +
                             RUN, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
        self.wait_until(lambda: evaluated(os.path.join(self.dir, "sac-s1")), "seed 1 evaluates")
        os.killpg(p.pid, signal.SIGINT)
        code, out = self.finish(p)
        self.assertEqual(code, 130, out[-3000:])
        self.assert_stopped_with_checkpoint(1, out)
        self.assertIn("bench e2e: stopped by SIGINT (re-run to resume); reporting what exists", out)
        self.assertIn("return on walker-walk", out)  # the report of what exists
        self.assertEqual(surf_runs_of(self.dir), [])


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "multiseed_stop", MultiseedStop)
