#!/usr/bin/python3
"""teacher:=human end to end: a smoke run through the real graph answered by the real GUI (surf_teacher/human_teacher)
under its own Xvfb, with key presses through the GUI's test hook. Used by graph_human_teacher / _qpa / _ppe / _mw
(state runs: the queries come from reward_node) and graph_pixel_human (a pixel run: they come from agent_node).
The run must end with every query answered by the GUI (teacher kind HUMAN, its id), no true reward and the
simulator state of every step in each query (so the clips render), the GUI's journal and the run's reward.ckpt in
the run folder. Parameters: ~run_folder, ~labels (20), ~timeout (300 s); optional checks: ~pool > 0, every query's
segments come from the latest `pool` complete episodes at its round's step (feedback.csv); ~screenshot, the GUI
saved at the first query shows two clips of a lit, non-uniform scene."""
import csv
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


def image_spread(path):
    """(mean, std) of a PNG's grey levels (0..255), read with Qt (the GUI's own toolkit: no other image library)."""
    from PyQt5.QtGui import QImage
    image = QImage(path)
    if image.isNull():
        raise AssertionError("unreadable image " + path)
    grey = image.convertToFormat(QImage.Format_Grayscale8)
    values = [grey.pixelColor(x, y).value() for y in range(0, grey.height(), 2) for x in range(0, grey.width(), 2)]
    mean = sum(values) / len(values)
    return mean, (sum((v - mean) ** 2 for v in values) / len(values)) ** 0.5


class HumanTeacherRun(unittest.TestCase):
    def test_gui_answers_a_whole_run(self):
        lock = threading.Lock()
        seen = {"finished": False, "labels": [], "rewards_in_queries": 0, "without_states": 0, "queries": 0,
                "clips_shown": 0, "render_errors": [], "rounds": {}, "screenshot": None}
        want_screenshot = bool(rospy.get_param("~screenshot", False))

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
                seen["episode_steps"] = m.episode_length
                seen["rounds"][m.feedback_round] = sorted({s.episode for q in m.queries for s in (q.first, q.second)})

        def on_screenshot(m):
            with lock:
                seen["screenshot"] = m.data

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
        rospy.Subscriber("/human_teacher/screenshot_saved", String, on_screenshot, queue_size=10)
        shoot = rospy.Publisher("/human_teacher/save_screenshot", String, queue_size=10)
        shot = os.path.join(rospy.get_param("~run_folder"), "gui_first_query.png")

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
                if want_screenshot and seen["screenshot"] is None:  # before any key: the first query's clips
                    with lock:
                        asked = bool(seen["rounds"])
                    if asked:
                        time.sleep(3.0)  # the clips render and play
                        shoot.publish(String(shot))
                        for _ in range(40):
                            with lock:
                                if seen["screenshot"] is not None:
                                    break
                            time.sleep(0.25)
                    else:
                        time.sleep(0.5)
                        continue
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

        pool = int(rospy.get_param("~pool", 0))
        if pool > 0:
            with open(os.path.join(folder, "feedback.csv")) as f:
                steps = {int(r["round"]): int(r["step"]) for r in csv.DictReader(f)}
            with lock:
                rounds = dict(seen["rounds"])
                episode_steps = seen["episode_steps"]
            self.assertEqual(sorted(rounds), sorted(steps))
            for r, episodes in rounds.items():
                complete = steps[r] // episode_steps
                self.assertGreaterEqual(min(episodes), complete - pool,
                                        "round %d (step %d) asked episodes %s; the pool is the latest %d of %d"
                                        % (r, steps[r], episodes, pool, complete))
        if want_screenshot:
            with lock:
                saved = seen["screenshot"]
            self.assertEqual(saved, shot, "the GUI did not save its screenshot: %s" % saved)
            for clip in ("_first", "_second"):
                mean, std = image_spread(shot[:-4] + clip + ".png")
                self.assertTrue(20 < mean < 235 and std > 8,
                                "the %s clip looks blank: grey mean %.1f, std %.1f" % (clip[1:], mean, std))


if __name__ == "__main__":
    rospy.init_node("human_teacher_run_test")
    rostest.rosrun("surf_integration_tests", "human_teacher_run", HumanTeacherRun)
