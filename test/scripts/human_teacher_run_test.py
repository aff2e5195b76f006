#!/usr/bin/python3
"""teacher:=human end to end: a smoke run through the real graph (agent_node, sim_node, reward_node) answered by the
real GUI (surf_teacher/human_teacher) under its own Xvfb, with key presses through the GUI's test hook.
The run must end with every query answered by the GUI (teacher kind HUMAN, its id), no true reward in the
queries, and the GUI's journal in the run folder. Optional checks (test params): `pool` > 0, every query's
segments come from the latest `pool` complete episodes at its round's step (feedback.csv); `screenshot`, the GUI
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
        seen = {"finished": False, "labels": [], "rewards_in_queries": 0, "rounds": {}, "screenshot": None}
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
                seen["episode_steps"] = m.episode_length
                seen["rounds"][m.feedback_round] = sorted({s.episode for q in m.queries for s in (q.first, q.second)})

        def on_screenshot(m):
            with lock:
                seen["screenshot"] = m.data

        rospy.Subscriber("/surf/status", ExperimentStatus, on_status, queue_size=10)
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
            deadline = time.time() + 300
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
        self.assertEqual(len(labels), 20)
        for m in labels:
            self.assertEqual(m.teacher_kind, PreferenceLabel.TEACHER_HUMAN)
            self.assertEqual(m.teacher_id, "tester")
            self.assertIn(m.choice, (PreferenceLabel.FIRST, PreferenceLabel.SECOND))
            self.assertLessEqual(m.shown_stamp, m.answered_stamp)
        folder = rospy.get_param("~run_folder")
        with open(os.path.join(folder, "human_labels.journal")) as f:
            answers = [json.loads(line) for line in f if '"answer"' in line]
        self.assertGreaterEqual(len({a["query_id"] for a in answers}), 20)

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
