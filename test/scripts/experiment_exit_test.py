#!/usr/bin/python3
"""scripts/experiment's exit status says how the run ended, though roslaunch itself exits 0 when its required
agent_node dies on an error: 0 and the run's summary last for a finished run; the agent's exit code (2) and a
line saying the run failed for a refused one, which leaves no run folder behind; 1 and the resume:= command of
the run folder for a launch stopped with Ctrl-C (SIGINT to the whole process group, as a terminal sends it),
where agent_node itself must exit 1 (interrupted), not 2, although the nodes it calls stop at the same moment.
--no-setup: the workspace is built."""
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # port_util, beside this script
from port_util import unused_port  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
EXPERIMENT = os.path.join(ROOT, "scripts", "experiment")



class ExperimentExit(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="experiment_exit_")
        self.env = dict(os.environ, ROS_HOME=os.path.join(self.dir, "ros_home"), ROS_HOSTNAME="localhost",
                        ROS_MASTER_URI="http://localhost:%d" % unused_port())
        os.makedirs(self.env["ROS_HOME"])
        self.results = os.path.join(self.dir, "results")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def start(self, *args):
        return subprocess.Popen([EXPERIMENT, "--no-setup", "results_dir:=" + self.results] + list(args),
                                env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)

    def finish(self, p, timeout=600):
        try:
            out, _ = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            out, _ = p.communicate()
            self.fail("scripts/experiment did not end in %d s:\n%s" % (timeout, out[-3000:]))
        return p.returncode, out

    def test_a_finished_run_exits_0_with_its_summary_last(self):
        code, out = self.finish(self.start("method:=sac", "preset:=smoke", "steps:=1500"))
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("== run finished: walker-walk sac seed", out)
        self.assertNotIn("scripts/experiment: the run", out)

    def test_a_refused_run_exits_with_the_agents_code(self):
        missing = os.path.join(self.dir, "no-such-run")
        code, out = self.finish(self.start("preset:=smoke", "resume:=" + missing))
        self.assertEqual(code, 2, out[-3000:])
        self.assertIn("agent_node: cannot resume %s" % missing, out)
        self.assertIn("scripts/experiment: the run failed: agent_node exited with 2", out)
        self.assertNotIn("resume:=" + missing + " continues", out)

    def test_a_run_refused_after_its_folder_was_made_leaves_none(self):
        # ~feedback is checked after the run folder and its bag exist (the simulator must answer first).
        code, out = self.finish(self.start("preset:=smoke", "feedback:=bogus"))
        self.assertEqual(code, 2, out[-3000:])
        self.assertIn("~feedback must be sync or async, got 'bogus'", out)
        left = os.listdir(self.results) if os.path.isdir(self.results) else []
        self.assertEqual(left, [], "a refused new run left its folder behind")

    def test_ctrl_c_exits_1_and_names_the_run_folder(self):
        p = self.start("method:=pebble", "preset:=smoke", "steps:=200000")
        deadline = time.time() + 300
        folder = None
        while time.time() < deadline and p.poll() is None:  # until the run is past its first feedback round
            runs = [os.path.join(self.results, d) for d in os.listdir(self.results)] if os.path.isdir(
                self.results) else []
            if runs and os.path.exists(os.path.join(runs[0], "checkpoint", "experiment.ckpt")):
                folder = runs[0]
                break
            time.sleep(0.5)
        self.assertIsNotNone(folder, "no checkpoint in %s within 300 s" % self.results)
        time.sleep(3)
        os.killpg(p.pid, signal.SIGINT)
        code, out = self.finish(p, 120)
        self.assertEqual(code, 1, out[-3000:])
        self.assertIn("resume:=%s continues it from its last checkpoint" % folder, out)
        # The agent says how it stopped, although rosconsole prints nothing once roscpp shuts down.
        self.assertRegex(out, r"\[ WARN\] \[[\d.]+\]: agent(_node: shut down mid-step|: interrupted at step \d+)",
                         out[-3000:])
        logs = [os.path.join(r, f) for r, _, files in os.walk(os.path.join(self.env["ROS_HOME"], "log"))
                for f in files if f.startswith("roslaunch-")]
        text = "".join(open(f, errors="replace").read() for f in logs)
        agent = re.findall(r"process\[agent_node-\d+\]: SIGINT killed with return value (-?\d+)", text)
        self.assertEqual(agent, ["1"], "agent_node's exit at Ctrl-C (roslaunch's log): %s" % agent)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "experiment_exit", ExperimentExit)
