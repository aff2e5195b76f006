#!/usr/bin/python3
"""Test stand-in for the reward learner, with the SubmitLabels contract's semantics.

Publishes the fixture QueryRound (latched) on /surf/queries and a RewardLearnerStatus on /surf/learner_status,
serves /surf/submit_labels (unknown id or a different answer to a stored label: refused with a reason; the
same answer again: accepted as a duplicate), and publishes everything it stored as JSON on ~stored (latched).
~lose_first_responses: that many calls store their labels and then fail, as if the answer got lost.
"""
import json
import threading

import rospy
from std_msgs.msg import String
from surf_msgs.msg import QueryRound, RewardLearnerStatus
from surf_msgs.srv import SubmitLabels, SubmitLabelsResponse


def main():
    rospy.init_node("fake_learner")
    with open(rospy.get_param("~fixture"), "rb") as f:
        round_msg = QueryRound().deserialize(f.read())
    lose = [int(rospy.get_param("~lose_first_responses"))]
    budget = int(rospy.get_param("~budget"))
    round_msg.header.stamp = rospy.Time.now()
    ids = {q.query_id for q in round_msg.queries}
    stored, calls, lock = {}, [0], threading.Lock()
    stored_pub = rospy.Publisher("~stored", String, queue_size=10, latch=True)
    status_pub = rospy.Publisher("/surf/learner_status", RewardLearnerStatus, queue_size=10, latch=True)
    rospy.Publisher("/surf/queries", QueryRound, queue_size=1, latch=True).publish(round_msg)

    def status():
        with lock:
            pending = len(ids - set(stored))
            s = RewardLearnerStatus(feedback_round=round_msg.feedback_round + (0 if pending else 1),
                                    round_open=pending > 0, pending_queries=pending, total_feedback=len(ids),
                                    labelled_feedback=sum(1 for x in stored.values() if x["choice"] != 3),
                                    budget=budget, labels_accepted=len(stored))
        s.header.stamp = rospy.Time.now()
        status_pub.publish(s)

    def submit(req):
        res = SubmitLabelsResponse()
        with lock:
            calls[0] += 1
            for label in req.labels:
                q = label.query_id
                if q not in ids:
                    reason = "unknown query id %d" % q
                elif q in stored and stored[q]["choice"] != label.choice:
                    reason = "a different answer to the stored label of query %d" % q
                else:
                    stored.setdefault(q, {"query_id": q, "feedback_round": label.feedback_round,
                                          "choice": label.choice, "teacher_kind": label.teacher_kind,
                                          "teacher_id": label.teacher_id, "shown": label.shown_stamp.to_sec(),
                                          "answered": label.answered_stamp.to_sec()})
                    res.accepted_query_ids.append(q)
                    continue
                res.refused_query_ids.append(q)
                res.refused_reasons.append(reason)
            stored_pub.publish(String(data=json.dumps({"calls": calls[0], "labels": sorted(
                stored.values(), key=lambda x: x["query_id"])})))
            lost = lose[0] > 0
            lose[0] -= 1 if lost else 0
        status()
        if lost:
            raise rospy.ServiceException("fake learner: response deliberately lost")
        return res

    rospy.Service("/surf/submit_labels", SubmitLabels, submit)
    stored_pub.publish(String(data=json.dumps({"calls": 0, "labels": []})))
    rospy.Timer(rospy.Duration(0.5), lambda _e: status())
    rospy.spin()


if __name__ == "__main__":
    main()
