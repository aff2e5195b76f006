#!/usr/bin/python3
"""The human teacher GUI end to end under Xvfb, against fake_learner.py and the simulator's render service.

The test starts its own Xvfb and runs the GUI as a child process, so it can kill it (SIGKILL, a crash) and
start it again. Keys go in through the GUI's ~test/key hook (QTest key clicks into the window: the same
keyPressEvent path as a keyboard), screenshots come from its ~save_screenshot topic (QWidget.grab()).
"""
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import numpy as np
import rospkg
import rospy
from PyQt5.QtGui import QImage
from std_msgs.msg import String
from surf_msgs.msg import PreferenceLabel
from surf_teacher.virtual_display import VirtualDisplay

GUI = "/human_teacher"
TEACHER_ID = "rostest-human"


def load_rgb(path):
    image = QImage(path)
    if image.isNull():
        raise AssertionError("cannot read %s" % path)
    image = image.convertToFormat(QImage.Format_RGB888)
    ptr = image.constBits()
    ptr.setsize(image.bytesPerLine() * image.height())
    rows = np.frombuffer(ptr, np.uint8).reshape(image.height(), image.bytesPerLine())
    return rows[:, :image.width() * 3].reshape(image.height(), image.width(), 3).astype(np.int16)




class HumanTeacherGuiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("human_teacher_gui_test")
        cls.tmp = tempfile.mkdtemp(prefix="surf_human_teacher_")
        rospy.set_param(GUI + "/teacher_id", TEACHER_ID)
        cls.xvfb = VirtualDisplay()
        cls.state, cls.stored, cls.screenshot = None, None, None
        rospy.Subscriber(GUI + "/state", String, lambda m: setattr(cls, "state", json.loads(m.data)))
        rospy.Subscriber("/fake_learner/stored", String, lambda m: setattr(cls, "stored", json.loads(m.data)))
        rospy.Subscriber(GUI + "/screenshot_saved", String, lambda m: setattr(cls, "screenshot", m.data))
        cls.keys = rospy.Publisher(GUI + "/test/key", String, queue_size=10)
        cls.shot = rospy.Publisher(GUI + "/save_screenshot", String, queue_size=10)
        cls.gui = None

    @classmethod
    def tearDownClass(cls):
        cls.stop_gui(signal.SIGTERM)
        cls.xvfb.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def setUp(self):
        self.journal = os.path.join(self.tmp, self.id().split(".")[-1], "human_labels.journal")
        rospy.set_param(GUI + "/journal_path", self.journal)
        for name in ("render_service", "submit_service"):
            rospy.set_param(GUI + "/" + name, rospy.get_param("~" + name))

    def tearDown(self):
        self.stop_gui(signal.SIGTERM)

    @classmethod
    def start_gui(cls):
        script = os.path.join(rospkg.RosPack().get_path("surf_teacher"), "scripts", "human_teacher")
        env = dict(os.environ, DISPLAY=cls.xvfb.display, XDG_RUNTIME_DIR=cls.tmp, QT_QPA_PLATFORM="xcb")
        cls.state = None
        cls.gui = subprocess.Popen(["/usr/bin/python3", script, "__name:=human_teacher"], env=env)

    @classmethod
    def stop_gui(cls, sig):
        if cls.gui is not None and cls.gui.poll() is None:
            cls.gui.send_signal(sig)
            cls.gui.wait(timeout=20)
        cls.gui = None

    def wait_for(self, what, predicate, timeout=60.0):
        end = time.time() + timeout
        while time.time() < end:
            if self.gui is not None and self.gui.poll() is not None:
                self.fail("the GUI exited (code %s) while waiting for %s" % (self.gui.returncode, what))
            try:
                if predicate():
                    return
            except (TypeError, KeyError):
                pass
            time.sleep(0.05)
        self.fail("timed out waiting for %s; last GUI state: %s" % (what, self.state))

    def press(self, key, then_query):
        self.keys.publish(String(data=key))
        self.wait_for("query %s after key %s" % (then_query, key),
                      lambda: self.state["query_id"] == then_query)

    def wait_showing(self, query_id):
        self.wait_for("query %d on screen" % query_id,
                      lambda: self.state["query_id"] == query_id and self.state["clips_shown"])

    def journal_records(self):
        with open(self.journal) as f:
            return [json.loads(line) for line in f if line.strip()]

    def test_errors_are_shown_not_swallowed(self):
        rospy.set_param(GUI + "/render_service", "/no_sim_node/render")
        rospy.set_param(GUI + "/submit_service", "/no_learner/submit_labels")
        rospy.set_param(GUI + "/hold_until_round_answered", False)
        try:
            self.start_gui()
            self.wait_for("the key hook subscriber", lambda: self.keys.get_num_connections() > 0)
            self.wait_for("a render error", lambda: "not available" in self.state["errors"]["render"])
            self.assertEqual(self.state["query_id"], 100)
            self.assertFalse(self.state["clips_shown"])
            self.press("1", 100)            # no preference without pictures...
            self.press("space", 101)        # ...but a skip is possible
            self.assertEqual(self.state["answered_total"], 1)
            self.wait_for("a learner error",
                          lambda: "learner not reachable" in self.state["errors"]["learner"])
            self.assertEqual(self.state["unacknowledged"], 1)   # kept, and resent
            self.assertEqual(self.stored["calls"], 0)
        finally:
            rospy.set_param(GUI + "/hold_until_round_answered", True)

    def test_labels_screenshot_and_restart(self):
        self.start_gui()
        self.wait_for("the key hook subscriber", lambda: self.keys.get_num_connections() > 0)
        self.wait_showing(100)
        self.assertEqual(self.state["budget_left"], "96")   # status: budget 100, 4 asked
        self.assertEqual(self.state["pending"], 4)

        # Screenshot: the window is not blank, the two clips are not blank and show different pictures.
        path = os.path.join(self.tmp, "window.png")
        self.shot.publish(String(data=path))
        self.wait_for("the screenshot", lambda: self.screenshot == path)
        window, first, second = (load_rgb(path), load_rgb(path[:-4] + "_first.png"),
                                 load_rgb(path[:-4] + "_second.png"))
        self.assertGreater(window.shape[0] * window.shape[1], 400 * 300)
        for name, image in (("window", window), ("first clip", first), ("second clip", second)):
            self.assertGreater(image.std(), 10.0, "%s screenshot is blank" % name)
        self.assertEqual(first.shape, second.shape)
        self.assertGreater(np.abs(first - second).mean(), 3.0, "the two clips look the same")
        if os.environ.get("SURF_HUMAN_TEACHER_SCREENSHOT"):   # docs: keep a copy
            shutil.copy(path, os.environ["SURF_HUMAN_TEACHER_SCREENSHOT"])

        # Playback controls: pause / play, speed within 0.25x .. 2x.
        self.keys.publish(String(data="p"))
        self.wait_for("paused", lambda: self.state["playing"] is False)
        self.keys.publish(String(data="p"))
        self.wait_for("playing", lambda: self.state["playing"] is True)
        for key, expected in (("bracketright", 1.5), ("bracketright", 2.0), ("bracketright", 2.0),
                              ("bracketleft", 1.5), ("bracketleft", 1.0), ("bracketleft", 0.5),
                              ("bracketleft", 0.25), ("bracketleft", 0.25), ("bracketright", 0.5),
                              ("bracketright", 1.0)):
            self.keys.publish(String(data=key))
            self.wait_for("speed %g" % expected, lambda: self.state["speed"] == expected)
            time.sleep(0.15)   # one refresh tick, so a key that changes nothing is seen as such

        # Two answers, journaled at once, not sent (the round is not complete).
        self.press("1", 101)
        self.wait_showing(101)
        self.press("Right", 102)
        answers = [r for r in self.journal_records() if r["type"] == "answer"]
        self.assertEqual([(r["query_id"], r["choice"]) for r in answers],
                         [(100, PreferenceLabel.FIRST), (101, PreferenceLabel.SECOND)])
        self.assertEqual(self.stored["calls"], 0)

        # A crash: the restarted GUI resumes at the first unanswered query and keeps both answers.
        self.stop_gui(signal.SIGKILL)
        self.start_gui()
        self.wait_showing(102)
        self.assertEqual(self.state["answered_total"], 2)
        self.assertEqual(self.state["pending"], 2)

        # Undo while the round is open, then answer again; the last answer completes the round.
        self.press("2", 103)
        self.press("BackSpace", 102)
        self.wait_showing(102)
        self.press("equal", 103)
        self.wait_showing(103)
        self.press("space", None)

        # Sent after the grace period; the first response is lost on purpose, so this needs a resend.
        self.wait_for("4 stored labels", lambda: len(self.stored["labels"]) == 4, timeout=30.0)
        self.wait_for("all acknowledged", lambda: self.state["acknowledged"] == 4, timeout=30.0)
        self.assertGreaterEqual(self.stored["calls"], 2)
        labels = {x["query_id"]: x for x in self.stored["labels"]}
        self.assertEqual({q: x["choice"] for q, x in labels.items()},
                         {100: PreferenceLabel.FIRST, 101: PreferenceLabel.SECOND,
                          102: PreferenceLabel.EQUAL, 103: PreferenceLabel.SKIP})
        for x in labels.values():
            self.assertEqual(x["teacher_kind"], PreferenceLabel.TEACHER_HUMAN)
            self.assertEqual(x["teacher_id"], TEACHER_ID)
            self.assertEqual(x["feedback_round"], 0)
            self.assertGreater(x["shown"], 0.0)
            self.assertLessEqual(x["shown"], x["answered"])
        # The delivery thread marks the labels acknowledged before the GUI thread handles its report and clears
        # the lost response's error, so a state between the two can show both: the error must clear, soon.
        self.wait_for("the learner error to clear", lambda: self.state["errors"] == {}, timeout=10.0)

        # A second restart: everything is acknowledged in the journal, so nothing is asked or sent again.
        calls = self.stored["calls"]
        self.stop_gui(signal.SIGKILL)
        self.start_gui()
        self.wait_for("the restarted GUI",
                      lambda: self.state["acknowledged"] == 4 and self.state["query_id"] is None)
        time.sleep(2.0)
        self.assertEqual(self.stored["calls"], calls)
        kinds = [r["type"] for r in self.journal_records()]
        self.assertEqual(kinds.count("answer"), 5)   # 4 labels + the undone one
        self.assertEqual(kinds.count("undo"), 1)


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_teacher", "human_teacher_gui", HumanTeacherGuiTest)
