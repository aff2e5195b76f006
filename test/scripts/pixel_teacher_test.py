#!/usr/bin/python3
"""A pixel run (SURF-pixel, tiny) answered by this script as an outside teacher through agent_node's
/surf/submit_labels. First it tries what reward_node refuses (an unknown query id, a wrong round, an undefined
choice, a different answer to a stored label): agent_node must refuse each with the reason and count it on
/surf/learner_status, and acknowledge a resend of a stored answer. Then it answers every query with the OPPOSITE of
the perfect teacher (from the true rewards this test lets agent_node send) and one query of session 0 with EQUAL.
The run must end with feedback.csv saying 9 + 10 labels of 20 asked, agreement 0 with the true-return order, and a
reward.ckpt unlike the in-process run's (the perfect teacher's): the labels from the graph are the ones trained on."""
import csv
import os
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
from surf_msgs.msg import ExperimentStatus, PreferenceLabel, QueryRound, RewardLearnerStatus
from surf_msgs.srv import SubmitLabels

import importlib.util

HERE = os.path.dirname(os.path.realpath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
_spec = importlib.util.spec_from_file_location("pixel_teacher_node", os.path.join(HERE, "pixel_teacher_node.py"))
pixel_teacher_node = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pixel_teacher_node)
sys.path.insert(0, HERE)  # graph_test_util, beside this script
from graph_test_util import external_label  # noqa: E402




def label(query_id, round_, choice):
    return external_label(query_id, round_, choice, "pixel-opposite")

class PixelOppositeTeacher(unittest.TestCase):
    def test_opposite_answers_train_the_pixel_model_and_bad_input_is_refused(self):
        lock = threading.Lock()
        state = {"rounds": [], "finished": False, "status": None}

        def on_round(m):
            with lock:
                state["rounds"].append(m)

        def on_status(m):
            with lock:
                state["finished"] |= m.finished

        def on_learner(m):
            with lock:
                state["status"] = m

        rospy.Subscriber("/surf/queries", QueryRound, on_round, queue_size=10)
        rospy.Subscriber("/surf/status", ExperimentStatus, on_status, queue_size=10)
        rospy.Subscriber("/surf/learner_status", RewardLearnerStatus, on_learner, queue_size=10)
        rospy.wait_for_service("/surf/submit_labels", timeout=120)
        submit = rospy.ServiceProxy("/surf/submit_labels", SubmitLabels)

        def opposite(q):
            return pixel_teacher_node.choice(q, "opposite")

        answered = set()
        deadline = time.time() + 400
        while time.time() < deadline:
            with lock:
                if state["finished"]:
                    break
                todo = [r for r in state["rounds"] if r.feedback_round not in answered]
            for r in todo:
                qs = r.queries
                self.assertEqual(len(qs), 10)
                if r.feedback_round == 0:
                    self.assertEqual([q.query_id for q in qs], list(range(1, 11)))
                    q = qs[0]
                    bad = [label(999, 0, PreferenceLabel.FIRST), label(q.query_id, 1, PreferenceLabel.FIRST),
                           label(q.query_id, 0, 7)]
                    res = submit(bad)
                    self.assertEqual(list(res.refused_query_ids), [999, q.query_id, q.query_id])
                    self.assertIn("unknown query id 999", res.refused_reasons[0])
                    self.assertIn("belongs to round 0, not 1", res.refused_reasons[1])
                    self.assertIn("choice", res.refused_reasons[2])
                    first = label(q.query_id, 0, opposite(q))
                    self.assertEqual(list(submit([first]).accepted_query_ids), [q.query_id])
                    self.assertEqual(list(submit([first]).accepted_query_ids), [q.query_id], "a resend is accepted")
                    other = label(q.query_id, 0, PreferenceLabel.SECOND if first.choice == PreferenceLabel.FIRST
                                  else PreferenceLabel.FIRST)
                    res = submit([other])
                    self.assertIn("different stored answer", res.refused_reasons[0])
                    rest = [label(q.query_id, 0, PreferenceLabel.EQUAL if q is qs[1] else opposite(q))
                            for q in qs[1:]]
                else:
                    self.assertEqual([q.query_id for q in qs], list(range(11, 21)))
                    rest = [label(q.query_id, r.feedback_round, opposite(q)) for q in qs]
                res = submit(rest)
                self.assertEqual(len(res.accepted_query_ids), len(rest), list(res.refused_reasons))
                answered.add(r.feedback_round)
            time.sleep(0.1)
        with lock:
            self.assertTrue(state["finished"], "the run did not finish")
            status = state["status"]
        self.assertIsNotNone(status)
        self.assertEqual(status.labels_refused, 4)
        self.assertIn("different stored answer", status.last_refusal)
        self.assertEqual(status.total_feedback, 20)
        self.assertEqual(status.labelled_feedback, 19)
        self.assertFalse(status.round_open)

        folder = rospy.get_param("~run_folder")
        with open(os.path.join(folder, "feedback.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([(r["asked"], r["labelled"]) for r in rows], [("10", "9"), ("10", "10")])
        for r in rows:
            self.assertEqual(float(r["teacher_agreement"]), 0.0, r)
        # The same run in process (the perfect teacher) trains another reward model.
        reference = folder + "_inprocess"
        surf_run = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_run")
        subprocess.run([surf_run] + rospy.get_param("~inprocess_args").split() +
                       ["--out", reference, "--progress-every", "0"], check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(folder, "checkpoint", "reward.ckpt"), "rb") as a, \
                open(os.path.join(reference, "checkpoint", "reward.ckpt"), "rb") as b:
            self.assertNotEqual(a.read(), b.read(), "the opposite teacher's model equals the perfect teacher's")


if __name__ == "__main__":
    rospy.init_node("pixel_teacher_test")
    rostest.rosrun("surf_integration_tests", "pixel_teacher_test", PixelOppositeTeacher)
