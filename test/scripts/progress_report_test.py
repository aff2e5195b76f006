#!/usr/bin/python3
"""scripts/lib/progress_report.py (where a long run stands): on synthetic run folders of known rates, the training
rate is the median of the last clean episodes (episodes holding an evaluation or a feedback round, and the seed
phase, left out), the overall rate counts everything since the seed phase, the projections divide the steps left
by them, pixel runs show frames beside agent steps, Meta-world success is shown in %, a finished run has no
projection, and bad input is refused with a message."""
import os
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
TOOL = os.path.join(ROOT, "scripts", "lib", "progress_report.py")


def run_folder(parent, name, config, train, evals=(), rounds=()):
    """train: (step, wall_s) rows; evals: (step, mean, std, success, wall_s); rounds: (round, step, labels, s)."""
    folder = os.path.join(parent, name)
    os.makedirs(folder)
    with open(os.path.join(folder, "config.yaml"), "w") as f:
        f.write(config)
    with open(os.path.join(folder, "train.csv"), "w") as f:
        f.write("episode,step,true_return,model_return,success,diverged,critic_loss,alpha,wall_s\n")
        for i, (step, wall) in enumerate(train):
            f.write("%d,%d,1,1,0,0,0,0,%s\n" % (i, step, wall))
    with open(os.path.join(folder, "eval.csv"), "w") as f:
        f.write("step,mean_return,std_return,success_rate,total_feedback,labelled_feedback,wall_s\n")
        for step, mean, std, success, wall in evals:
            f.write("%d,%s,%s,%s,0,0,%s\n" % (step, mean, std, success, wall))
    with open(os.path.join(folder, "feedback.csv"), "w") as f:
        f.write("round,step,asked,labelled,total_feedback,labelled_feedback,reward_steps,train_accuracy,seconds\n")
        total = 0
        for r, step, labels, seconds in rounds:
            total += labels
            f.write("%d,%d,%d,%d,%d,%d,60,0.9,%s\n" % (r, step, labels, labels, total, total, seconds))
    return folder


PIXELS = ("task: walker-walk\nmethod: surf\nseed: 1\nsteps: 100000\nobservation: pixels\n"
          "pixels: {action_repeat: 2}\nschedule: {seed_steps: 1000, unsup_steps: 0, eval_every: 2000}\n")


class RunProgress(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="progress_report_test_")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def tool(self, *args):
        p = subprocess.run(["/usr/bin/python3", TOOL] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=60)
        return p.returncode, p.stdout, p.stderr

    def test_rates_projections_and_frames(self):
        # 500-step episodes; the seed phase to 1000 at 100 steps/s (left out). Then 250 s per episode (2 steps/s)
        # plus 300 s for the round at 1000, 250 s for the evaluation at 2000 and 900 s for the round at 3500.
        # An episode touching one of those steps is left out (at a boundary, either neighbour may hold it): the
        # clean ones end at 3000 (2 steps/s), 4500 (1 step/s: slower) and 5000 (2 steps/s).
        train = [(500, 5), (1000, 10), (1500, 560), (2000, 1060), (2500, 1310), (3000, 1560), (3500, 2710),
                 (4000, 2960), (4500, 3460), (5000, 3710)]
        folder = run_folder(self.dir, "surf-s1", PIXELS, train, evals=[(2000, 12.5, 1.5, 0, 1060)],
                            rounds=[(0, 1000, 10, 300), (1, 3500, 10, 900)])
        code, out, err = self.tool(folder, "--episodes", "3")
        self.assertEqual(code, 0, err)
        self.assertIn("100000 agent steps (200000 frames)", out)
        self.assertIn("reached agent step 5000 (5.00 %)", out)
        self.assertIn("| 2000 | 4000 | 12.5 ± 1.5 | 18 min |", out)
        # median(2, 1, 2) = 2; 95000 steps left / 2 = 47500 s = 13.2 h.
        self.assertIn("median of the last 3 clean episodes): 2.00 agent steps/s = 0.50 s per agent step", out)
        self.assertIn("the 95000 agent steps left at that rate: **13.2 h**", out)
        # Overall: (5000 - 1000) / (3710 - 10) = 1.081 steps/s; 95000 / 1.081 = 87875 s = 24.4 h.
        self.assertIn("overall rate since the seed phase (evaluations and feedback rounds included): 1.08", out)
        self.assertIn("the steps left at that rate: 24.4 h", out)
        self.assertIn("2 feedback rounds, 20 labels in all, 20 min of reward learning (32 % of the run's", out)
        self.assertIn("round 1 at agent step 3500: 10 labels (total 20)", out)
        # By default up to 6: still the 3 clean ones.
        code, out, err = self.tool(folder)
        self.assertIn("median of the last 3 clean episodes): 2.00 agent steps/s", out)
        # The last 2 clean episodes: median(1, 2) = 1.5.
        code, out, err = self.tool(folder, "--episodes", "2")
        self.assertIn("median of the last 2 clean episodes): 1.50 agent steps/s", out)

    def test_meta_world_success_finished_run_and_every(self):
        config = "task: mw-window-open\nmethod: pebble\nseed: 2\nsteps: 4000\nschedule: {seed_steps: 0}\n"
        train = [(500 * k, 10 * k) for k in range(1, 9)]  # 50 steps/s throughout
        evals = [(1000, 100.0, 10.0, 30, 20), (1500, 150.0, 10.0, 50, 30), (4000, 200.0, 5.0, 90, 80)]
        folder = run_folder(self.dir, "pebble-s2", config, train, evals=evals)
        code, out, err = self.tool(folder, "--every", "1000")
        self.assertEqual(code, 0, err)
        self.assertIn("| step | return (mean ± std over the episodes) | success % | run wall time |", out)
        self.assertIn("| 4000 | 200.0 ± 5.0 | 90 | 1 min |", out)  # success_rate is already in %
        self.assertNotIn("| 1500 |", out)  # not a multiple of --every
        self.assertIn("50.00 steps/s = 20.0 ms per step", out)
        self.assertIn("- finished", out)
        self.assertNotIn("left at that rate", out)

    def test_bad_input(self):
        code, out, err = self.tool(os.path.join(self.dir, "nothing"))
        self.assertEqual(code, 2)
        self.assertIn("no config.yaml (not a run folder)", err)
        bad = run_folder(self.dir, "x", "task: walker-walk\nmethod: sac\n", [(500, 1)])
        code, out, err = self.tool(bad)
        self.assertEqual(code, 2)
        self.assertIn("config.yaml has no 'steps'", err)
        code, out, err = self.tool(bad, "--episodes", "0")
        self.assertNotEqual(code, 0)
        self.assertIn("--episodes must be >= 1", err)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "progress_report", RunProgress)
