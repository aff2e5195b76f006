#!/usr/bin/python3
"""Where long runs stand: for each run folder, the step reached, its evaluations, the measured training rate and
the projected time to the end, as markdown (for the README of a partial campaign).

Reads each folder's config.yaml, train.csv, eval.csv and feedback.csv (scripts/run writes them; the wall_s
columns count the run's time across resumes). Two rates, both measured on the run's own rows:
  - training rate: the median steps/s of the last --episodes training episodes that held no evaluation and no
    feedback round (the agent's stepping and updates only);
  - overall rate: steps since the end of the seed phase over the wall time since then (evaluations and feedback
    rounds included, in the share the run has had so far: later rounds may cost more, e.g. SURF-pixel's grow with
    the labels).
The projections are the steps left divided by each rate: arithmetic, not measurements.

Pixel runs count agent steps; frames = agent steps x pixels.action_repeat (shown beside them)."""
import argparse
import csv
import os
import statistics
import sys

import yaml


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def hours(seconds):
    if seconds < 3600:
        return "%.0f min" % (seconds / 60.0)
    return "%.1f h" % (seconds / 3600.0) if seconds < 2 * 86400 else "%.1f days" % (seconds / 86400.0)


class Run:
    def __init__(self, folder):
        self.folder = folder.rstrip("/")
        path = os.path.join(self.folder, "config.yaml")
        if not os.path.exists(path):
            raise ValueError("%s: no config.yaml (not a run folder)" % self.folder)
        with open(path) as f:
            self.config = yaml.safe_load(f) or {}
        for key in ("task", "method", "steps"):
            if key not in self.config:
                raise ValueError("%s: config.yaml has no %r" % (path, key))
        self.pixels = self.config.get("observation") == "pixels"
        self.repeat = int((self.config.get("pixels") or {}).get("action_repeat", 1)) if self.pixels else 1
        schedule = self.config.get("schedule") or {}
        self.seed_steps = int(schedule.get("seed_steps", 0)) + int(schedule.get("unsup_steps", 0))
        self.train = [(int(r["step"]), float(r["wall_s"])) for r in read_csv(os.path.join(self.folder, "train.csv"))]
        self.evals = read_csv(os.path.join(self.folder, "eval.csv"))
        self.rounds = read_csv(os.path.join(self.folder, "feedback.csv"))

    def name(self):
        return "%s-s%s" % (self.config["method"], self.config.get("seed", "?"))

    def reached(self):
        """(last step, the run's wall seconds then): the later of train.csv's and eval.csv's last rows."""
        rows = list(self.train[-1:]) + [(int(r["step"]), float(r["wall_s"])) for r in self.evals[-1:]]
        return max(rows, key=lambda r: r[1]) if rows else (0, 0.0)

    def training_rate(self, episodes):
        """Median steps/s over the last `episodes` clean training episodes (None when there are none)."""
        # An evaluation or round at an episode's boundary step may land in either neighbour: both are left out.
        busy = [int(r["step"]) for r in self.evals] + [int(r["step"]) for r in self.rounds]
        rates = []
        for (s0, w0), (s1, w1) in zip(self.train, self.train[1:]):
            if s0 < self.seed_steps or w1 <= w0 or any(s0 <= b <= s1 for b in busy):
                continue
            rates.append((s1 - s0) / (w1 - w0))
        rates = rates[-episodes:]
        return (statistics.median(rates), len(rates)) if rates else (None, 0)

    def overall_rate(self):
        after = [(s, w) for s, w in self.train if s >= self.seed_steps]
        if len(after) < 2 or after[-1][1] <= after[0][1]:
            return None
        return (after[-1][0] - after[0][0]) / (after[-1][1] - after[0][1])

    def markdown(self, episodes, every=0):
        total = int(self.config["steps"])
        step, wall = self.reached()
        unit = "agent steps" if self.pixels else "steps"
        frames = " (%d frames)" % (total * self.repeat) if self.pixels else ""
        lines = ["### %s: %s %s, %d %s%s, seed %s" % (self.name(), self.config["task"], self.config["method"], total,
                                                       unit, frames, self.config.get("seed", "?")),
                 "- reached %s %d (%.2f %%), wall time of the run so far %s" % (unit[:-1], step, 100.0 * step / total,
                                                                              hours(wall))]
        if self.evals:
            meta = self.config["task"].startswith("mw-")
            head = "| %s |%s return (mean ± std over the episodes) |%s run wall time |" % (
                unit[:-1], " frames |" if self.pixels else "", " success % |" if meta else "")
            lines += ["", head, "|" + "---|" * (head.count("|") - 1)]
            for r in self.evals:
                s = int(r["step"])
                if every and s % every and r is not self.evals[-1]:
                    continue
                cells = [str(s)] + ([str(s * self.repeat)] if self.pixels else [])
                cells.append("%.1f ± %.1f" % (float(r["mean_return"]), float(r["std_return"])))
                if meta:
                    cells.append("%.0f" % float(r["success_rate"]))  # eval.csv holds it in %
                cells.append(hours(float(r["wall_s"])))
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
        else:
            lines.append("- no evaluation yet (every %s %s)" % ((self.config.get("schedule") or {}).get("eval_every", "?"),
                                                                unit))
        left = max(0, total - step)
        rate, n = self.training_rate(episodes)
        overall = self.overall_rate()
        if rate:
            per = "%.2f s" % (1.0 / rate) if rate < 10 else "%.1f ms" % (1000.0 / rate)
            line = "- training rate (median of the last %d clean episodes): %.2f %s/s = %s per %s" % (
                n, rate, unit, per, unit[:-1])
            lines.append(line + ("; the %d %s left at that rate: **%s**" % (left, unit, hours(left / rate))
                                 if left else ""))
        if overall:
            line = "- overall rate since the seed phase (evaluations and feedback rounds included): %.2f %s/s" % (
                overall, unit)
            lines.append(line + ("; the steps left at that rate: %s" % hours(left / overall) if left else ""))
        if not rate and not overall:
            lines.append("- no rate yet (no training episode after the seed phase)")
        if not left:
            lines.append("- finished")
        if self.rounds:
            spent = sum(float(r["seconds"]) for r in self.rounds)
            last = self.rounds[-1]
            # train.csv's last row can precede the last round (a round follows the step it is due at)
            share = " (%.0f %% of the run's wall time)" % (100.0 * spent / wall) if wall >= spent > 0 else ""
            lines.append("- %d feedback round%s, %s labels in all, %s of reward learning%s" % (
                len(self.rounds), "" if len(self.rounds) == 1 else "s", last["labelled_feedback"], hours(spent), share))
            for r in self.rounds[-5:]:
                lines.append("  - round %s at %s %s: %s labels (total %s), %s reward-model steps, %.0f s, train "
                             "accuracy %.3f" % (r["round"], unit[:-1], r["step"], r["labelled"], r["labelled_feedback"],
                                                r["reward_steps"], float(r["seconds"]), float(r["train_accuracy"])))
        return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", help="run folders (config.yaml, train.csv, eval.csv, feedback.csv)")
    parser.add_argument("--episodes", type=int, default=6, help="clean episodes in the median rate (default 6)")
    parser.add_argument("--every", type=int, default=0,
                        help="list only the evaluations at multiples of this step, and the last (default: all)")
    parser.add_argument("--out", help="markdown file to write (default: standard output)")
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.every < 0:
        parser.error("--episodes must be >= 1 and --every >= 0")
    try:
        text = "\n".join(Run(f).markdown(args.episodes, args.every) for f in args.folders)
    except (ValueError, KeyError, OSError, yaml.YAMLError) as e:
        print("progress_report: %s" % e, file=sys.stderr)
        return 2
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
