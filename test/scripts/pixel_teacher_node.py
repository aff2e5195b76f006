#!/usr/bin/python3
"""An outside teacher for pixel runs (teacher:=external), for the rostests: answers every query agent_node publishes
on /surf/queries through /surf/submit_labels, from the true rewards the test lets agent_node send
(~pixel_send_true_rewards). ~mode oracle answers as the in-process perfect teacher (label_pixel_pairs: the larger
sum of the label window's true rewards, in order, ties to the first segment), so the run must equal the
in-process one byte for byte; opposite answers the other segment. Resends until every label is acknowledged; a
round asked again (by a resumed agent: another stamp) is answered again."""
import threading

import rospy
from surf_msgs.msg import PreferenceLabel, QueryRound
from surf_msgs.srv import SubmitLabels


def window_sum(query, segment):
    if len(segment.true_reward) != segment.steps:
        raise ValueError("query %d carries no true rewards (is ~pixel_send_true_rewards set?)" % query.query_id)
    total = 0.0  # doubles over the float32 rewards, in step order: the C++ oracle's sum
    for r in segment.true_reward[query.label_window_start:query.label_window_start + query.label_window_steps]:
        total += r
    return total


def choice(query, mode):
    second_better = window_sum(query, query.first) < window_sum(query, query.second)
    oracle = PreferenceLabel.SECOND if second_better else PreferenceLabel.FIRST
    if mode == "oracle":
        return oracle
    return PreferenceLabel.FIRST if oracle == PreferenceLabel.SECOND else PreferenceLabel.SECOND


def main():
    rospy.init_node("pixel_teacher")
    mode = rospy.get_param("~mode", "oracle")
    if mode not in ("oracle", "opposite"):
        rospy.logfatal("pixel_teacher: ~mode must be oracle or opposite, got %r", mode)
        return
    rounds = []
    cv = threading.Condition()

    def on_round(msg):
        with cv:
            rounds.append(msg)
            cv.notify()

    rospy.Subscriber("/surf/queries", QueryRound, on_round, queue_size=10)
    answered = set()
    while not rospy.is_shutdown():
        with cv:
            cv.wait(0.5)
            # A resumed agent asks a round again (a new stamp): answered again, as a person would.
            todo = [r for r in rounds if (r.feedback_round, r.header.stamp) not in answered]
        for r in todo:
            labels = []
            for q in r.queries:
                m = PreferenceLabel()
                m.header.stamp = rospy.Time.now()
                m.query_id = q.query_id
                m.feedback_round = q.feedback_round
                m.choice = choice(q, mode)
                m.teacher_kind = PreferenceLabel.TEACHER_EXTERNAL
                m.teacher_id = "pixel-" + mode
                m.shown_stamp = m.answered_stamp = m.header.stamp
                labels.append(m)
            pending = {m.query_id: m for m in labels}
            while pending and not rospy.is_shutdown():
                try:
                    rospy.wait_for_service("/surf/submit_labels", timeout=5.0)
                    res = rospy.ServiceProxy("/surf/submit_labels", SubmitLabels)(list(pending.values()))
                except (rospy.ServiceException, rospy.ROSException) as e:
                    rospy.logwarn("pixel_teacher: submit failed (%s); resending", e)
                    rospy.sleep(0.5)
                    continue
                for i in res.accepted_query_ids:
                    pending.pop(i, None)
                for i, why in zip(res.refused_query_ids, res.refused_reasons):
                    rospy.logerr("pixel_teacher: query %d refused: %s", i, why)
                    pending.pop(i, None)
            rospy.loginfo("pixel_teacher: round %d: %d labels (%s)", r.feedback_round, len(labels), mode)
            answered.add((r.feedback_round, r.header.stamp))


if __name__ == "__main__":
    main()
