#!/usr/bin/python3
"""Malformed CoverageModel messages, one per defect, published beside reward_node's on the agent's coverage topic
early in a graph run with ppe.ext (test/launch/graph_ppe.test). The agent must refuse each once with its reason
(graph_run_test counts the agent's warnings against ~expected_refusals) and still end as the in-process run does.
Every message is for reward model version 2, the smoke run's last, so the agent judges it whichever round's
install finds it first."""
import random

import rospy
from surf_msgs.msg import CoverageModel, ExperimentStatus

OBS, ACT, TASK, VERSION = 24, 6, "walker-walk", 2


def fnv1a(data):
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def good(rng):
    data = bytes(rng.randrange(256) for _ in range(512))  # well framed, never a Morse network
    return CoverageModel(model_version=VERSION, feedback_round=VERSION - 1, step=2000, task=TASK, obs_dim=OBS,
                         action_dim=ACT, iterations=20, reward_model_checksum=1, format="surf_core/morse_network",
                         checksum=fnv1a(data), data=data)


DEFECTS = [
    ("format", lambda m: setattr(m, "format", "surf_core/reward_ensemble")),
    ("task", lambda m: setattr(m, "task", "cheetah-run")),
    ("obs_dim", lambda m: setattr(m, "obs_dim", OBS + 1)),
    ("action_dim", lambda m: setattr(m, "action_dim", 0)),
    ("version 0", lambda m: (setattr(m, "model_version", 0), setattr(m, "feedback_round", 0))),
    ("version past the run", lambda m: (setattr(m, "model_version", 99), setattr(m, "feedback_round", 98))),
    ("round", lambda m: setattr(m, "feedback_round", 7)),
    ("iterations", lambda m: setattr(m, "iterations", -3)),
    ("damaged", lambda m: setattr(m, "checksum", (m.checksum + 1) & 0xFFFFFFFFFFFFFFFF)),
    ("wrong size", lambda m: (setattr(m, "data", m.data[:100]))),  # the checksum is of the full payload
    ("garbage with its checksum", lambda m: None),  # intact framing, unparseable payload
]


def main():
    rospy.init_node("coverage_fuzz")
    topic = rospy.get_param("~topic", "/surf/coverage_model")
    pub = rospy.Publisher(topic, CoverageModel, queue_size=len(DEFECTS))
    # The agent's status comes once its RemoteLearner (and so its coverage subscription) exists.
    rospy.wait_for_message("/surf/status", ExperimentStatus)
    while pub.get_num_connections() == 0 and not rospy.is_shutdown():
        rospy.sleep(0.1)
    rospy.sleep(1.0)
    rng = random.Random(18)
    for name, damage in DEFECTS:
        m = good(rng)
        damage(m)
        m.header.stamp = rospy.Time.now()
        pub.publish(m)
        rospy.loginfo("coverage_fuzz: sent '%s'", name)
    rospy.sleep(3.0)  # delivered before the node goes


if __name__ == "__main__":
    main()
