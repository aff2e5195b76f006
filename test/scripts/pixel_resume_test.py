#!/usr/bin/python3
"""observation = pixels through the graph, with faults (docs/pixels.md, "Through the ROS graph"), on rostest's master:
test/launch/pixel_graph.launch runs DrQ-v2 (method sac) on sim_node's 32x32 frames for 1500 agent steps with
checkpoints every 500. agent_node is SIGKILLed past step 650 and restarted with ~resume (it goes back to its
checkpoint at 500); sim_node is SIGKILLed past step 1150 and respawned by the launch (the agent puts it back into
the state before the unanswered ~step_pixels call). The run must end with agent.ckpt, replay.ckpt,
replay.ckpt.frames0, pixel.ckpt and eval.csv (without wall times) of surf_run's run of the same settings, and its
bags (record_frames:=false) hold transitions but no frames.

The second case runs pixel SURF answered by an outside teacher (teacher:=external, pixel_teacher_node.py) and
SIGKILLs agent_node between its two sessions. The resumed agent gets the states of the episodes before the resume
back from its checkpoint (pixel_query_states.ckpt), so every segment of every session it asks carries states for
the GUI's clips, and the run still equals the in-process one byte for byte."""
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest

import rosbag
import rospy
from surf_msgs.msg import ExperimentStatus, QueryRound
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # graph_test_util, beside this script
from graph_test_util import eval_rows, node_pid, read  # noqa: E402


HERE = os.path.dirname(os.path.realpath(__file__))
GRAPH = os.path.normpath(os.path.join(HERE, "..", "launch", "pixel_graph.launch"))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
SETTINGS = ("steps=1500 schedule.seed_steps=100 schedule.eval_every=500 schedule.eval_episodes=1 "
            "schedule.checkpoint_every=500 pixels.size=32 pixels.filters=8 pixels.feature_dim=8 pixels.hidden=32 "
            "pixels.batch=16 pixels.shift_pad=2 pixels.replay_capacity=2000").split()
FILES = ["agent.ckpt", "replay.ckpt", "replay.ckpt.frames0", "pixel.ckpt"]
# graph_pixel_external's run: pixel SURF with sessions of 10 queries at agent steps 500 and 1000.
SURF_SETTINGS = ("steps=1500 schedule.seed_steps=500 schedule.unsup_steps=0 schedule.eval_every=500 "
                 "schedule.eval_episodes=1 schedule.checkpoint_every=500 feedback.budget=20 feedback.per_round=10 "
                 "feedback.interval=500 feedback.segment=20 pixels.size=32 pixels.filters=8 pixels.feature_dim=8 "
                 "pixels.hidden=32 pixels.batch=16 pixels.shift_pad=2 pixels.replay_capacity=2000 "
                 "reward.hidden=[16,16] reward.ensemble=2 reward.batch=8 reward.surf_update=2 "
                 "surf.unlabelled_ratio=2 surf.threshold=0.6").split()




class PixelResume(unittest.TestCase):
    def setUp(self):
        rospy.init_node("pixel_resume_test", anonymous=True)
        self.lock = threading.Lock()
        self.status = None
        self.sub = rospy.Subscriber("/surf/status", ExperimentStatus, self.on_status, queue_size=100)
        self.rounds = []  # (feedback_round, agent pid when received, segments without states, episodes asked)
        self.agent_pid = None
        self.query_sub = rospy.Subscriber("/surf/queries", QueryRound, self.on_round, queue_size=10)
        self.home = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "pixel_resume_%d" % os.getpid())
        shutil.rmtree(self.home, ignore_errors=True)
        os.makedirs(self.home)
        self.processes = []

    def tearDown(self):
        for p in reversed(self.processes):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT)
                try:
                    p.wait(30)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait(10)

    def on_status(self, m):
        with self.lock:
            self.status = m

    def on_round(self, m):
        segments = [s for q in m.queries for s in (q.first, q.second)]
        without = sum(1 for s in segments if len(s.states) != s.steps or len(s.obs) != s.steps * s.obs_dim)
        with self.lock:
            self.rounds.append((m.feedback_round, self.agent_pid, without, sorted({s.episode for s in segments})))

    def in_process(self, method, settings):
        reference = os.path.join(self.home, "inprocess")
        exe = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_run")
        args = [exe, "--preset", "smoke", "--method", method, "--observation", "pixels", "--precision", "fp32",
                "--seed", "5", "--commit", "test", "--progress-every", "0", "--out", reference]
        for s in settings:
            args += ["--set", s]
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        return reference

    def start(self, args, log):
        out = open(os.path.join(self.home, log), "w")
        p = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
        self.processes.append(p)
        return p

    def wait_for(self, predicate, what, timeout=200.0):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                s = self.status
            if s is not None and predicate(s):
                return s
            time.sleep(0.02)
        self.fail("timed out waiting for " + what)

    def pid(self, node):
        return node_pid("/pixel_resume_test", node)

    def test_agent_and_sim_killed_run_still_equals_in_process(self):
        reference = self.in_process("sac", SETTINGS)
        folder = os.path.join(self.home, "results", "run")
        self.start(["roslaunch", GRAPH, "results_dir:=" + os.path.join(self.home, "results"), "run_name:=run"],
                   "launch.log")
        agent_hit = self.wait_for(lambda s: s.step >= 650 and not s.finished, "step 650").step
        old = self.pid("/agent_node")
        self.assertIsNotNone(old)
        os.kill(old, signal.SIGKILL)
        with self.lock:
            self.status = None
        agent = self.start(["rosrun", "surf_agent", "agent_node", "__name:=agent_node", "_resume:=" + folder],
                           "resumed.log")
        sim_hit = self.wait_for(lambda s: s.step >= 1150 and not s.finished, "step 1150 of the resumed agent").step
        old_sim = self.pid("/sim_node")
        self.assertIsNotNone(old_sim)
        os.kill(old_sim, signal.SIGKILL)
        self.wait_for(lambda s: s.finished, "the run's end", timeout=300)
        self.assertEqual(agent.wait(60), 0, "the resumed agent failed")
        self.assertNotIn(self.pid("/sim_node"), (None, old_sim), "sim_node was not respawned")
        time.sleep(2.0)  # the summary is written after the final status
        self.assertTrue(os.path.exists(os.path.join(folder, "summary.txt")))
        with open(os.path.join(self.home, "resumed.log")) as f:
            log = f.read()
        self.assertIn("resuming sac at step 500", log)
        self.assertIn("is back (reconnect 1)", log, "the agent never saw sim_node die")
        self.assertEqual(eval_rows(folder), eval_rows(reference))
        for name in FILES:
            self.assertTrue(read(os.path.join(folder, "checkpoint", name)) ==
                            read(os.path.join(reference, "checkpoint", name)), name + " differs from in process")
        with rosbag.Bag(os.path.join(folder, "run.resumed-1.bag")) as bag:
            topics = bag.get_type_and_topic_info().topics
        self.assertNotIn("/surf/frames", topics, "record_frames:=false, yet frames were recorded")
        self.assertGreater(topics["/surf/transitions"].message_count, 900)
        print("pixel resume: agent killed at step %d, sim_node at step %d; the run equals the in-process one"
              % (agent_hit, sim_hit))

    def test_resumed_agent_sends_states_of_episodes_before_the_resume(self):
        reference = self.in_process("surf", SURF_SETTINGS)
        folder = os.path.join(self.home, "results", "run")
        self.start(["roslaunch", GRAPH, "results_dir:=" + os.path.join(self.home, "results"), "run_name:=run",
                    "method:=surf", "teacher:=external", "pixel_set:=" + " ".join(SURF_SETTINGS)], "launch.log")
        self.wait_for(lambda s: s.step >= 650 and not s.finished, "step 650 (after session 0)")
        old = self.pid("/agent_node")
        self.assertIsNotNone(old)
        os.kill(old, signal.SIGKILL)
        with self.lock:
            self.status = None
            self.agent_pid = "resumed"
        agent = self.start(["rosrun", "surf_agent", "agent_node", "__name:=agent_node", "_resume:=" + folder],
                           "resumed.log")
        self.wait_for(lambda s: s.finished, "the run's end", timeout=300)
        self.assertEqual(agent.wait(60), 0, "the resumed agent failed")
        time.sleep(2.0)
        with open(os.path.join(self.home, "resumed.log")) as f:
            log = f.read()
        resumed_at = re.search(r"resuming surf at step (\d+)", log)
        self.assertTrue(resumed_at and 500 <= int(resumed_at.group(1)) < 1000, "not resumed between the sessions")
        with self.lock:
            rounds = list(self.rounds)
        resumed = [r for r in rounds if r[1] == "resumed"]
        self.assertTrue(any(r[0] == 1 for r in resumed), "the resumed agent never asked session 1: %s" % rounds)
        for number, _, without, episodes in rounds:
            self.assertEqual(without, 0, "session %d: %d segments without states (episodes %s)"
                             % (number, without, episodes))
        # Session 1, asked by the resumed agent, draws from episodes that began before its resume (the checkpoint
        # right after session 0, step 501; episodes of 500 agent steps): without the saved log those had no states.
        before = [e for r in resumed if r[0] == 1 for e in r[3] if e == 0]
        self.assertTrue(before, "session 1 asked no segment of episode 0: the check would not bite (%s)" % resumed)
        self.assertIn("recent episodes are back from", log)
        self.assertEqual(eval_rows(folder), eval_rows(reference))
        for name in FILES:
            self.assertTrue(read(os.path.join(folder, "checkpoint", name)) ==
                            read(os.path.join(reference, "checkpoint", name)), name + " differs from in process")
        print("pixel resume with an outside teacher: sessions %s, every segment with states; equals in process"
              % [(r[0], r[1] or "first") for r in rounds])


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_integration_tests", "pixel_resume_test", PixelResume)
