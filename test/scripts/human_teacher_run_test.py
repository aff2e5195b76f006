#!/usr/bin/python3
"""teacher:=human end to end: a SURF run through the real graph answered by the real GUI (surf_teacher/human_teacher)
under its own Xvfb, with key presses through the GUI's test hook. Used by graph_human_teacher (a state run: the
queries come from reward_node) and graph_pixel_human (a pixel run: they come from agent_node). The run must end
with every query answered by the GUI (teacher kind HUMAN, its id), no true reward and the simulator state of every
step in each query (so the clips render), the GUI's journal and the run's reward.ckpt in the run folder.
Parameters: ~run_folder, ~labels (20), ~timeout (300 s)."""
import json
import os
import subprocess
import tempfile
import threading
import time
import unittest

import rospkg
import rospy
import rostest
from std_msgs.msg import String
from surf_msgs.msg import ExperimentStatus, PreferenceLabel, QueryRound
from surf_teacher.virtual_display import VirtualDisplay




class HumanTeacherRun(unittest.TestCase):
    def test_gui_answers_a_whole_run(self):
        lock = threading.Lock()
        seen = {"finished": False, "labels": [], "rewards_in_queries": 0, "without_states": 0, "queries": 0,
                "clips_shown": 0, "render_errors": []}

        def on_status(m):
            with lock:
                seen["finished"] |= m.finished

        def on_label(m):
            with lock:
                seen["labels"].append(m)

        def on_round(m):
            with lock:
                seen["rewards_in_queries"] += sum(len(q.first.true_reward) + len(q.second.true_reward)
                                                  for q in m.queries)
                seen["queries"] += len(m.queries)
                seen["without_states"] += sum(len(s.states) != s.steps or not s.states[0].qpos
                                              for q in m.queries for s in (q.first, q.second))

        def on_gui_state(m):  # the GUI's own account: were clips rendered and shown?
            state = json.loads(m.data)
            with lock:
                seen["clips_shown"] += 1 if state.get("clips_shown") else 0
                if "render" in state.get("errors", {}):
                    seen["render_errors"].append(state["errors"]["render"])

        rospy.Subscriber("/surf/status", ExperimentStatus, on_status, queue_size=10)
        rospy.Subscriber("/human_teacher/state", String, on_gui_state, queue_size=100)
        rospy.Subscriber("/surf/labels", PreferenceLabel, on_label, queue_size=100)
        rospy.Subscriber("/surf/queries", QueryRound, on_round, queue_size=10)
        keys = rospy.Publisher("/human_teacher/test/key", String, queue_size=10)

        xvfb = VirtualDisplay()
        tmp = tempfile.mkdtemp(prefix="surf_human_run_")
        script = os.path.join(rospkg.RosPack().get_path("surf_teacher"), "scripts", "human_teacher")
        env = dict(os.environ, DISPLAY=xvfb.display, XDG_RUNTIME_DIR=tmp, QT_QPA_PLATFORM="xcb")
        gui = subprocess.Popen(["/usr/bin/python3", script, "__name:=human_teacher"], env=env)
        try:
            deadline = time.time() + rospy.get_param("~timeout", 300.0)
            presses = 0
            while time.time() < deadline:
                with lock:
                    if seen["finished"]:
                        break
                self.assertIsNone(gui.poll(), "the GUI died")
                keys.publish(String("1" if presses % 3 else "Right"))  # mostly FIRST, sometimes SECOND
                presses += 1
                time.sleep(0.5)
            time.sleep(1.0)
        finally:
            gui.terminate()
            gui.wait(timeout=20)
            xvfb.stop()
        with lock:
            self.assertTrue(seen["finished"], "the run did not finish")
            labels = list(seen["labels"])
            self.assertEqual(seen["rewards_in_queries"], 0, "a human teacher must not get true rewards")
            self.assertGreater(seen["queries"], 0)
            self.assertEqual(seen["without_states"], 0, "segments without a simulator state per step")
            self.assertGreater(seen["clips_shown"], 0, "the GUI never showed a query's clips")
            self.assertEqual(seen["render_errors"], [], "the GUI could not render")
        expected = rospy.get_param("~labels", 20)
        self.assertEqual(len(labels), expected)
        for m in labels:
            self.assertEqual(m.teacher_kind, PreferenceLabel.TEACHER_HUMAN)
            self.assertEqual(m.teacher_id, "tester")
            self.assertIn(m.choice, (PreferenceLabel.FIRST, PreferenceLabel.SECOND))
            self.assertLessEqual(m.shown_stamp, m.answered_stamp)
        folder = rospy.get_param("~run_folder")
        with open(os.path.join(folder, "human_labels.journal")) as f:
            answers = [json.loads(line) for line in f if '"answer"' in line]
        self.assertGreaterEqual(len({a["query_id"] for a in answers}), expected)
        self.assertTrue(os.path.exists(os.path.join(folder, "checkpoint", "reward.ckpt")), "no reward.ckpt")


if __name__ == "__main__":
    rospy.init_node("human_teacher_run_test")
    rostest.rosrun("surf_integration_tests", "human_teacher_run", HumanTeacherRun)
