#!/usr/bin/python3
"""scripts/bench e2e --report-only (scripts/lib/bench_e2e.py) on made-up campaign folders: the table's mean ± sample
std and seed count per method and step, each seed's return at the last step, the JSON records, the published
figures, and issue 18's target line (the best preference learner against 910 and against SURF + 250, marked not
final below 5 seeds); curves.png with the published figures beside the curves; each run's query quality beside
its return; --finished-only, which leaves a run in progress out of the tables; --versus-run, which scores real
smoke runs' reward models against another run's episodes and keeps the scores; and multiseed's table.md
(plot_runs.py) with the same sample std."""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
BENCH = os.path.join(ROOT, "scripts", "bench")
STEPS = [100000, 200000, 300000, 400000, 500000]


class BenchE2eReport(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="bench_e2e_report_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def run_folder(self, method, seed, final, wall=1000.0):
        """A finished run whose return rises linearly to `final` at 500k (its eval.csv, in a new or existing folder)."""
        folder = os.path.join(self.dir, "%s-s%d" % (method, seed))
        os.makedirs(folder, exist_ok=True)
        with open(os.path.join(folder, "eval.csv"), "w") as f:
            f.write("step,mean_return,std_return,success_rate,total_feedback,labelled_feedback,wall_s\n")
            for k, step in enumerate(STEPS, 1):
                f.write("%d,%g,1,0,100,100,%g\n" % (step, final * k / len(STEPS), wall * k / len(STEPS)))

    def report(self, methods, seeds="1,2"):
        out_json = os.path.join(self.dir, "e2e.json")
        p = subprocess.run([BENCH, "e2e", "--methods", methods, "--seeds", seeds, "--out", self.dir,
                            "--report-only", "--json", out_json], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout)
        with open(out_json) as f:
            return p.stdout, {r["name"]: r["value"] for r in json.load(f)}

    def test_table_records_and_target(self):
        for seed, (sac, surf, ppe) in enumerate([(960, 600, 920), (970, 700, 930)], 1):
            self.run_folder("sac", seed, sac)
            self.run_folder("surf", seed, surf, wall=2000)
            self.run_folder("ppe", seed, ppe)
        out, records = self.report("sac,surf,ppe")
        # 100k: 184, 186 (a fifth of the finals); 500k: mean 925, sample std 7.07; 1000 s per run; 2 runs.
        self.assertIn("| ppe | 185 ± 1 (2) | 370 ± 3 (2) | 555 ± 4 (2) | 740 ± 6 (2) | 925 ± 7 (2) | 1000 s | 2 |",
                      out)
        self.assertAlmostEqual(records["return/ppe/500000"], 925.0)
        self.assertAlmostEqual(records["return_std/ppe/500000"], 7.0710678, places=4)
        self.assertAlmostEqual(records["return/surf/100000"], 130.0)
        self.assertAlmostEqual(records["wall_s/surf"], 2000.0)
        self.assertIn("published at 500k (return, re-runs of the official code, PPE NeurIPS 2025 Table 1, 5 seeds): "
                      "pebble 453 ± 159, surf 661 ± 92, qpa 796 ± 148, ppe 908 ± 55", out)
        self.assertIn("target at 500k (issue 18): best learner ppe 925 over 2 seeds: >= 910 yes; >= surf + 250 = 900 "
                      "yes (not final: fewer than 5 seeds of ppe, surf)", out)

    def test_per_seed_table_at_the_last_step(self):
        # Each seed's own 500k return under its seed's column; a seed without a run is a dash, a method without any
        # run has no row.
        self.run_folder("ppe", 1, 955)
        self.run_folder("ppe", 3, 594)
        self.run_folder("surf", 2, 661)
        out, _ = self.report("ppe,surf,qpa", seeds="1,2,3")
        self.assertIn("return at 500k per seed (— : no finished run):\n| method | s1 | s2 | s3 |\n|---|---|---|---|\n"
                      "| ppe | 955 | — | 594 |\n| surf | — | 661 | — |\n", out)
        section = out.split("return at 500k per seed")[1].split("\n\n")[0]
        self.assertNotIn("| qpa |", section)

    def test_query_quality_per_run_beside_its_return(self):
        # Each run's query means over its rounds (seed 1: gaps 0.1 and 0.3, seed 2: 0.05 twice) beside its 500k
        # return: the spread the method's mean ± std hides.
        for seed, final, gaps in ((1, 955, (0.1, 0.3)), (2, 674, (0.05, 0.05))):
            self.run_folder("ppe", seed, final)
            folder = os.path.join(self.dir, "ppe-s%d" % seed)
            with open(os.path.join(folder, "feedback.csv"), "w") as f:
                f.write("round,step,labelled_feedback,model_accuracy_after,query_model_accuracy,query_reward_gap\n")
                for r, gap in enumerate(gaps):
                    f.write("%d,%d,%d,0.7,%g,%g\n" % (r, 10000 + 20000 * r, 10 * (r + 1), 0.6 + 0.1 * seed, gap))
        out, _ = self.report("ppe")
        self.assertIn("the rounds' queries per run (mean over its rounds), beside its return at 500k:\n"
                      "| run | true reward gap per step | model accuracy on the queries, before the update | return "
                      "at the end |\n|---|---|---|---|\n| ppe-s1 | 0.200 | 0.700 | 955 |\n"
                      "| ppe-s2 | 0.050 | 0.800 | 674 |\n", out)
        # The same two runs as points: query_gap.png, return against the queries' gap.
        self.assertIn("plot: %s (each run's return at 500k against its queries' gap)" %
                      os.path.join(self.dir, "query_gap.png"), out)
        self.assertGreater(os.path.getsize(os.path.join(self.dir, "query_gap.png")), 1000)

    def test_multiseed_table_agrees_with_the_report(self):
        # plot_runs.py writes multiseed's table.md: the same mean ± sample std as the report (925 ± 7.1 at 500k).
        for seed, final in ((1, 920), (2, 930)):
            self.run_folder("ppe", seed, final)
            with open(os.path.join(self.dir, "ppe-s%d" % seed, "config.yaml"), "w") as f:
                f.write("method: ppe\ntask: walker-walk\nseed: %d\npreset: fast\nfeedback: {budget: 100}\n" % seed)
        p = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "lib", "plot_runs.py"),
                            os.path.join(self.dir, "ppe-s1"), os.path.join(self.dir, "ppe-s2"),
                            "--out", os.path.join(self.dir, "curves.png"), "--table-steps", "500000"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stdout)
        self.assertIn("| ppe | 500000 | 925.0 ± 7.1 | 2 |", p.stdout)

    def test_curves_with_the_published_figures(self):
        # The report draws curves.png from the runs its tables count, with the published figures at 500k; ppe s2
        # is in progress (run.log.tmp), so --finished-only plots one run of two.
        for seed, final in ((1, 920), (2, 930)):
            self.run_folder("ppe", seed, final)
            folder = os.path.join(self.dir, "ppe-s%d" % seed)
            with open(os.path.join(folder, "config.yaml"), "w") as f:
                f.write("method: ppe\ntask: walker-walk\nseed: %d\npreset: fast\nfeedback: {budget: 100}\n" % seed)
            with open(os.path.join(folder, "run.log" if seed == 1 else "run.log.tmp"), "w") as f:
                f.write("RESULTS_DIR %s\n" % folder)
        curves = os.path.join(self.dir, "curves.png")
        out, _ = self.report("ppe")
        self.assertIn("curves: %s (2 runs, the published figures at 500k beside them)" % curves, out)
        with open(curves, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        os.remove(curves)
        p = subprocess.run([BENCH, "e2e", "--methods", "ppe", "--seeds", "1,2", "--out", self.dir, "--report-only",
                            "--finished-only"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertIn("curves: %s (1 run, the published figures at 500k beside them)" % curves, p.stdout)
        self.assertTrue(os.path.exists(curves))
        # plot_runs.py itself: which figures it drew, where, and a method without a curve; a malformed one refused.
        plot = [os.path.join(ROOT, "scripts", "lib", "plot_runs.py"), os.path.join(self.dir, "ppe-s1"),
                os.path.join(self.dir, "ppe-s2"), "--out", curves]
        p = subprocess.run(plot + ["--reference", "ppe=908.09:55.3,qpa=796:148"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stdout)
        self.assertIn("published figures at step 500000: ppe 908.09 ± 55.3, qpa 796 ± 148 (no curve)", p.stdout)
        p = subprocess.run(plot + ["--reference", "ppe=908"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=120)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("--reference wants method=mean:std[,...], got 'ppe=908'", p.stdout)

    def test_finished_only_leaves_the_runs_in_progress_out(self):
        # ppe s1 finished (run.log with its results line), ppe s2 in progress at 200k (run.log.tmp), with its
        # feedback rounds; only --finished-only keeps s2 out of the return and accuracy tables.
        for seed, final in ((1, 920), (2, 400)):
            self.run_folder("ppe", seed, final)
            folder = os.path.join(self.dir, "ppe-s%d" % seed)
            with open(os.path.join(folder, "feedback.csv"), "w") as f:
                f.write("round,step,labelled_feedback,model_accuracy_after\n")
                for r in range(10):
                    f.write("%d,%d,%d,%g\n" % (r, 10000 + 20000 * r, 10 * (r + 1), 0.6 if seed == 1 else 0.8))
            if seed == 1:
                with open(os.path.join(folder, "run.log"), "w") as f:
                    f.write("RESULTS_DIR %s\n" % folder)
            else:
                with open(os.path.join(folder, "eval.csv")) as f:
                    rows = f.readlines()[:3]  # header, 100k, 200k
                with open(os.path.join(folder, "eval.csv"), "w") as f:
                    f.writelines(rows)
                with open(os.path.join(folder, "run.log.tmp"), "w") as f:
                    f.write("[walker-walk ppe s2] step 200000/500000 (40.0%) train | 200 steps/s | ETA 25m00s\n")
        out, records = self.report("ppe")
        self.assertIn("| ppe | 132 ± 74 (2) | 264 ± 147 (2) | 552 ± 0 (1) |", out)
        self.assertNotIn("finished runs only", out)
        self.assertIn("| ppe s2 | 200000 / 500000 (40.0 %) | 25m00s | running |", out)
        p = subprocess.run([BENCH, "e2e", "--methods", "ppe", "--seeds", "1,2", "--out", self.dir, "--report-only",
                            "--finished-only"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertEqual(p.returncode, 0, p.stdout)
        self.assertIn("finished runs only (--finished-only", p.stdout)
        self.assertIn("| ppe | 184 ± 0 (1) | 368 ± 0 (1) | 552 ± 0 (1) | 736 ± 0 (1) | 920 ± 0 (1) | 1000 s | 1 |",
                      p.stdout)
        self.assertIn("| ppe s2 | 200000 / 500000 (40.0 %) | 25m00s | running |", p.stdout)  # still listed
        self.assertIn("0.600 ± 0.000 (1)", p.stdout)
        self.assertNotIn("0.700", p.stdout)

    def test_versus_run_scores_each_model_against_that_run(self):
        # Two real smoke PEBBLE runs (a feedback round at step 1000, final checkpoints), their eval.csv then made
        # up to 500k; --versus-run pebble-s2 scores s1's model on its own episodes against s2's.
        for seed in (1, 2):
            folder = os.path.join(self.dir, "pebble-s%d" % seed)
            p = subprocess.run([os.path.join(ROOT, "scripts", "run"), "--preset", "smoke", "--method", "pebble",
                                "--seed", str(seed), "--set", "steps=1500", "--out", folder],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout[-3000:])
            self.run_folder("pebble", seed, 300 + 100 * seed)
        tool = subprocess.run([os.path.join(ROOT, "devel", "lib", "surf_core", "surf_score_reward"), "--model",
                               os.path.join(self.dir, "pebble-s1"), "--episodes",
                               os.path.join(self.dir, "pebble-s1", "checkpoint", "episodes.ckpt"), "--versus",
                               os.path.join(self.dir, "pebble-s2", "checkpoint", "episodes.ckpt")],
                              stdout=subprocess.PIPE, text=True, check=True).stdout
        accuracy, _, prefers = tool.splitlines()[2].split()[2:5]
        truth = tool.splitlines()[3].split()[-4]
        row = "| pebble s1 | 400 | %.3f | %.3f | %.3f |" % (float(prefers), float(truth), float(accuracy))

        def versus_report(*more):
            out_json = os.path.join(self.dir, "e2e.json")
            p = subprocess.run([BENCH, "e2e", "--methods", "pebble", "--seeds", "1,2", "--out", self.dir,
                                "--report-only", "--versus-run", "pebble-s2", "--json", out_json] + list(more),
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stdout)
            with open(out_json) as f:
                return p.stdout, {r["name"]: r["value"] for r in json.load(f)}
        out, records = versus_report()
        self.assertIn("do the final reward models prefer pebble-s2's behaviour (return 500)", out)
        self.assertIn(row, out)
        self.assertNotIn("| pebble s2 |", out.split("do the final reward models")[1])  # not against itself
        self.assertAlmostEqual(records["reward_prefers_versus/pebble/s1"], float(prefers), places=4)
        # A second --versus-run: a table of its own (s2's model against s1's episodes), records named by it.
        out, records = versus_report("--versus-run", "pebble-s1")
        self.assertIn(row, out)
        second = out.split("do the final reward models prefer pebble-s1's behaviour (return 400)")[1]
        self.assertIn("| pebble s2 | 500 |", second)
        self.assertIn("reward_prefers_versus/pebble-s1/pebble/s2", records)
        self.assertAlmostEqual(records["reward_prefers_versus/pebble/s1"], float(prefers), places=4)
        # Kept in the run's reward_versus.csv: the same row once the checkpoints are gone.
        self.assertTrue(os.path.exists(os.path.join(self.dir, "pebble-s1", "reward_versus.csv")))
        for seed in (1, 2):
            shutil.rmtree(os.path.join(self.dir, "pebble-s%d" % seed, "checkpoint"))
        out, _ = versus_report()
        self.assertIn(row, out)

    def test_target_when_surf_is_the_best_learner(self):
        for seed in range(1, 6):
            self.run_folder("surf", seed, 500 + 10 * seed)
            self.run_folder("pebble", seed, 400)
        out, _ = self.report("pebble,surf", "1,2,3,4,5")
        self.assertIn("target at 500k (issue 18): best learner surf 530 over 5 seeds: >= 910 no; >= surf + 250 no "
                      "(the best is surf)\n", out)


    def test_target_is_judged_over_the_methods_with_all_their_seeds(self):
        # Five seeds of surf and ppe, two of a method with a higher mean: the verdict is ppe's, the other named.
        for seed in range(1, 6):
            self.run_folder("surf", seed, 500)
            self.run_folder("ppe", seed, 700 + 10 * seed)
        for seed in (1, 2):
            self.run_folder("qpa", seed, 900)
        out, _ = self.report("surf,ppe,qpa", "1,2,3,4,5")
        self.assertIn("target at 500k (issue 18): best learner ppe 730 over 5 seeds: >= 910 no; >= surf + 250 = 750 "
                      "no (final over the methods with 5 seeds; not counted, fewer seeds: qpa 900 over 2)\n", out)

if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "bench_e2e_report", BenchE2eReport)
