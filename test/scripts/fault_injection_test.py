#!/usr/bin/python3
"""Fault injection (issue 19, items 1-2), on rostest's master. Every run is a smoke SURF experiment in fp32 (seed 5,
checkpoints every 500 steps and after each feedback round, transitions in batches of 100) through
test/launch/fault_injection_graph.launch, compared with the same run in one process.

- One run per node (sim_node, agent_node, reward_node, scripted_teacher): the node is SIGKILLed when the run reaches
  each of two seeded steps (one before round 0 at step 1000 and after the first checkpoint, one between the rounds) and a third time while round 1
  (step 2000) is open (the graph's teacher holds each round 1.5 s, so the round is seen open). reward_node, the teacher and sim_node are respawned by the launch (the agent puts a
  new sim_node into its last state); agent_node is restarted by this test with ~resume (as a user would with
  `rosrun surf_agent agent_node __name:=agent_node _resume:=<run>`), and continues from its checkpoint.
- One run whose whole launch gets SIGTERM at a seeded step, resumed with `experiment.launch resume:=<run>`.
- In the agent_node run, a second agent_node resuming the same folder while the restarted one runs stops at once
  on the folder's lock (exit 2, "... is in use by another process"), and the run still ends as the reference's.

Parameters: ~method (default surf; test/launch/fault_injection_ppe.test runs ppe, EXT through the graph) and
~faults (default all: sim_node agent_node reward_node scripted_teacher launch).

Per run: faults injected, the run completed, labels lost (20 expected), queries asked twice (distinct query ids
published on /surf/queries beyond the queries asked), budget overrun, and whether eval.csv and the agent, replay and
reward checkpoints equal the in-process run's byte for byte. The table is printed and written to
$ROS_HOME/fault_injection.md; every fault row must read 3 / yes / 0 / 0 / 0 / yes (the launch row 1 / ...)."""
import os
import random
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospy
from surf_msgs.msg import ExperimentStatus, QueryRound, RewardLearnerStatus
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # graph_test_util, beside this script
from graph_test_util import eval_rows, node_pid, read  # noqa: E402


HERE = os.path.dirname(os.path.realpath(__file__))
GRAPH = os.path.normpath(os.path.join(HERE, "..", "launch", "fault_injection_graph.launch"))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
BUDGET, STEPS = 20, 3000
NODES = {"sim_node": "/sim_node", "agent_node": "/agent_node", "reward_node": "/reward_node",
         "scripted_teacher": "/scripted_teacher"}
SEED = 19




def stop(process, sig=signal.SIGINT, grace=30.0):
    if process is None or process.poll() is not None:
        return
    os.killpg(process.pid, sig)
    try:
        process.wait(grace)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(10)


def fault_steps(name):
    """Two seeded steps (one in [550, 950): after the first checkpoint at step 500, which a killed agent needs to resume
    from, and before round 0 at step 1000; one in [1200, 1800): between the rounds) for the first two faults; the
    third hits while round 1 (step 2000) is open."""
    rng = random.Random("%d-%s" % (SEED, name))
    return [rng.randrange(550, 950, 10), rng.randrange(1200, 1800, 10)]


class FaultInjection(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_injection_test", anonymous=True)
        cls.lock = threading.Lock()
        cls.status, cls.learner, cls.query_ids = None, None, set()
        cls.armed, cls.killed_in_round = None, None

        def on_status(m):
            with cls.lock:
                cls.status = m

        def on_learner(m):
            with cls.lock:
                cls.learner = m
                cls.fire_if_round_open()

        def on_round(m):
            with cls.lock:
                cls.query_ids.update(q.query_id for q in m.queries)

        cls.subs = [rospy.Subscriber("/surf/status", ExperimentStatus, on_status, queue_size=100),
                    rospy.Subscriber("/surf/learner_status", RewardLearnerStatus, on_learner, queue_size=100),
                    rospy.Subscriber("/surf/queries", QueryRound, on_round, queue_size=100)]
        cls.home = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "fault_injection_%d" % os.getpid())
        shutil.rmtree(cls.home, ignore_errors=True)
        os.makedirs(cls.home)
        cls.reference = os.path.join(cls.home, "inprocess")
        cls.method = rospy.get_param("~method", "surf")
        cls.faults = rospy.get_param("~faults", "sim_node agent_node reward_node scripted_teacher launch").split()
        # The agent's files compared with the in-process run's (PPE's EXT also has its stream).
        cls.compared = ["agent.ckpt", "replay.ckpt", "reward.ckpt"] + (["behaviour.ckpt"] if cls.method == "ppe" else [])
        exe = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_run")
        subprocess.run([exe, "--preset", "smoke", "--method", cls.method, "--precision", "fp32", "--seed", "5",
                        "--commit", "test", "--set", "schedule.checkpoint_every=500", "--progress-every", "0",
                        "--out", cls.reference], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        cls.rows = []

    @classmethod
    def fire_if_round_open(cls):
        """The third fault (the lock held): kill the armed node at once if the latest learner status shows round 1
        open. Called from the status callback and right after arming: on a quiet machine round 1 can open while the
        test still waits for the node of the second fault to come back, and no further status may arrive before the
        round ends (CI of 2026-12-17)."""
        m = cls.learner
        if cls.armed is not None and m is not None and m.round_open and m.feedback_round == 1:
            os.kill(cls.armed, signal.SIGKILL)
            cls.killed_in_round, cls.armed = cls.armed, None

    @classmethod
    def tearDownClass(cls):
        header = ("| fault | faults injected | run completed | labels lost | queries asked twice | budget overrun | "
                  "equals in process |\n|---|---|---|---|---|---|---|\n")
        table = header + "".join("| %s | %s | %s | %s | %s | %s | %s |\n" % r for r in cls.rows)
        print("\nfault injection (smoke %s, fp32, seed 5):\n" % cls.method + table)
        name = "fault_injection.md" if cls.method == "surf" else "fault_injection_%s.md" % cls.method
        with open(os.path.join(os.environ.get("ROS_HOME", "/tmp"), name), "w") as f:
            f.write(table)

    def setUp(self):
        self.processes = []
        with self.lock:
            type(self).status, type(self).learner = None, None
            type(self).query_ids = set()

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
                           "run_name:=" + run, "method:=" + self.method] + list(args), log)

    def only(self, fault):
        if fault not in self.faults:
            self.skipTest("~faults does not list " + fault)

    def wait_for(self, predicate, what, timeout=300.0):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                status, learner = self.status, self.learner
            if predicate(status, learner):
                return status
            time.sleep(0.05)
        self.fail("timed out waiting for " + what)

    def pid(self, node):
        return node_pid("/fault_injection_test", node)

    def result_row(self, fault, injected, folder):
        completed = os.path.exists(os.path.join(folder, "summary.txt"))
        time.sleep(1.5)  # the learner's last status
        with self.lock:
            learner, ids = self.learner, set(self.query_ids)
        self.assertIsNotNone(learner, "no /surf/learner_status seen")
        equal = completed and eval_rows(folder) == eval_rows(self.reference) and all(
            read(os.path.join(folder, "checkpoint", n)) == read(os.path.join(self.reference, "checkpoint", n))
            for n in self.compared)
        row = (fault, injected, "yes" if completed else "no", BUDGET - learner.labelled_feedback,
               max(0, len(ids) - learner.total_feedback), max(0, learner.total_feedback - BUDGET),
               "yes" if equal else "no")
        type(self).rows.append(row)
        self.assertEqual(row[2:], ("yes", 0, 0, 0, "yes"), "%s: %s (refusals: %s)" % (fault, row, learner.last_refusal))
        self.assertEqual((learner.labels_refused, learner.transitions_refused, learner.rounds_refused), (0, 0, 0),
                         "reward_node refused something: " + learner.last_refusal)

    def restart_agent(self, folder, run, k):
        return self.start(["rosrun", "surf_agent", "agent_node", "__name:=agent_node", "_resume:=" + folder],
                          "%s_resumed_%d.log" % (run, k))

    def intruder_refuses(self, folder, run):
        """A second agent_node resuming the same run folder while the first runs stops at once on the folder's
        lock (surf/common/folder_lock.h), before any bag or checkpoint read; the run then ends as the reference's,
        so it disturbed nothing."""
        log = "%s_intruder.log" % run
        rospy.set_param("/agent_intruder", rospy.get_param("/agent_node"))  # the same settings under its own name
        intruder = self.start(["rosrun", "surf_agent", "agent_node", "__name:=agent_intruder", "_resume:=" + folder],
                              log)
        self.assertEqual(intruder.wait(60), 2, "a second agent on the run's folder did not stop")
        with open(os.path.join(self.home, log)) as f:
            self.assertIn("%s is in use by another process" % folder, f.read())
        self.assertFalse(any(n.startswith("run.resumed-") and n.endswith(".bag.active") for n in os.listdir(folder)))

    def wait_back(self, node, old):
        end = time.time() + 60
        while time.time() < end and self.pid(node) in (None, old):
            time.sleep(0.1)
        self.assertNotIn(self.pid(node), (None, old), node + " did not come back")

    def kill_node_three_times(self, name):
        self.only(name)
        run = name.replace("_", "-")
        folder = os.path.join(self.home, "results", run)
        self.launch(run, run + ".log", "required:=false")
        node = NODES[name]
        agent = None
        points = fault_steps(name)
        hit_steps = []
        for k, step in enumerate(points):
            hit_steps.append(self.wait_for(lambda s, _: s is not None and s.step >= step and not s.finished,
                                           "step %d" % step).step)
            old = self.pid(node)
            self.assertIsNotNone(old, node + " is not running")
            os.kill(old, signal.SIGKILL)
            if name == "agent_node":
                if agent is not None:
                    agent.wait(30)
                with self.lock:
                    type(self).status = None
                agent = self.restart_agent(folder, run, k)
            self.wait_back(node, old)
            if name == "agent_node" and k == 0:
                self.intruder_refuses(folder, run)
        old = self.pid(node)
        with self.lock:
            type(self).armed = old
            type(self).fire_if_round_open()
        self.wait_for(lambda s, _: self.killed_in_round is not None or (s is not None and s.step > 2000),
                      "round 1 to open")
        with self.lock:
            hit, type(self).armed, type(self).killed_in_round = self.killed_in_round, None, None
        self.assertIsNotNone(hit, "round 1 was over before it was seen open: the fault inside a round was not injected")
        # The first two faults must land where they are meant to (before round 0, between the rounds): the status
        # shows the step the run had reached when the node was killed.
        self.assertLess(hit_steps[0], 1000, "the first fault came after round 0 (at step %d)" % hit_steps[0])
        self.assertTrue(1000 < hit_steps[1] < 2000, "the second fault was not between the rounds (step %d)" % hit_steps[1])
        if name == "agent_node":
            agent.wait(30)
            agent = self.restart_agent(folder, run, len(points))
        self.wait_back(node, old)
        self.wait_for(lambda s, _: s is not None and s.finished, "the run's end", timeout=400)
        if agent is not None:
            self.assertEqual(agent.wait(60), 0, "the resumed agent failed")
        time.sleep(2.0)  # the summary is written after the final status
        self.result_row("%s SIGKILL at steps %d, %d and in round 1" % (name, hit_steps[0], hit_steps[1]), 3, folder)

    def test_1_sim_node(self):
        self.kill_node_three_times("sim_node")

    def test_2_agent_node(self):
        self.kill_node_three_times("agent_node")

    def test_3_reward_node(self):
        self.kill_node_three_times("reward_node")

    def test_4_scripted_teacher(self):
        self.kill_node_three_times("scripted_teacher")

    def test_5_launch_terminated_and_resumed(self):
        self.only("launch")
        folder = os.path.join(self.home, "results", "launch")
        launch = self.launch("launch", "launch.log")
        step = fault_steps("launch")[1]  # past round 0
        self.wait_for(lambda s, _: s is not None and s.step >= step, "step %d" % step)
        stop(launch, signal.SIGTERM, grace=60.0)
        with self.lock:
            type(self).status, type(self).learner = None, None
        resumed = self.launch("launch", "launch_resumed.log", "resume:=" + folder)
        self.assertEqual(resumed.wait(400), 0, "the resumed launch failed (launch_resumed.log)")
        self.result_row("whole launch SIGTERM at step %d, then resume:=" % step, 1, folder)
        self.assertTrue(any(n.startswith("run.resumed-") for n in os.listdir(folder)), "no bag of the resumed part")


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_integration_tests", "fault_injection", FaultInjection)
