#!/usr/bin/python3
"""train_offline --checkpoint DIR trains on an in-process run's checkpoint (the learner's labelled pairs and its
episode store), for runs made without a bag or a data log, as the e2e campaigns' are. On a smoke SURF run that
also kept its data log (--record-data; 3 episodes, so the store holds every episode the log has), it trains the
very model --run DIR trains: reward.ckpt byte for byte, the same held-out accuracies and agreement. A QPA run
trains with --method qpa. A graph run's learner state is read from its reward_node/ folder. DIR@ROUNDS takes
some rounds' pairs, and several sources train together (rounds 0 and 1 as two sources = the whole store). A sac run, a
folder that is no run, a damaged store and two sources at once are refused by name."""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
RUN = os.path.join(ROOT, "scripts", "run")
TRAIN = os.path.join(ROOT, "devel", "lib", "surf_reward", "train_offline")


def sh(*cmd):
    p = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    return p.returncode, p.stdout


def figures(folder):
    """train_offline.json without its timings and its source list."""
    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if "seconds" not in k and k != "bags"}
        return [strip(v) for v in value] if isinstance(value, list) else value
    with open(os.path.join(folder, "train_offline.json")) as f:
        return strip(json.load(f))


class TrainOfflineCheckpoint(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="train_offline_checkpoint_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def smoke_run(self, name, method, *extra):
        folder = os.path.join(self.dir, name)
        code, out = sh(RUN, "--method", method, "--preset", "smoke", "--out", folder, "--progress-every", "0", *extra)
        self.assertEqual(code, 0, out[-3000:])
        return folder

    def test_the_checkpoint_trains_the_model_the_data_log_trains(self):
        run = self.smoke_run("surf", "surf", "--record-data")
        from_log, from_checkpoint = os.path.join(self.dir, "from_log"), os.path.join(self.dir, "from_checkpoint")
        code, out = sh(TRAIN, "--run", run, "--method", "surf", "--out", from_log, "--quiet")
        self.assertEqual(code, 0, out[-3000:])
        code, out = sh(TRAIN, "--checkpoint", run, "--method", "surf", "--out", from_checkpoint, "--quiet")
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("20 labelled pairs (the learner's store at the checkpoint), 3 episodes", out)
        with open(os.path.join(from_log, "checkpoint", "reward.ckpt"), "rb") as a, \
                open(os.path.join(from_checkpoint, "checkpoint", "reward.ckpt"), "rb") as b:
            self.assertEqual(a.read(), b.read(), "the two sources trained different models")
        self.assertEqual(figures(from_log), figures(from_checkpoint))

    def test_a_graph_runs_learner_state_in_reward_node(self):
        # A graph run's agent checkpoint has no learner files: reward_node keeps them in <run>/reward_node/ after
        # every round (rostest graph_ppe checks they equal the in-process run's). The same files moved there
        # train the same model, and the source line says where they came from.
        run = self.smoke_run("surf_graph_layout", "surf")
        direct = os.path.join(self.dir, "direct")
        code, out = sh(TRAIN, "--checkpoint", run, "--method", "surf", "--out", direct, "--quiet")
        self.assertEqual(code, 0, out[-3000:])
        os.makedirs(os.path.join(run, "reward_node"))
        for name in ("labelled_pairs.ckpt", "unlabelled_pairs.ckpt", "episodes.ckpt"):
            os.rename(os.path.join(run, "checkpoint", name), os.path.join(run, "reward_node", name))
        moved = os.path.join(self.dir, "moved")
        code, out = sh(TRAIN, "--checkpoint", run, "--method", "surf", "--out", moved, "--quiet")
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("%s/reward_node: 20 labelled pairs (the learner's store at the reward node's last round)" % run,
                      out)
        with open(os.path.join(direct, "checkpoint", "reward.ckpt"), "rb") as a, \
                open(os.path.join(moved, "checkpoint", "reward.ckpt"), "rb") as b:
            self.assertEqual(a.read(), b.read())

    def test_rounds_and_several_runs(self):
        # Round 0's pairs then round 1's, as two sources, are the whole store in its order: the same model.
        run = self.smoke_run("surf_rounds", "surf")
        whole, split = os.path.join(self.dir, "whole"), os.path.join(self.dir, "split")
        code, out = sh(TRAIN, "--checkpoint", run, "--method", "surf", "--out", whole, "--quiet")
        self.assertEqual(code, 0, out[-3000:])
        code, out = sh(TRAIN, "--checkpoint", run + "@0", "--checkpoint", run + "@1", "--method", "surf", "--out",
                       split, "--quiet")
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("checkpoint: 10 labelled pairs of rounds 0 (the learner's store at the checkpoint), 3 episodes",
                      out)
        self.assertIn("checkpoint: 10 labelled pairs of rounds 1 (the learner's store at the checkpoint)\n", out)
        with open(os.path.join(whole, "checkpoint", "reward.ckpt"), "rb") as a, \
                open(os.path.join(split, "checkpoint", "reward.ckpt"), "rb") as b:
            self.assertEqual(a.read(), b.read(), "rounds 0 and 1 as two sources differ from the whole store")
        one = os.path.join(self.dir, "one_round")
        code, out = sh(TRAIN, "--checkpoint", run + "@1", "--method", "surf", "--out", one, "--quiet", "--folds", "0")
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("10 labelled pairs of rounds 1", out)
        # Refusals: a round the run did not have, a bad list, a run of another segment shape.
        code, out = sh(TRAIN, "--checkpoint", run + "@5", "--method", "surf", "--out", os.path.join(self.dir, "r5"))
        self.assertEqual(code, 1, out)
        self.assertIn("%s: no round 5 (its feedback.csv has rounds 0..1)" % run, out)
        code, out = sh(TRAIN, "--checkpoint", run + "@1-x", "--method", "surf", "--out", os.path.join(self.dir, "rx"))
        self.assertEqual(code, 2, out)
        self.assertIn("round needs an integer >= 1, got 'x'", out)
        pebble = self.smoke_run("pebble_rounds", "pebble")
        code, out = sh(TRAIN, "--checkpoint", run, "--checkpoint", pebble, "--method", "surf", "--out",
                       os.path.join(self.dir, "mixed"))
        self.assertEqual(code, 1, out)
        self.assertIn("%s: segments of 50 stored steps, the first source's have 60" % pebble, out)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "mixed", "checkpoint")))

    def test_a_qpa_run(self):
        run = self.smoke_run("qpa", "qpa")
        out_folder = os.path.join(self.dir, "qpa_offline")
        code, out = sh(TRAIN, "--checkpoint", run, "--method", "qpa", "--out", out_folder, "--folds", "0",
                       "--set", "qpa.stop_accuracy=0")
        self.assertEqual(code, 0, out[-3000:])
        self.assertIn("its episode store: the run's last 10 at most", out)
        self.assertTrue(os.path.exists(os.path.join(out_folder, "checkpoint", "reward.ckpt")))
        self.assertIn("stop_accuracy: 0", open(os.path.join(out_folder, "config.yaml")).read())

    def test_refusals(self):
        sac = self.smoke_run("sac", "sac", "--set", "steps=1200")
        code, out = sh(TRAIN, "--checkpoint", sac, "--method", "pebble", "--out", os.path.join(self.dir, "x"))
        self.assertEqual(code, 1, out)
        self.assertIn("no labelled_pairs.ckpt in %s/checkpoint or %s/reward_node: a sac run" % (sac, sac), out)
        empty = os.path.join(self.dir, "empty")
        os.makedirs(empty)
        code, out = sh(TRAIN, "--checkpoint", empty, "--method", "pebble", "--out", os.path.join(self.dir, "y"))
        self.assertEqual(code, 1, out)
        self.assertIn("no config.yaml in %s (not a run folder)" % empty, out)
        # A damaged store: its copy of a pebble run, cut in half.
        pebble = self.smoke_run("pebble", "pebble", "--set", "steps=1200")
        damaged = os.path.join(self.dir, "damaged")
        shutil.copytree(pebble, damaged)
        store = os.path.join(damaged, "checkpoint", "labelled_pairs.ckpt")
        with open(store, "r+b") as f:
            f.truncate(os.path.getsize(store) // 2)
        code, out = sh(TRAIN, "--checkpoint", damaged, "--method", "pebble", "--out", os.path.join(self.dir, "w"))
        self.assertEqual(code, 1, out)
        self.assertIn(store, out)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "w", "checkpoint")))
        code, out = sh(TRAIN, "--checkpoint", sac, "--run", sac, "--method", "pebble", "--out",
                       os.path.join(self.dir, "z"))
        self.assertEqual(code, 2, out)
        self.assertIn("give one of --bag, --dataset, --run and --checkpoint, not several", out)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "train_offline_checkpoint", TrainOfflineCheckpoint)
