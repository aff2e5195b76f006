#!/usr/bin/python3
"""Writes data/walker_walk_round.bin: one serialized surf_msgs/QueryRound of 4 walker-walk queries whose
segments were rolled out by a running surf_sim/sim_node (services /sim_node/reset and /sim_node/step).

Run once (the file is committed):
  rosrun surf_sim sim_node __name:=sim_node &   # with ~task: walker-walk
  surf_teacher/test/make_fixture.py surf_teacher/test/data/walker_walk_round.bin
The segments differ visibly: still (zero actions), constant pushes, and random actions from different seeds,
so the two clips of each query are different pictures. Times and true rewards are those of the simulator.
"""
import io
import random
import sys

import rospy
from surf_msgs.msg import QueryRound, Segment, SegmentPairQuery
from surf_msgs.srv import EnvInfo, EnvReset, EnvStep

SEGMENT_STEPS = 50      # 40-step label window from step 5 (a small file; SURF's shape is 60 / 5..55)
WINDOW_START, WINDOW_STEPS = 5, 40


def rollout(reset, step, info, seed, policy, skip):
    """Skips `skip` steps of an episode, then records SEGMENT_STEPS steps into a Segment."""
    r = reset(seed=seed)
    assert r.ok, r.error
    rng = random.Random(seed)
    seg = Segment(episode=seed, start_step=skip, steps=SEGMENT_STEPS, obs_dim=info.obs_dim,
                  action_dim=info.action_dim)
    for t in range(skip + SEGMENT_STEPS):
        action = policy(rng, t, info.action_dim)
        s = step(action=action)
        assert s.ok, s.error
        if t >= skip:
            seg.obs.extend(s.observation)
            seg.action.extend(action)
            seg.true_reward.append(s.reward)
            seg.states.append(s.state)
    return seg


def still(_rng, _t, n):
    return [0.0] * n


def push(_rng, _t, n):
    return [1.0 if i % 2 == 0 else -1.0 for i in range(n)]


def random_actions(rng, _t, n):
    return [rng.uniform(-1.0, 1.0) for _ in range(n)]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "walker_walk_round.bin"
    rospy.init_node("make_fixture")
    for name in ("/sim_node/info", "/sim_node/reset", "/sim_node/step"):
        rospy.wait_for_service(name, timeout=20.0)
    info = rospy.ServiceProxy("/sim_node/info", EnvInfo)()
    reset = rospy.ServiceProxy("/sim_node/reset", EnvReset)
    step = rospy.ServiceProxy("/sim_node/step", EnvStep, persistent=True)
    pairs = [((1, still, 0), (2, push, 30)), ((3, random_actions, 60), (4, still, 10)),
             ((5, push, 0), (6, random_actions, 100)), ((7, random_actions, 20), (8, push, 80))]
    rnd = QueryRound(feedback_round=0, first_round=True, episode_length=info.episode_length, budget_left=96)
    rnd.header.stamp = rospy.Time.now()
    for i, (a, b) in enumerate(pairs):
        q = SegmentPairQuery(query_id=100 + i, feedback_round=0, task=info.task,
                             label_window_start=WINDOW_START, label_window_steps=WINDOW_STEPS)
        q.first = rollout(reset, step, info, *a)
        q.second = rollout(reset, step, info, *b)
        rnd.queries.append(q)
    buf = io.BytesIO()
    rnd.serialize(buf)
    with open(out, "wb") as f:
        f.write(buf.getvalue())
    print("wrote %s: %d queries, %d bytes" % (out, len(rnd.queries), len(buf.getvalue())))


if __name__ == "__main__":
    main()
