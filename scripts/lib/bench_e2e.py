#!/usr/bin/python3
"""End-to-end benchmark of one task (--task, default walker-walk), methods sac / pebble / surf, several seeds.

walker-walk: 100 oracle queries (10 per round, every 20k steps), 500k steps, preset fast; cheetah-run (100 queries)
and quadruped-walk (1000): their task blocks, 1M steps, preset fast, PPE's Table 1 beside them; Meta-world tasks (mw-...):
the task's own block of launch/config/experiment.yaml (queries, rounds, steps, SAC 3x256), preset paper. Reports the
true return and, for Meta-world, the success rate in % (mean +- sample std over seeds; --population-std for the
reference's n-divided std) at every 100k steps and the wall time per run, next to the published figures.

Runs go through scripts/multiseed into --out (default results/e2e); finished runs are kept, so an interrupted
campaign continues where it stopped (an interrupted run resumes from its last checkpoint, every 20k steps; "wall
per run" is then the compute time). Ctrl-C, SIGTERM or SIGHUP stops the campaign politely (scripts/multiseed
--help: each run saves a checkpoint and stops), then reports what exists and exits with 128 + the signal. This
takes hours per run on a 2-core machine: start it in the background, e.g.
    nohup scripts/bench e2e --json results/e2e/e2e.json > results/e2e.log 2>&1 &
--report-only summarises whatever runs exist without starting any, with a table of the runs in progress (their
last progress line: step, ETA, and whether the log is still being written). Its tables count the runs in
progress at the steps they have reached; --finished-only leaves them out (a mid-campaign report to commit).
Under the mean ± std table, each seed's return at the last step shows the spread behind it; <out>/curves.png
plots the same runs with the published figures beside them.

The report also scores each finished pebble / surf run's final reward model against the true reward
(surf_score_reward, 5000 pairs of 50 steps): on the run's own last training episodes (its query pool: 100, or 10
for qpa / ppe; where its agent plateaued) and, with --score-episodes FILE (default: the label-efficiency
benchmark's held-out episodes when they exist), on one episode set shared by all runs, and with --versus-run RUN
on pairs that set the run's own last episodes against RUN's (does the model prefer the better run's behaviour?
scripts/lib/reward_versus.py). It also tabulates and plots (<out>/reward_accuracy.png) each method's reward-model
accuracy after its feedback rounds, at a quarter, half, three quarters and all of its labels
(scripts/lib/reward_accuracy.py), each run's final return beside the best episode its last round could show
(pool_best.png) and, for walker-walk, its state coverage (state_coverage.png): see diagnostics_report.
"""
import argparse
import csv
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np

import reward_accuracy
import reward_versus
import campaign_target
import query_pool_best
import run_state
import state_coverage

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Per task: the campaign's fixed options (walker's are the yaml defaults written out, as earlier campaigns ran them),
# its default preset, and the published figures at the final step (re-runs of the official code: PPE, NeurIPS 2025,
# Table 1, 5 seeds; Meta-world in success %). Tasks not listed run their yaml block with preset paper.
PROTOCOL = {
    "walker-walk": {"options": ["--budget", "100", "--per-round", "10", "--interval", "20000", "--steps", "500000"],
                    "preset": "fast", "metric": "return",
                    "reference": {"pebble": (453.43, 159.43), "surf": (661.01, 91.72), "qpa": (796.08, 147.94),
                                  "ppe": (908.09, 55.30)},
                    # Issue 18 item 5: the best preference method >= 910 at 500k over 5 seeds, and >= SURF + 250.
                    "target": {"at_least": 910.0, "over": "surf", "margin": 250.0, "seeds": 5}},
    # Issue 18 item 6: the task blocks of experiment.yaml give cheetah-run 100 queries (10 every 20k steps) and
    # quadruped-walk 1000 (100 every 30k), 1M steps; references: PPE Table 1 (re-runs of the official code).
    "cheetah-run": {"preset": "fast", "metric": "return",
                    "reference": {"pebble": (545.77, 130.00), "surf": (556.78, 59.32), "qpa": (578.89, 133.14),
                                  "ppe": (644.91, 30.37)}},
    "quadruped-walk": {"preset": "fast", "metric": "return",
                       "reference": {"pebble": (364.46, 138.98), "surf": (554.20, 279.01), "qpa": (621.51, 259.35),
                                     "ppe": (660.71, 179.67)}},
    "mw-window-open": {"metric": "success", "reference": {"pebble": (87.14, 17.08), "surf": (87.29, 26.99),
                                                          "qpa": (90.15, 20.09), "ppe": (100.0, 0.0)}},
    "mw-door-open": {"metric": "success", "reference": {"pebble": (72.42, 35.82), "surf": (91.47, 11.04),
                                                        "qpa": (100.0, 0.0), "ppe": (100.0, 0.0)}},
    "mw-button-press": {"metric": "success", "reference": {"pebble": (76.69, 6.02), "surf": (78.81, 14.38),
                                                           "qpa": (72.28, 29.81), "ppe": (90.06, 5.43)}},
    "mw-drawer-open": {"metric": "success", "reference": {"pebble": (20.0, 44.72), "surf": (40.09, 54.89),
                                                          "qpa": (40.09, 54.89), "ppe": (79.61, 44.55)}},
    "mw-sweep-into": {"metric": "success", "reference": {"pebble": (75.45, 43.11), "surf": (57.81, 53.09),
                                                         "qpa": (80.67, 27.0), "ppe": (96.47, 8.47)}},
    "mw-hammer": {"metric": "success", "reference": {"pebble": (41.31, 53.57), "surf": (85.23, 26.18),
                                                     "qpa": (78.75, 44.04), "ppe": (96.27, 5.19)}},
}


def task_steps(task, preset, passthrough):
    """Total steps of the campaign's runs, from the resolved configuration (scripts/run --print-config)."""
    cmd = [os.path.join(ROOT, "scripts", "run"), "--task", task, "--preset", preset, "--print-config"] + \
        PROTOCOL.get(task, {}).get("options", []) + [a for a in passthrough if a != "--"]
    out = subprocess.run(cmd, capture_output=True, text=True)
    for line in out.stdout.splitlines():
        if line.startswith("steps:"):
            return int(line.split()[1])
    sys.exit("bench e2e: could not resolve the steps of %s (%s): %s" % (task, " ".join(cmd), out.stderr.strip()))


def counted(args, folder):
    """Whether a run folder enters the tables: any folder that exists, or with --finished-only a finished one
    (scripts/lib/run_state.py's done)."""
    return os.path.isdir(folder) and (not args.finished_only or run_state.is_done(folder))


def read_eval(folder):
    path = os.path.join(folder, "eval.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return list(csv.DictReader(f))


def score_models(folders, episodes):
    """{folder: (accuracy, pearson)} from surf_score_reward on `episodes`; {} when the tool is missing."""
    exe = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_score_reward")
    if not folders or not os.path.exists(exe):
        return {}
    cmd = [exe, "--episodes", episodes]
    for f in folders:
        cmd += ["--model", f]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        print("bench e2e: %s failed: %s" % (" ".join(cmd), out.stderr.strip()), file=sys.stderr)
        return {}
    scores = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 5 and parts[0].isdigit():
            scores[folders[int(parts[0])]] = (float(parts[2]), float(parts[3]))
    return scores


SCORES_FILE = "reward_scores.csv"  # per run folder: the final model's scores, kept so they outlive the checkpoint


def cached_scores(folder):
    path = os.path.join(folder, SCORES_FILE)
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return {row["episodes"]: (float(row["accuracy"]), float(row["pearson"])) for row in csv.DictReader(f)}


def score_once(folder, episodes, key):
    """The run's final reward model scored on `episodes`, computed once and kept in the run's reward_scores.csv
    (campaigns committed under docs/results/ have no checkpoints, but keep their scores)."""
    known = cached_scores(folder)
    if key in known:
        return known[key]
    if not os.path.exists(os.path.join(folder, "checkpoint", "reward.ckpt")) or not os.path.exists(episodes):
        return None
    score = score_models([folder], episodes).get(folder)
    if score:
        path = os.path.join(folder, SCORES_FILE)
        new_file = not os.path.exists(path)
        with open(path, "a") as f:
            if new_file:
                f.write("episodes,accuracy,pearson\n")
            f.write("%s,%.6f,%.6f\n" % (key, score[0], score[1]))
    return score


def reward_model_report(args, records):
    finished = []
    for method in [m for m in args.methods.split(",") if m != "sac"]:
        for seed in args.seeds.split(","):
            folder = os.path.join(args.out, "%s-s%s" % (method, seed))
            rows = read_eval(folder)
            if rows and int(rows[-1]["step"]) == args.steps[-1] and \
                    (os.path.exists(os.path.join(folder, "checkpoint", "reward.ckpt")) or cached_scores(folder)):
                finished.append((method, seed, folder))
    if not finished:
        return
    shared = args.score_episodes
    if shared is None and args.task == "walker-walk":
        default = os.path.join(ROOT, "results", "label_efficiency", "walker_walk_episodes.ckpt.heldout")
        shared = default if os.path.exists(default) else ""
    shared = shared or ""
    print("\nfinal reward models against the true reward (surf_score_reward, 5000 pairs of 50 steps):")
    print("| run | own last episodes (its query pool: 100, or 10 for qpa / ppe): accuracy / pearson | %s |" %
          ("shared episodes (%s): accuracy / pearson" % os.path.basename(shared) if shared else "—"))
    print("|---|---|---|")
    own_by_method = {}
    for method, seed, folder in finished:
        own = score_once(folder, os.path.join(folder, "checkpoint", "episodes.ckpt"), "own")
        common = score_once(folder, shared, os.path.basename(shared)) if shared else None
        cells = ["%.3f / %.3f" % own if own else "—", "%.3f / %.3f" % common if common else "—"]
        print("| %s s%s | %s | %s |" % (method, seed, cells[0], cells[1]))
        if own:
            own_by_method.setdefault(method, []).append(own[0])
        if common:
            records.append({"name": "reward_acc_shared/%s/s%s" % (method, seed), "value": common[0],
                            "unit": "fraction"})
    for method, values in own_by_method.items():
        records.append({"name": "reward_acc_own/%s" % method, "value": float(np.mean(values)), "unit": "fraction"})
    for versus_run in args.versus_run or []:
        versus = os.path.join(args.out, versus_run)
        versus_rows = read_eval(versus)
        if not versus_rows:
            print("bench e2e: --versus-run %s: no eval.csv in %s" % (versus_run, versus), file=sys.stderr)
            continue
        runs = [(m, s, f, float(read_eval(f)[-1]["mean_return"])) for m, s, f in finished]
        # The first versus run's records keep their names; a further one's name it.
        tag = "" if versus_run == args.versus_run[0] else versus_run
        reward_versus.report(runs, versus, float(versus_rows[-1]["mean_return"]), records, tag=tag)


def finished_runs(args, sac=True):
    """({"<method> s<seed>": folder}, {name: final return}) of the runs finished at the last step, in order."""
    runs, finals = {}, {}
    for method in [m for m in args.methods.split(",") if sac or m != "sac"]:
        for seed in args.seeds.split(","):
            folder = os.path.join(args.out, "%s-s%s" % (method, seed))
            rows = read_eval(folder)
            if rows and int(rows[-1]["step"]) == args.steps[-1] and run_state.is_done(folder):
                runs["%s s%s" % (method, seed)] = folder
                finals["%s s%s" % (method, seed)] = float(rows[-1]["mean_return"])
    return runs, finals


def diagnostics_report(args):
    """Finished runs' final return beside the best episode their last round could show (<out>/pool_best.png), and
    for known tasks their state coverage (<out>/state_coverage.png; measured once, kept in the run folder)."""
    runs, finals = finished_runs(args, sac=False)
    query_pool_best.report(list(runs.items()), finals, os.path.join(args.out, "pool_best.png"), args.task)
    if args.task in state_coverage.TASKS:
        runs, finals = finished_runs(args)
        measured = [(name, folder) for name, folder in runs.items() if state_coverage.measure_once(folder)]
        state_coverage.report(measured, finals, os.path.join(args.out, "state_coverage.png"), args.task)


PROGRESS = re.compile(r"step (\d+)/(\d+) \(([\d.]+)%\).*\| ETA ([^|]+?)\s*(?:\||$)")


def progress_report(args):
    """Runs not finished yet: their last progress line (scripts/run's, with the run's ETA) and how old it is."""
    lines = []
    for method in args.methods.split(","):
        for seed in args.seeds.split(","):
            folder = os.path.join(args.out, "%s-s%s" % (method, seed))
            log = os.path.join(folder, "run.log.tmp")  # multiseed renames it to run.log when the run ends
            if not os.path.exists(log):
                continue
            last = None
            with open(log, errors="replace") as f:
                for line in f:
                    m = PROGRESS.search(line)
                    if m:
                        last = m
            age = time.time() - os.path.getmtime(log)
            state = "running" if age < 600 else "stopped %.1f h ago" % (age / 3600)
            if last:
                lines.append("| %s s%s | %s / %s (%s %%) | %s | %s |" % (method, seed, last.group(1), last.group(2),
                                                                        last.group(3), last.group(4).strip(), state))
            else:
                lines.append("| %s s%s | — | — | %s |" % (method, seed, state))
    if lines:
        print("\nruns in progress (their last progress line; the ETA counts the rounds to come, docs/loop.md):")
        print("| run | step | ETA then | state |")
        print("|---|---|---|---|")
        print("\n".join(lines))


def round_accuracy_report(args, records):
    """The reward model's accuracy after each feedback round (feedback.csv), per method over its seeds, finished
    runs and runs in progress alike (finished ones only with --finished-only): how good a reward each method's
    agent had along the run. Plot in <out>/reward_accuracy.png."""
    folders = [os.path.join(args.out, "%s-s%s" % (m, s)) for m in args.methods.split(",") if m != "sac"
               for s in args.seeds.split(",")]
    groups = reward_accuracy.group_runs([f for f in folders if counted(args, f)])
    if not groups:
        return
    lines, round_records = reward_accuracy.table(groups, reward_accuracy.default_label_points(groups))
    print("\nreward-model accuracy after the round (feedback.csv model_accuracy_after: 1000 fresh pairs of each "
          "run's own latest episodes; mean ± sample std over seeds, seeds):")
    print("\n".join(lines))
    queries = reward_accuracy.query_table(groups)
    if queries:
        print("\nthe rounds' queries (feedback.csv query_*: mean over a run's rounds; mean ± sample std over seeds):")
        print("\n".join(queries))
        finals = {}
        for method, runs in groups.items():
            for name, _ in runs:
                rows = read_eval(os.path.join(args.out, name)) or []
                if rows and int(rows[-1]["step"]) == args.steps[-1]:
                    finals[name] = float(rows[-1]["mean_return"])
        print("\nthe rounds' queries per run (mean over its rounds), beside its return at %dk:" %
              (args.steps[-1] // 1000))
        print("\n".join(reward_accuracy.query_runs_table(groups, finals)))
        gap_png = os.path.join(args.out, "query_gap.png")
        if reward_accuracy.gap_plot(groups, finals, gap_png, "%s: the queries' true reward gap and the final "
                                    "return, per run" % args.task):
            print("plot: %s (each run's return at %dk against its queries' gap)" % (gap_png, args.steps[-1] // 1000))
    out = os.path.join(args.out, "reward_accuracy.png")
    reward_accuracy.plot(groups, out, "%s: reward-model accuracy over the feedback rounds" % args.task)
    print("plot: %s" % out)
    records.extend(round_records)


def curves_plot(args, metric, reference):
    """<out>/curves.png: the learning curves of the runs the tables count (plot_runs.py, mean ± sample std over
    seeds per method), with the published figures at the last step beside them (on the return axis only)."""
    folders = [os.path.join(args.out, "%s-s%s" % (m, s))
               for m in args.methods.split(",") for s in args.seeds.split(",")]
    folders = [f for f in folders if counted(args, f) and os.path.isfile(os.path.join(f, "config.yaml"))
               and (read_eval(f) or [])]
    if not folders:
        return
    out = os.path.join(args.out, "curves.png")
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "lib", "plot_runs.py")] + folders + ["--out", out]
    if reference and metric == "return":
        cmd += ["--reference", ",".join("%s=%g:%g" % (m, a, b) for m, (a, b) in reference.items()),
                "--reference-step", str(args.steps[-1]),
                "--reference-label", "published at %dk (PPE Table 1, 5 seeds)" % (args.steps[-1] // 1000)]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        print("curves: plot_runs.py failed (exit %d): %s" % (p.returncode, p.stdout.strip()), file=sys.stderr)
        return
    print("\ncurves: %s (%d run%s%s)" % (out, len(folders), "" if len(folders) == 1 else "s",
                                         ", the published figures at %dk beside them" % (args.steps[-1] // 1000)
                                         if reference and metric == "return" else ""))


def seeds_report(args, per_seed):
    """Each seed's return at the last step, per method: the spread behind a mean ± std (on walker some seeds find
    the walk and others settle on a plateau, so the mean alone hides which). per_seed = {method: {seed: value}}."""
    if not per_seed:
        return
    seeds = args.seeds.split(",")
    print("\nreturn at %dk per seed (— : no finished run):" % (args.steps[-1] // 1000))
    print("| method | " + " | ".join("s%s" % s for s in seeds) + " |")
    print("|---|" + "---|" * len(seeds))
    for method in args.methods.split(","):
        if method in per_seed:
            print("| %s | %s |" % (method, " | ".join("%.0f" % per_seed[method][s] if s in per_seed[method] else "—"
                                                    for s in seeds)))


def summarise(values, population):
    mean = float(np.mean(values))
    std = float(np.std(values, ddof=0 if population or len(values) < 2 else 1))
    return mean, std


STOP_STATUSES = {130: "SIGINT", 143: "SIGTERM", 129: "SIGHUP"}  # multiseed's exit status after a stop request


def run_campaign(cmd):
    """Runs multiseed and waits for it to end. A stop request (Ctrl-C, SIGTERM, SIGHUP) is passed on to it rather
    than ending this process, so multiseed can stop its runs politely and this still reports. multiseed has its
    own process group, so a terminal's Ctrl-C or a signal to this one's group reaches it only this way, once (a
    second request would make its runs quit at once)."""
    child = subprocess.Popen(cmd, process_group=0)
    handlers = {}
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        handlers[sig] = signal.signal(sig, lambda signum, frame: child.send_signal(signum))
    try:
        return child.wait()
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="walker-walk", help="any task of the yaml (default walker-walk)")
    parser.add_argument("--out", help="campaign folder (default results/e2e for walker-walk, else results/e2e-<task>)")
    parser.add_argument("--methods", default="sac,pebble,surf")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--preset", help="default: fast for walker-walk, cheetah-run and quadruped-walk, paper for the others")
    parser.add_argument("--population-std", action="store_true",
                        help="std over seeds divided by n (the reference's), not n-1")
    parser.add_argument("--json", help="write the figures as a JSON list of {name, value, unit}")
    parser.add_argument("--jobs", type=int, default=1,
                        help="runs at once (scripts/multiseed --jobs; default 1). Their wall times are then "
                        "shared-machine figures")
    parser.add_argument("--hours", help="stop the campaign politely after this many hours (scripts/multiseed "
                        "--hours: the running runs checkpoint, re-running resumes them), then report")
    parser.add_argument("--fit", action="store_true",
                        help="with --hours: start only the runs whose estimated run time fits before the deadline "
                        "(scripts/multiseed --fit), for a session whose machine may be fresh next time")
    parser.add_argument("--order", choices=["methods", "seeds"], default="methods",
                        help="scripts/multiseed --order: every seed of a method before the next (methods, default), "
                        "or seed 1 of every method first (seeds: a campaign stopped early has seeds of each method)")
    parser.add_argument("--report-only", action="store_true", help="do not run, only summarise existing runs")
    parser.add_argument("--finished-only", action="store_true",
                        help="leave the runs in progress out of the return, reward-accuracy and query tables (they "
                        "keep their progress lines): a report to commit mid-campaign, whose columns then have the "
                        "same runs all along")
    parser.add_argument("--versus-run", metavar="RUN", action="append",
                        help="a run folder of --out (e.g. ppe-s1): also score each finished run's final reward model "
                        "on pairs of its own last episodes against RUN's (scripts/lib/reward_versus.py); repeatable, a table per RUN")
    parser.add_argument("--score-episodes", help="episode store on which every final reward model is scored "
                        "(default for walker-walk: results/label_efficiency/walker_walk_episodes.ckpt.heldout if it "
                        "exists)")
    args, passthrough = parser.parse_known_args()
    protocol = PROTOCOL.get(args.task, {})
    args.preset = args.preset or protocol.get("preset", "paper")
    args.out = args.out or os.path.join(ROOT, "results", "e2e" if args.task == "walker-walk" else "e2e-" + args.task)
    total = task_steps(args.task, args.preset, passthrough)
    args.steps = list(range(100000, total + 1, 100000 if total <= 1000000 else 200000))
    metric = protocol.get("metric", "success" if args.task.startswith("mw-") else "return")

    status = 0
    if not args.report_only:
        cmd = [os.path.join(ROOT, "scripts", "multiseed"), "--out", args.out, "--methods", args.methods,
               "--seeds", args.seeds, "--table-steps", ",".join(map(str, args.steps)), "--task", args.task,
               "--preset", args.preset, "--jobs", str(args.jobs), "--order", args.order] + \
            (["--hours", args.hours] if args.hours else []) + (["--fit"] if args.fit else []) + \
            protocol.get("options", []) + passthrough
        print("+ " + " ".join(cmd), flush=True)
        status = run_campaign(cmd)
        if status in STOP_STATUSES:
            print("bench e2e: stopped by %s (re-run to resume); reporting what exists" % STOP_STATUSES[status],
                  file=sys.stderr)
        elif status == 3:
            print("bench e2e: stopped at the --hours deadline (re-run to resume); reporting what exists",
                  file=sys.stderr)
        elif status != 0:
            print("bench e2e: multiseed failed (exit %d); reporting what exists" % status, file=sys.stderr)

    records, finals, per_seed = [], {}, {}
    std_name = "population std" if args.population_std else "sample std"
    if args.finished_only:
        print("\nfinished runs only (--finished-only; scripts/lib/run_state.py): runs in progress are left out of "
              "the tables")
    columns = [("return", "mean_return", "return")] + \
        ([("success", "success_rate", "%")] if metric == "success" else [])
    for name, column, unit in columns:
        print("\n%s on %s (mean ± %s over seeds, number of seeds):" % (name, args.task, std_name))
        print("| method | " + " | ".join("%dk" % (s // 1000) for s in args.steps) + " | wall per run | runs |")
        print("|---|" + "---|" * (len(args.steps) + 2))
        for method in args.methods.split(","):
            folders = [os.path.join(args.out, "%s-s%s" % (method, seed)) for seed in args.seeds.split(",")]
            seeded = [(seed, read_eval(f)) for seed, f in zip(args.seeds.split(","), folders) if counted(args, f)]
            seeded = [(seed, r) for seed, r in seeded if r]
            runs = [r for _, r in seeded]
            cells = []
            for step in args.steps:
                values = [float(row[column]) for r in runs for row in r if int(row["step"]) == step]
                if values and step == args.steps[-1] and name == "return":
                    finals[method] = values
                    per_seed[method] = {seed: float(row[column]) for seed, r in seeded
                                        for row in r if int(row["step"]) == step}
                if values:
                    mean, std = summarise(values, args.population_std)
                    cells.append("%.0f ± %.0f (%d)" % (mean, std, len(values)))
                    records.append({"name": "%s/%s/%d" % (name, method, step), "value": mean, "unit": unit})
                    records.append({"name": "%s_std/%s/%d" % (name, method, step), "value": std, "unit": unit})
                else:
                    cells.append("—")
            finished = [float(r[-1]["wall_s"]) for r in runs if int(r[-1]["step"]) == args.steps[-1]]
            wall = "%.0f s" % np.mean(finished) if finished else "—"
            if finished and name == "return":
                records.append({"name": "wall_s/%s" % method, "value": float(np.mean(finished)), "unit": "s"})
            print("| %s | %s | %s | %d |" % (method, " | ".join(cells), wall, len(runs)))
    seeds_report(args, per_seed)
    reference = protocol.get("reference")
    if reference:
        print("\npublished at %dk (%s, re-runs of the official code, PPE NeurIPS 2025 Table 1, 5 seeds): " %
              (args.steps[-1] // 1000, "success %" if metric == "success" else "return") +
              ", ".join("%s %.0f ± %.0f" % (m, a, b) for m, (a, b) in reference.items()))
    if protocol.get("target"):
        campaign_target.report(args.steps[-1], protocol["target"], finals)
    curves_plot(args, metric, reference)
    progress_report(args)
    round_accuracy_report(args, records)
    reward_model_report(args, records)
    diagnostics_report(args)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(records, f, indent=1)
        print("bench e2e: wrote %s" % args.json)
    return status if not args.report_only and status in STOP_STATUSES else 0


if __name__ == "__main__":
    sys.exit(main())
