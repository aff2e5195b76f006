#!/usr/bin/python3
"""A seeded batch of malformed requests fired at the live nodes of a graph run (teacher:=external): reward_node's
AddTransitions, SubmitLabels and RunFeedbackRound while the first round is open (the agent waits for it, so the
learner's data stands still), sim_node's EnvStep and RenderSegment, and reward_model_server's LoadRewardModel and
PredictReward. Every request must be refused with a reason, reward_node's refusal counters must advance by exactly
the number sent, and its journal (with the state files) and stores must be byte-identical afterwards. The script
then answers the round as a teacher would: the round completes and the reward model is trained."""
import glob
import hashlib
import os
import random
import shutil
import threading
import unittest

import rospy
import rostest
from surf_msgs.msg import PreferenceLabel, QueryRound, RewardLearnerStatus, RewardModel, SimState, Transition
from surf_msgs.msg import PixelSettings
from surf_msgs.srv import (AddTransitions, EnvStep, EnvStepPixels, LoadRewardModel, PredictReward, RenderSegment, RestoreState,
                            RunFeedbackRound,
                           SubmitLabels)

SEED = 19
PER_KIND = int(os.environ.get("SURF_FUZZ_PER_KIND", "120"))
OBS, ACT = 24, 6  # walker-walk
NAN, INF = float("nan"), float("inf")


def bad_float(rng):
    return rng.choice([NAN, INF, -INF])


def bad_size(rng, good):
    return rng.choice([n for n in (0, good - 1, good + 1, 2 * good, 100000) if n != good and n >= 0])


def folder_digest(run_folder):
    """sha256 over the reward node's journal, its state files and its saved stores (names and bytes)."""
    digest = hashlib.sha256()
    paths = sorted(glob.glob(os.path.join(run_folder, "reward_node.journal*")) +
                   glob.glob(os.path.join(run_folder, "reward_node.journal.states", "*")) +
                   glob.glob(os.path.join(run_folder, "reward_node", "*")))
    for path in paths:
        if os.path.isfile(path):
            digest.update(path.encode())
            with open(path, "rb") as f:
                digest.update(f.read())
    return digest.hexdigest(), len(paths)


def malformed_transition(rng, step):
    t = Transition(step=step, episode=0, episode_step=0, obs=[0.1] * OBS, next_obs=[0.1] * OBS, action=[0.0] * ACT,
                   true_reward=0.5, model_reward=0.0)
    defect = rng.randrange(9)
    if defect == 0:
        t.obs = [0.0] * bad_size(rng, OBS)
    elif defect == 1:
        t.next_obs = [0.0] * bad_size(rng, OBS)
    elif defect == 2:
        t.action = [0.0] * bad_size(rng, ACT)
    elif defect == 3:
        t.obs[rng.randrange(OBS)] = bad_float(rng)
    elif defect == 4:
        t.action[rng.randrange(ACT)] = rng.choice([bad_float(rng), 1.5, -7.0, 1e30])
    elif defect == 5:
        t.true_reward = bad_float(rng)
    elif defect == 6:
        t.time_limit, t.done = True, False
    elif defect == 7:
        t.state = SimState(task="walker-walk", qpos=[0.0] * 9, qvel=[bad_float(rng)] * 9)
    else:
        t.step = step + rng.randrange(1, 10 ** 6)  # a gap: the learner expects `step`
    return t


def malformed_label(rng, open_ids, open_round):
    m = PreferenceLabel(query_id=rng.choice(open_ids), feedback_round=open_round, choice=PreferenceLabel.FIRST,
                        teacher_kind=PreferenceLabel.TEACHER_EXTERNAL, teacher_id="fuzz")
    defect = rng.randrange(6)
    if defect == 0:
        m.query_id = rng.choice([0, 10 ** 9 + rng.randrange(10 ** 6), 2 ** 64 - 1])  # unknown
    elif defect == 1:
        m.choice = rng.randrange(4, 256)
    elif defect == 2:
        m.teacher_kind = rng.randrange(3, 256)
    elif defect == 3:
        m.feedback_round = open_round + rng.randrange(1, 1000)  # wrong round
    elif defect == 4:
        m.teacher_id = "x" * rng.choice([257, 5000, 100000])
    else:
        m.query_id = max(open_ids) + rng.randrange(1, 1000)  # an id not issued yet
    return m


class FuzzGraph(unittest.TestCase):
    def test_malformed_requests_are_refused_and_change_nothing(self):
        rng = random.Random(SEED)
        lock = threading.Lock()
        state = {"rounds": [], "status": None, "models": []}

        def keep(key):
            def callback(msg):
                with lock:
                    if key == "status":
                        state["status"] = msg
                    else:
                        state[key].append(msg)
            return callback

        rospy.Subscriber("/surf/queries", QueryRound, keep("rounds"), queue_size=10)
        rospy.Subscriber("/surf/learner_status", RewardLearnerStatus, keep("status"), queue_size=100)
        rospy.Subscriber("/surf/reward_model", RewardModel, keep("models"), queue_size=10)
        for name in ("/surf/submit_labels", "/surf/add_transitions", "/surf/feedback_round", "/sim_node/step",
                     "/sim_node/step_pixels",
                     "/sim_node/render", "/sim_node/restore", "/reward_model/load", "/reward_model/predict"):
            rospy.wait_for_service(name, timeout=120)
        submit = rospy.ServiceProxy("/surf/submit_labels", SubmitLabels, persistent=True)
        add = rospy.ServiceProxy("/surf/add_transitions", AddTransitions, persistent=True)
        round_call = rospy.ServiceProxy("/surf/feedback_round", RunFeedbackRound, persistent=True)
        env_step = rospy.ServiceProxy("/sim_node/step", EnvStep, persistent=True)
        render = rospy.ServiceProxy("/sim_node/render", RenderSegment, persistent=True)
        step_pixels = rospy.ServiceProxy("/sim_node/step_pixels", EnvStepPixels, persistent=True)
        restore = rospy.ServiceProxy("/sim_node/restore", RestoreState, persistent=True)
        load = rospy.ServiceProxy("/reward_model/load", LoadRewardModel, persistent=True)
        predict = rospy.ServiceProxy("/reward_model/predict", PredictReward, persistent=True)

        # The first round is open: the agent waits for it and sends nothing.
        deadline = rospy.Time.now() + rospy.Duration(240)
        while not rospy.is_shutdown() and rospy.Time.now() < deadline:
            with lock:
                status = state["status"]
                if state["rounds"] and status is not None and status.round_open:
                    break
            rospy.sleep(0.1)
        with lock:
            first_round = state["rounds"][0]
        rospy.sleep(1.5)  # the status after the round opened
        with lock:
            before = state["status"]
        self.assertTrue(before.round_open)
        next_step = before.transitions_stored
        open_ids = [q.query_id for q in first_round.queries]
        runs = glob.glob(os.path.join(rospy.get_param("~folder"), "*", "reward_node.journal"))
        self.assertEqual(len(runs), 1, runs)
        run_folder = os.path.dirname(runs[0])
        digest_before = folder_digest(run_folder)

        sent = {"transitions": 0, "labels": 0, "rounds": 0}
        for _ in range(PER_KIND):  # AddTransitions: each batch holds one malformed transition among good ones
            batch = [malformed_transition(rng, next_step)]
            res = add(transitions=batch)
            self.assertFalse(res.ok, batch[0])
            self.assertTrue(res.error)
            self.assertEqual(res.next_step, next_step)
            sent["transitions"] += 1
        huge = Transition(step=next_step, obs=[0.0] * 2000000, next_obs=[0.0] * OBS, action=[0.0] * ACT)
        self.assertFalse(add(transitions=[huge]).ok)
        sent["transitions"] += 1

        for _ in range(PER_KIND):  # SubmitLabels: 1-5 malformed labels per request, duplicates included
            labels = [malformed_label(rng, open_ids, first_round.feedback_round) for _ in range(rng.randrange(1, 6))]
            if rng.random() < 0.2:
                labels.append(labels[0])
            res = submit(labels=labels)
            self.assertEqual(len(res.accepted_query_ids), 0, res)
            self.assertEqual(len(res.refused_query_ids), len(labels))
            self.assertTrue(all(res.refused_reasons))
            sent["labels"] += len(labels)

        for _ in range(PER_KIND):  # RunFeedbackRound: wrong steps, no queries, NaN, huge arrays, a second open round
            req = dict(step=next_step + rng.choice([-1, 1, 1000, 10 ** 12]) if next_step > 0 else 10 ** 12,
                       max_queries=rng.choice([0, 1, 10, 2 ** 32 - 1]), wait=rng.random() < 0.5,
                       recent_true_returns=rng.choice([[], [NAN], [INF, 1.0], [1.0] * 100000]))
            res = round_call(**req)
            self.assertFalse(res.ok, req["step"])
            self.assertTrue(res.error)
            sent["rounds"] += 1

        refused_steps = 0
        for _ in range(PER_KIND):  # EnvStep: wrong sizes and NaN / Inf (the simulator is idle: the agent waits)
            action = [0.0] * ACT
            if rng.random() < 0.5:
                action = [0.0] * bad_size(rng, ACT)
            else:
                action[rng.randrange(ACT)] = bad_float(rng)
            res = env_step(action=action)
            self.assertFalse(res.ok, action)
            self.assertTrue(res.error)
            refused_steps += 1

        for _ in range(PER_KIND):  # EnvStepPixels: bad actions, or a good action with bad frame settings
            action, pixels = [0.0] * ACT, PixelSettings(size=84, action_repeat=2, camera="side", fast=True)
            defect = rng.randrange(7)
            if defect == 0:
                action = [0.0] * bad_size(rng, ACT)
            elif defect == 1:
                action[rng.randrange(ACT)] = bad_float(rng)
            elif defect == 2:
                pixels.size = rng.choice([0, 1025, 10 ** 6, 2 ** 32 - 1])
            elif defect == 3:
                pixels.action_repeat = rng.choice([0, 1001, 2 ** 32 - 1])
            elif defect == 4:
                pixels.camera = rng.choice(["", "nope", "x" * 1000])
            elif defect == 5:
                pixels.size, action = 2 ** 31, [0.0] * bad_size(rng, ACT)
            else:
                pixels.action_repeat, action[0] = 2 ** 32 - 1, bad_float(rng)
            res = step_pixels(action=action, pixels=pixels)
            self.assertFalse(res.ok, (defect, action, pixels))
            self.assertTrue(res.error)
            self.assertEqual(len(res.frame.data), 0)
            refused_steps += 1

        good_state = first_round.queries[0].first.states[0]
        for _ in range(PER_KIND // 2):  # RenderSegment: foreign tasks, broken states, sizes, cameras, counts
            s = SimState()
            for field in SimState.__slots__:
                setattr(s, field, getattr(good_state, field))
            req = dict(states=[s], width=64, height=64, camera="")
            defect = rng.randrange(6)
            if defect == 0:
                s.task = rng.choice(["cheetah-run", "", "no-such-task"])
            elif defect == 1:
                s.qpos = list(s.qpos)[:-1]
            elif defect == 2:
                s.qvel = list(s.qvel)
                s.qvel[0] = bad_float(rng)
            elif defect == 3:
                req.update(width=rng.choice([1025, 10 ** 6, 2 ** 32 - 1]))
            elif defect == 4:
                req.update(camera=rng.choice(["nope", "x" * 1000]))
            else:
                req.update(states=[s] * 201)
            res = render(**req)
            self.assertFalse(res.ok, defect)
            self.assertTrue(res.error)
            self.assertEqual(len(res.frames), 0)

        for _ in range(PER_KIND // 2):  # RestoreState: foreign tasks, wrong sizes, NaN / Inf, episode steps
            s = SimState()
            for field in SimState.__slots__:
                setattr(s, field, getattr(good_state, field))
            defect = rng.randrange(5)
            if defect == 0:
                s.task = rng.choice(["cheetah-run", "", "no-such-task"])
            elif defect == 1:
                field = rng.choice(["qpos", "qvel", "act", "ctrl", "qacc_warmstart", "mocap_pos", "sensordata"])
                setattr(s, field, [0.0] * bad_size(rng, len(getattr(s, field))))
            elif defect == 2:
                s.qvel = list(s.qvel)
                s.qvel[rng.randrange(len(s.qvel))] = bad_float(rng)
            elif defect == 3:
                s.time = bad_float(rng)
            else:
                s.episode_step = rng.choice([1001, 10 ** 6, 2 ** 32 - 1])
            res = restore(state=s)
            self.assertFalse(res.ok, defect)
            self.assertTrue(res.error)
            self.assertEqual(len(res.observation), 0)

        deadline = rospy.Time.now() + rospy.Duration(20)  # the status after the last refusal
        while not rospy.is_shutdown() and rospy.Time.now() < deadline:
            with lock:
                after = state["status"]
            if after.labels_refused - before.labels_refused >= sent["labels"] and \
                    after.rounds_refused - before.rounds_refused >= sent["rounds"]:
                break
            rospy.sleep(0.2)
        rospy.sleep(1.0)
        with lock:
            after = state["status"]
        self.assertEqual(after.transitions_refused - before.transitions_refused, sent["transitions"])
        self.assertEqual(after.labels_refused - before.labels_refused, sent["labels"])
        self.assertEqual(after.rounds_refused - before.rounds_refused, sent["rounds"])
        for field in ("transitions_stored", "labels_accepted", "labelled_feedback", "total_feedback",
                      "pending_queries", "model_version", "complete_episodes", "feedback_round"):
            self.assertEqual(getattr(after, field), getattr(before, field), field)
        self.assertEqual(folder_digest(run_folder), digest_before)
        print("fuzz_graph: refused %d transition batches, %d labels, %d round requests, %d env steps and %d "
              "render requests; journal and stores unchanged" %
              (sent["transitions"], sent["labels"], sent["rounds"], refused_steps, PER_KIND // 2))

        # Now as a teacher: the round completes and a trained model (version 1) is published.
        res = submit(labels=[PreferenceLabel(query_id=i, feedback_round=first_round.feedback_round,
                                             choice=PreferenceLabel.FIRST if i % 2 else PreferenceLabel.SECOND,
                                             teacher_kind=PreferenceLabel.TEACHER_EXTERNAL, teacher_id="fuzz")
                             for i in open_ids])
        self.assertEqual(sorted(res.accepted_query_ids), sorted(open_ids), res.refused_reasons)
        deadline = rospy.Time.now() + rospy.Duration(120)
        while not rospy.is_shutdown() and rospy.Time.now() < deadline:
            with lock:
                if any(m.version >= 1 for m in state["models"]):
                    break
            rospy.sleep(0.1)
        with lock:
            self.assertTrue(any(m.version >= 1 for m in state["models"]), "no trained model after the round")

        # reward_model_server: a folder made from this run's trained model, then malformed loads and predictions.
        model_dir = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "graph_fuzz_model_%d" % os.getpid())
        os.makedirs(os.path.join(model_dir, "checkpoint"), exist_ok=True)
        deadline = rospy.Time.now() + rospy.Duration(30)
        while not os.path.exists(os.path.join(run_folder, "reward_node", "reward.ckpt")) and \
                rospy.Time.now() < deadline:
            rospy.sleep(0.1)
        shutil.copy(os.path.join(run_folder, "config.yaml"), os.path.join(model_dir, "config.yaml"))
        shutil.copy(os.path.join(run_folder, "reward_node", "reward.ckpt"),
                    os.path.join(model_dir, "checkpoint", "reward.ckpt"))
        loaded = load(run_folder=model_dir)
        self.assertTrue(loaded.ok, loaded.error)
        probe = dict(rows=2, obs=[0.3] * (2 * OBS), action=[0.1] * (2 * ACT))
        reference = predict(**probe)
        self.assertTrue(reference.ok, reference.error)
        with open(os.path.join(model_dir, "checkpoint", "reward.ckpt"), "rb") as f:
            weights = f.read()
        damaged_dir = model_dir + "_damaged"
        os.makedirs(os.path.join(damaged_dir, "checkpoint"), exist_ok=True)
        shutil.copy(os.path.join(model_dir, "config.yaml"), os.path.join(damaged_dir, "config.yaml"))
        for k in range(PER_KIND // 2):
            damaged = bytearray(weights)
            if rng.random() < 0.5:
                damaged = damaged[:rng.randrange(len(damaged))]
            else:
                damaged[rng.randrange(len(damaged))] ^= rng.randrange(1, 256)
            with open(os.path.join(damaged_dir, "checkpoint", "reward.ckpt"), "wb") as f:
                f.write(bytes(damaged))
            folder = rng.choice([damaged_dir, damaged_dir, "/nonexistent/%d" % k, "", model_dir + "/checkpoint"])
            res = load(run_folder=folder)
            self.assertFalse(res.ok, folder)
            self.assertTrue(res.error)
        for _ in range(PER_KIND):
            rows = rng.randrange(0, 5)
            req = dict(rows=rows, obs=[0.3] * (rows * OBS), action=[0.1] * (rows * ACT))
            defect = rng.randrange(4)
            if defect == 0:
                req["obs"] = [0.0] * bad_size(rng, rows * OBS)
            elif defect == 1:
                req["rows"] = rng.choice([rows + 1, 2 ** 32 - 1, 2 ** 31])
            elif defect == 2 and rows > 0:
                req["obs"][rng.randrange(rows * OBS)] = bad_float(rng)
            else:
                req["action"] = [0.0] * (rows * ACT + rng.randrange(1, 50))
            res = predict(**req)
            self.assertFalse(res.ok, (defect, rows))
            self.assertTrue(res.error)
        again = predict(**probe)
        self.assertTrue(again.ok)
        self.assertEqual(list(again.reward), list(reference.reward))
        self.assertEqual(again.model_version, loaded.model_version)
        shutil.rmtree(model_dir, ignore_errors=True)
        shutil.rmtree(damaged_dir, ignore_errors=True)


if __name__ == "__main__":
    rospy.init_node("fuzz_graph_test")
    rostest.rosrun("surf_integration_tests", "fuzz_graph", FuzzGraph)
