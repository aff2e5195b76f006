#!/usr/bin/python3
"""teacher:=external: this script is the teacher. It answers every query through /surf/submit_labels with a rule
of its own (FIRST for even query ids, SECOND for odd), and first tries malformed input on every interface of the
reward node: an unknown query id, an undefined choice, a wrong round, a different answer to a stored label, a
malformed transition and a feedback round at a wrong step. Each must be refused and counted on
/surf/learner_status, and the run must still end with exactly the script's labels stored."""
import math
import os
import sys
import threading
import unittest

import rospy
import rostest
from surf_msgs.msg import ExperimentStatus, PreferenceLabel, QueryRound, RewardLearnerStatus, Transition
from surf_msgs.srv import AddTransitions, RunFeedbackRound, SubmitLabels
sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # graph_test_util, beside this script
from graph_test_util import external_label  # noqa: E402



def rule(query_id):
    return PreferenceLabel.FIRST if query_id % 2 == 0 else PreferenceLabel.SECOND




def label(query_id, round_, choice):
    return external_label(query_id, round_, choice, "test-script")

class ExternalTeacher(unittest.TestCase):
    def test_answers_every_query_and_bad_input_is_refused(self):
        lock = threading.Lock()
        state = {"finished": False, "labels": [], "status": None, "rounds": []}

        def on_round(msg):
            with lock:
                state["rounds"].append(msg)

        def on_label(msg):
            with lock:
                state["labels"].append(msg)

        def on_status(msg):
            with lock:
                state["finished"] = state["finished"] or msg.finished

        def on_learner(msg):
            with lock:
                state["status"] = msg

        rospy.Subscriber("/surf/queries", QueryRound, on_round, queue_size=10)
        rospy.Subscriber("/surf/labels", PreferenceLabel, on_label, queue_size=1000)
        rospy.Subscriber("/surf/status", ExperimentStatus, on_status, queue_size=10)
        rospy.Subscriber("/surf/learner_status", RewardLearnerStatus, on_learner, queue_size=10)
        rospy.wait_for_service("/surf/submit_labels", timeout=120)
        submit = rospy.ServiceProxy("/surf/submit_labels", SubmitLabels)

        # A malformed transition and a round at a step the learner has not reached: refused, nothing stored.
        add = rospy.ServiceProxy("/surf/add_transitions", AddTransitions)
        bad = Transition(step=0, obs=[0.0] * 3, next_obs=[0.0] * 3, action=[0.0] * 6)
        self.assertFalse(add(transitions=[bad]).ok)
        nan = Transition(step=0, obs=[math.nan] * 24, next_obs=[0.0] * 24, action=[0.0] * 6)
        self.assertFalse(add(transitions=[nan]).ok)
        round_call = rospy.ServiceProxy("/surf/feedback_round", RunFeedbackRound)
        self.assertFalse(round_call(step=123456789, max_queries=1, recent_true_returns=[], wait=True).ok)

        answered = set()
        refused_expected = 0
        deadline = rospy.Time.now() + rospy.Duration(400)
        while not rospy.is_shutdown() and rospy.Time.now() < deadline:
            with lock:
                rounds = list(state["rounds"])
                finished = state["finished"]
            if finished:
                break
            for r in rounds:
                todo = [q for q in r.queries if q.query_id not in answered]
                if not todo:
                    continue
                for q in todo:  # a human / external teacher gets no true rewards
                    self.assertEqual(len(q.first.true_reward), 0)
                    self.assertEqual(len(q.first.states), q.first.steps)
                q = todo[0]
                res = submit(labels=[label(10 ** 9, r.feedback_round, PreferenceLabel.FIRST),  # unknown id
                                     label(q.query_id, r.feedback_round, 9),                   # undefined choice
                                     label(q.query_id, r.feedback_round + 1, rule(q.query_id))])  # wrong round
                self.assertEqual(len(res.accepted_query_ids), 0)
                self.assertEqual(len(res.refused_query_ids), 3)
                refused_expected += 3
                # The real answers (the last one twice: a resend is acknowledged again) ...
                labels = [label(x.query_id, r.feedback_round, rule(x.query_id)) for x in todo]
                first = submit(labels=labels[:1])
                self.assertEqual(list(first.accepted_query_ids), [todo[0].query_id])
                # ... a different answer to a stored label is refused ...
                other = PreferenceLabel.SECOND if rule(q.query_id) == PreferenceLabel.FIRST else PreferenceLabel.FIRST
                res = submit(labels=[label(q.query_id, r.feedback_round, other)])
                self.assertEqual(list(res.refused_query_ids), [q.query_id])
                refused_expected += 1
                res = submit(labels=labels + labels[-1:])
                self.assertEqual(len(res.refused_query_ids), 0, res.refused_reasons)
                answered.update(x.query_id for x in todo)
            rospy.sleep(0.05)

        rospy.sleep(1.5)  # the last learner status
        with lock:
            self.assertTrue(state["finished"], "the run did not finish")
            stored = state["labels"]
            status = state["status"]
        self.assertEqual(len(stored), 20)
        self.assertEqual(len(answered), 20)
        for m in stored:
            self.assertEqual(m.choice, rule(m.query_id))
            self.assertEqual(m.teacher_kind, PreferenceLabel.TEACHER_EXTERNAL)
            self.assertEqual(m.teacher_id, "test-script")
        self.assertEqual(status.labels_refused, refused_expected)
        self.assertEqual(status.transitions_refused, 2)
        self.assertEqual(status.rounds_refused, 1)
        self.assertEqual(status.labelled_feedback, 20)
        self.assertEqual(status.pending_queries, 0)


if __name__ == "__main__":
    rospy.init_node("external_teacher_test")
    rostest.rosrun("surf_integration_tests", "external_teacher", ExternalTeacher)
