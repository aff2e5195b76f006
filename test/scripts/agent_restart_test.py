#!/usr/bin/python3
"""The agent's death (issue 19, item 1), on rostest's master, against a smoke SURF run in fp32 (seed 5, checkpoints
every 500 steps and after each feedback round, transitions sent in batches of 100):

(a) agent_node is SIGKILLed at step >= 1700 (round 1 at step 1000 done; its last checkpoint at 1500; reward_node
    already holds steps past it). A new agent_node resumes from the run folder (~resume) while sim_node,
    reward_node and the teacher keep running: the simulator is put back into the checkpoint's state, the resent
    transitions are acknowledged without being stored twice, and the run ends.
(b) The whole launch gets SIGTERM at step >= 1300; `experiment.launch resume:=<run folder>` restarts every node:
    reward_node replays its journal, the agent continues from its checkpoint.

Both must end with the in-process run's evaluations, agent and reward checkpoints (byte for byte), 20 labels, and
reward_node refusing nothing (no transition stored twice, no round asked twice, the budget kept)."""
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
from surf_msgs.msg import ExperimentStatus, RewardLearnerStatus

HERE = os.path.dirname(os.path.realpath(__file__))
GRAPH = os.path.normpath(os.path.join(HERE, "..", "launch", "agent_restart_graph.launch"))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def eval_rows(folder):
    """eval.csv without its wall-time column."""
    with open(os.path.join(folder, "eval.csv")) as f:
        return [",".join(line.strip().split(",")[:-1]) for line in f if line.strip()]


def read(path):
    with open(path, "rb") as f:
        return f.read()


def stop(process, sig=signal.SIGINT, grace=30.0):
    if process is None or process.poll() is not None:
        return
    os.killpg(process.pid, sig)
    try:
        process.wait(grace)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(10)


class AgentRestart(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("agent_restart_test", anonymous=True)
        cls.lock = threading.Lock()
        cls.status = None
        cls.learner = None

        def on_status(m):
            with cls.lock:
                cls.status = m

        def on_learner(m):
            with cls.lock:
                cls.learner = m

        cls.subs = [rospy.Subscriber("/surf/status", ExperimentStatus, on_status, queue_size=100),
                    rospy.Subscriber("/surf/learner_status", RewardLearnerStatus, on_learner, queue_size=100)]
        cls.home = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "agent_restart_%d" % os.getpid())
        shutil.rmtree(cls.home, ignore_errors=True)
        os.makedirs(cls.home)
        # The reference: the same run in one process.
        cls.reference = os.path.join(cls.home, "inprocess")
        exe = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_run")
        subprocess.run([exe, "--preset", "smoke", "--method", "surf", "--precision", "fp32", "--seed", "5",
                        "--commit", "test", "--set", "schedule.checkpoint_every=500", "--progress-every", "0",
                        "--out", cls.reference], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)

    def setUp(self):
        self.processes = []
        with self.lock:
            type(self).status = None
            type(self).learner = None

    def tearDown(self):
        for p in reversed(self.processes):
            stop(p)

    def start(self, args, log):
        out = open(os.path.join(self.home, log), "w")
        p = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        self.processes.append(p)
        return p

    def launch(self, run, log, *args):
        return self.start(["roslaunch", GRAPH, "results_dir:=" + os.path.join(self.home, "results"),
                           "run_name:=" + run] + list(args), log)

    def wait_for_step(self, step, timeout=300.0):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                s = self.status
            if s is not None and s.step >= step:
                return s.step
            time.sleep(0.05)
        self.fail("the run never reached step %d" % step)

    def agent_pid(self):
        """The process of /agent_node, from its own XML-RPC server."""
        uri = rosgraph.Master("/agent_restart_test").lookupNode("/agent_node")
        code, message, pid = xmlrpc.client.ServerProxy(uri).getPid("/agent_restart_test")
        self.assertEqual(code, 1, message)
        return int(pid)

    def check_result(self, folder):
        self.assertEqual(eval_rows(folder), eval_rows(self.reference))
        self.assertEqual(len(eval_rows(folder)), 4, "header and the three evaluations of a smoke run")
        for name in ("agent.ckpt", "replay.ckpt", "reward.ckpt"):
            self.assertEqual(read(os.path.join(folder, "checkpoint", name)),
                             read(os.path.join(self.reference, "checkpoint", name)), name + " differs")
        with self.lock:
            learner = self.learner
        self.assertIsNotNone(learner, "no /surf/learner_status seen")
        self.assertEqual(learner.labelled_feedback, 20)
        self.assertEqual((learner.labels_refused, learner.transitions_refused, learner.rounds_refused), (0, 0, 0),
                         "reward_node refused something: " + learner.last_refusal)

    def test_agent_killed_and_resumed_alone(self):
        folder = os.path.join(self.home, "results", "alone")
        launch = self.launch("alone", "alone.log", "required:=false")
        killed_at = self.wait_for_step(1700)
        os.kill(self.agent_pid(), signal.SIGKILL)
        time.sleep(1.0)
        self.assertTrue(os.path.exists(os.path.join(folder, "checkpoint", "experiment.ckpt")))
        agent = self.start(["rosrun", "surf_agent", "agent_node", "__name:=agent_node", "_resume:=" + folder],
                           "alone_resumed.log")
        self.assertEqual(agent.wait(300), 0, "the resumed agent failed (alone_resumed.log)")
        time.sleep(1.5)  # the learner's last status
        print("agent_restart: agent killed at step >= %d, resumed alone; the run equals the in-process one" % killed_at)
        self.check_result(folder)
        self.assertTrue(any(n.startswith("run.resumed-") for n in os.listdir(folder)), "no bag of the resumed part")

    def test_launch_terminated_and_resumed(self):
        folder = os.path.join(self.home, "results", "whole")
        launch = self.launch("whole", "whole.log")
        stopped_at = self.wait_for_step(1300)
        stop(launch, signal.SIGTERM, grace=60.0)
        with self.lock:
            type(self).learner = None
        resumed = self.launch("whole", "whole_resumed.log", "resume:=" + folder)
        self.assertEqual(resumed.wait(400), 0, "the resumed launch failed (whole_resumed.log)")
        print("agent_restart: launch stopped (SIGTERM) at step >= %d, resumed with resume:=; equal to in process" %
              stopped_at)
        self.check_result(folder)


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_integration_tests", "agent_restart", AgentRestart)
