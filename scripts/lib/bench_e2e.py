#!/usr/bin/python3
"""End-to-end benchmark: walker-walk with 100 oracle queries (10 per round, every 20k steps), 500k steps, methods
sac / pebble / surf, several seeds, preset fast; reports the true return (mean +- std over seeds) at 100k..500k and
the wall time per run, next to the reference code's published figures at 500k (PEBBLE 453 +- 159, SURF 661 +- 92).

Runs go through scripts/multiseed into --out (default results/e2e); finished runs are kept, so an interrupted
campaign continues where it stopped (an interrupted run resumes from its last checkpoint, every 20k steps; "wall per run" is then the compute time). This takes hours per run on
a 2-core machine: start it in the background, e.g.
    nohup scripts/bench e2e --json results/e2e/e2e.json > results/e2e.log 2>&1 &
--report-only summarises whatever runs exist without starting any.

The report also scores each finished pebble / surf run's final reward model against the true reward
(surf_score_reward, 5000 pairs of 50 steps): on the run's own last 100 training episodes (where its agent
plateaued) and, with --score-episodes FILE (default: the label-efficiency benchmark's held-out episodes when they
exist), on one episode set shared by all runs.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
STEPS = [100000, 200000, 300000, 400000, 500000]
REFERENCE = {"pebble": (453.43, 159.43), "surf": (661.01, 91.72)}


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


def reward_model_report(args, records):
    finished = []
    for method in [m for m in args.methods.split(",") if m != "sac"]:
        for seed in args.seeds.split(","):
            folder = os.path.join(args.out, "%s-s%s" % (method, seed))
            rows = read_eval(folder)
            if rows and int(rows[-1]["step"]) == STEPS[-1] and \
                    os.path.exists(os.path.join(folder, "checkpoint", "reward.ckpt")):
                finished.append((method, seed, folder))
    if not finished:
        return
    shared = args.score_episodes
    if shared is None:
        default = os.path.join(ROOT, "results", "label_efficiency", "walker_walk_episodes.ckpt.heldout")
        shared = default if os.path.exists(default) else ""
    common = score_models([f for _, _, f in finished], shared) if shared else {}
    print("\nfinal reward models against the true reward (surf_score_reward, 5000 pairs of 50 steps):")
    print("| run | own last 100 episodes: accuracy / pearson | %s |" %
          ("shared episodes (%s): accuracy / pearson" % os.path.basename(shared) if shared else "—"))
    print("|---|---|---|")
    own_by_method = {}
    for method, seed, folder in finished:
        own = score_models([folder], os.path.join(folder, "checkpoint", "episodes.ckpt")).get(folder)
        cells = ["%.3f / %.3f" % own if own else "—", "%.3f / %.3f" % common[folder] if folder in common else "—"]
        print("| %s s%s | %s | %s |" % (method, seed, cells[0], cells[1]))
        if own:
            own_by_method.setdefault(method, []).append(own[0])
        if folder in common:
            records.append({"name": "reward_acc_shared/%s/s%s" % (method, seed), "value": common[folder][0],
                            "unit": "fraction"})
    for method, values in own_by_method.items():
        records.append({"name": "reward_acc_own/%s" % method, "value": float(np.mean(values)), "unit": "fraction"})


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=os.path.join(ROOT, "results", "e2e"))
    parser.add_argument("--methods", default="sac,pebble,surf")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--preset", default="fast")
    parser.add_argument("--json", help="write the figures as a JSON list of {name, value, unit}")
    parser.add_argument("--report-only", action="store_true", help="do not run, only summarise existing runs")
    parser.add_argument("--score-episodes", help="episode store on which every final reward model is scored "
                        "(default: results/label_efficiency/walker_walk_episodes.ckpt.heldout if it exists)")
    args, passthrough = parser.parse_known_args()

    if not args.report_only:
        cmd = [os.path.join(ROOT, "scripts", "multiseed"), "--out", args.out, "--methods", args.methods,
               "--seeds", args.seeds, "--table-steps", ",".join(map(str, STEPS)), "--task", "walker-walk",
               "--preset", args.preset, "--budget", "100", "--per-round", "10", "--interval", "20000",
               "--steps", "500000"] + passthrough
        print("+ " + " ".join(cmd), flush=True)
        status = subprocess.call(cmd)
        if status != 0:
            print("bench e2e: multiseed failed (exit %d); reporting what exists" % status, file=sys.stderr)

    records = []
    print("\n| method | " + " | ".join("%dk" % (s // 1000) for s in STEPS) + " | wall per run | runs |")
    print("|---|" + "---|" * (len(STEPS) + 2))
    for method in args.methods.split(","):
        runs = [read_eval(os.path.join(args.out, "%s-s%s" % (method, seed))) for seed in args.seeds.split(",")]
        runs = [r for r in runs if r]
        cells = []
        for step in STEPS:
            values = [float(row["mean_return"]) for r in runs for row in r if int(row["step"]) == step]
            if values:
                mean, std = float(np.mean(values)), float(np.std(values))  # population std (n), as the reference's
                cells.append("%.0f ± %.0f (%d)" % (mean, std, len(values)))
                records.append({"name": "return/%s/%d" % (method, step), "value": mean, "unit": "return"})
                records.append({"name": "return_std/%s/%d" % (method, step), "value": std, "unit": "return"})
            else:
                cells.append("—")
        finished = [float(r[-1]["wall_s"]) for r in runs if int(r[-1]["step"]) == STEPS[-1]]
        wall = "%.0f s" % np.mean(finished) if finished else "—"
        if finished:
            records.append({"name": "wall_s/%s" % method, "value": float(np.mean(finished)), "unit": "s"})
        print("| %s | %s | %s | %d |" % (method, " | ".join(cells), wall, len(runs)))
    print("\nreference code at 500k (5 seeds, third-party re-run): " +
          ", ".join("%s %.0f ± %.0f" % (m, a, b) for m, (a, b) in REFERENCE.items()))
    reward_model_report(args, records)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(records, f, indent=1)
        print("bench e2e: wrote %s" % args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
