#!/usr/bin/python3
"""teacher:=human on replay: a SURF smoke run recorded in one process (experiment.launch graph:=false) is
replayed with `roslaunch replay.launch teacher:=human`. The launch's sim_node renders the bag's simulator states,
the real GUI (under this test's Xvfb, keys through its test hook) answers every query, and the replay ends
complete with models trained on those answers: 20 labels of the HUMAN kind with the given teacher id, no true
reward in any query, the GUI's journal in the output folder."""
import json
import os
import re
import subprocess
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from std_msgs.msg import String
from surf_msgs.msg import PreferenceLabel, QueryRound
from surf_teacher.virtual_display import VirtualDisplay


def run(command, log):
    with open(log, "w") as f:
        return subprocess.call(command, stdout=f, stderr=subprocess.STDOUT)


def complaints(log, lines=8):
    """The last warnings and errors of a launch's log, without colour codes: what a failure message should show."""
    with open(log, errors="replace") as f:
        text = re.sub(r"\x1b\[[0-9;]*m|\x1b\][^\x07]*\x07", "", f.read())
    found = [l.strip() for l in text.splitlines() if re.search(r"WARN|ERROR|FATAL|Traceback|Error:|died", l)]
    return " | ".join(found[-lines:]) or "(no warnings or errors in %s)" % log


def gui_died(log):
    with open(log, errors="replace") as f:
        return any("human_teacher" in l and "has died" in l for l in f)


class ReplayWithHumanTeacher(unittest.TestCase):
    def test_gui_labels_a_replayed_run(self):
        folder = rospy.get_param("~folder")
        os.makedirs(folder, exist_ok=True)
        record = ["roslaunch", rospy.get_param("~experiment_launch"), "graph:=false", "preset:=smoke",
                  "method:=surf", "precision:=fp32", "seed:=6", "commit:=test", "results_dir:=" + folder,
                  "run_name:=recorded"]
        self.assertEqual(run(record, os.path.join(folder, "recorded.log")), 0, " ".join(record))
        bag = os.path.join(folder, "recorded", "run.bag")
        self.assertTrue(os.path.exists(bag))

        lock = threading.Lock()
        seen = {"labels": [], "rewards_in_queries": 0, "queries": 0}

        def on_label(m):
            with lock:
                seen["labels"].append(m)

        def on_round(m):
            with lock:
                seen["queries"] += len(m.queries)
                seen["rewards_in_queries"] += sum(len(q.first.true_reward) + len(q.second.true_reward)
                                                  for q in m.queries)

        rospy.Subscriber("/surf/labels", PreferenceLabel, on_label, queue_size=100)
        rospy.Subscriber("/surf/queries", QueryRound, on_round, queue_size=10)
        keys = rospy.Publisher("/human_teacher/test/key", String, queue_size=10)

        out = os.path.join(folder, "replay")
        xvfb = VirtualDisplay()
        tmp = tempfile.mkdtemp(prefix="surf_replay_human_")
        env = dict(os.environ, DISPLAY=xvfb.display, XDG_RUNTIME_DIR=tmp, QT_QPA_PLATFORM="xcb")
        command = ["roslaunch", rospy.get_param("~replay_launch"), "bag:=" + bag, "out:=" + out, "teacher:=human",
                   "teacher_id:=tester", "gui_test_hooks:=true"]
        with open(os.path.join(folder, "replay.log"), "w") as log:
            replay = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            deadline = time.time() + 300
            presses = 0
            while time.time() < deadline and replay.poll() is None:
                if presses % 10 == 0 and gui_died(os.path.join(folder, "replay.log")):
                    break  # nothing will answer: fail now, with the log's complaints
                keys.publish(String("Right" if presses % 3 else "1"))  # mostly SECOND, sometimes FIRST
                presses += 1
                time.sleep(0.5)
        finally:
            if replay.poll() is None:
                replay.terminate()
            replay.wait(timeout=30)
            xvfb.stop()

        with open(os.path.join(out, "replay.json")) as f:
            result = json.load(f)
        self.assertEqual(result["outcome"], "complete", "%s: %s; replay.log: %s" % (
            result["outcome"], result["error"], complaints(os.path.join(folder, "replay.log"))))
        self.assertEqual(result["steps_replayed"], 3000)
        self.assertTrue(os.path.exists(os.path.join(out, "checkpoint", "reward.ckpt")))
        with lock:
            labels = list(seen["labels"])
            self.assertEqual(seen["rewards_in_queries"], 0, "a human teacher must not get true rewards")
            self.assertEqual(seen["queries"], 20)
        self.assertEqual(len(labels), 20)
        for m in labels:
            self.assertEqual(m.teacher_kind, PreferenceLabel.TEACHER_HUMAN)
            self.assertEqual(m.teacher_id, "tester")
            self.assertIn(m.choice, (PreferenceLabel.FIRST, PreferenceLabel.SECOND))
        with open(os.path.join(out, "human_labels.journal")) as f:
            answers = [json.loads(line) for line in f if '"answer"' in line]
        self.assertGreaterEqual(len({a["query_id"] for a in answers}), 20)


if __name__ == "__main__":
    rospy.init_node("replay_human_test")
    rostest.rosrun("surf_integration_tests", "replay_human", ReplayWithHumanTeacher)
