#!/usr/bin/python3
"""Test fixture: answers each SegmentPairQuery on `queries` with a PreferenceLabel on `labels`.

The answer prefers the segment with the larger summed true reward inside the label window (ties: FIRST),
so the roscpp side can check that every field crossed the language boundary intact.
"""
import rospy
from surf_msgs.msg import PreferenceLabel, SegmentPairQuery


def window_return(segment, start, steps):
    return sum(segment.true_reward[start:start + steps])


def main():
    rospy.init_node("rospy_answerer")
    pub = rospy.Publisher("labels", PreferenceLabel, queue_size=100)

    def on_query(query):
        start, steps = query.label_window_start, query.label_window_steps
        r0 = window_return(query.first, start, steps)
        r1 = window_return(query.second, start, steps)
        label = PreferenceLabel()
        label.header.stamp = rospy.Time.now()
        label.query_id = query.query_id
        label.feedback_round = query.feedback_round
        label.choice = PreferenceLabel.SECOND if r0 < r1 else PreferenceLabel.FIRST
        label.teacher_kind = PreferenceLabel.TEACHER_EXTERNAL
        label.teacher_id = "rospy:%s:%d" % (query.task, len(query.first.states))
        label.shown_stamp = query.header.stamp
        label.answered_stamp = rospy.Time.now()
        pub.publish(label)

    rospy.Subscriber("queries", SegmentPairQuery, on_query, queue_size=100)
    rospy.spin()


if __name__ == "__main__":
    main()
