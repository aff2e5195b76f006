#!/usr/bin/python3
"""Reward-model accuracy over a run's feedback rounds, per method (mean +- sample std over seeds).

Reads each run's feedback.csv: after every round, `model_accuracy_after` is the reward model's preference accuracy
against the true reward on 1000 fresh 50-step pairs of the learner's episode store (the agent's latest episodes,
`feedback.pool` of them; docs/loop.md). It says how good a reward the agent was given at that point of the run.
The pairs come from each run's own, moving episodes, so methods are compared on their own policies' data, not on
one shared set (surf_score_reward --episodes does that for final models).

A RUN is a run folder (feedback.csv and config.yaml, as scripts/run writes) or a `<method>-s<seed>[-tag]-feedback.csv`
file (the flat layout of older campaigns under docs/results/). Prints a markdown table at chosen label counts (the
first round at or past each), the rounds' query quality where feedback.csv has it (the model's accuracy on the
queries before the update, their true reward gap, their segments' age), and with --out writes a plot of accuracy
against labels.
"""
import argparse
import csv
import json
import os
import re
import sys

import numpy as np

# Query quality and label coverage per round (feedback.csv of runs since 2026-12-24; NaN for pixel runs):
# see docs/loop.md. A column a run lacks shows as "—".
QUERY_COLUMNS = ("query_model_accuracy", "query_reward_gap", "query_episode_age", "label_distance")
FLAT = re.compile(r"^(?P<method>[a-z0-9_]+)-s(?P<seed>\d+)(?P<tag>-[a-z0-9_]+)?-feedback\.csv$")


def read_rows(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    missing = {"labelled_feedback", "model_accuracy_after", "step"} - set(rows[0].keys() if rows else [])
    if rows and missing:  # feedback.csv of runs older than these columns: skipped, and said so
        print("reward_accuracy: %s lacks the column(s) %s: skipped" % (path, ", ".join(sorted(missing))),
              file=sys.stderr)
        return []
    return [dict({"step": int(r["step"]), "labels": int(r["labelled_feedback"]),
                  "accuracy": float(r["model_accuracy_after"])},
                 **{q: float(r[q]) for q in QUERY_COLUMNS if q in r}) for r in rows]


def method_of_folder(folder):
    """The run's method from its config.yaml (a one-line read: no yaml module needed), else the folder name."""
    path = os.path.join(folder, "config.yaml")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if line.startswith("method:"):
                    return line.split(":", 1)[1].strip().strip("'\"")
    match = re.match(r"^([a-z0-9_]+)-s\d+$", os.path.basename(os.path.normpath(folder)))
    return match.group(1) if match else os.path.basename(os.path.normpath(folder))


def load_run(path):
    """(method, name, rows) of one RUN, or None when it has no feedback rounds (sac)."""
    if os.path.isdir(path):
        csv_path = os.path.join(path, "feedback.csv")
        if not os.path.exists(csv_path):
            return None
        method, name = method_of_folder(path), os.path.basename(os.path.normpath(path))
    else:
        match = FLAT.match(os.path.basename(path))
        if not match:
            raise SystemExit("reward_accuracy: %s is neither a run folder nor a <method>-s<seed>-feedback.csv" % path)
        csv_path, method = path, match.group("method")
        name = "%s-s%s%s" % (method, match.group("seed"), match.group("tag") or "")
    rows = read_rows(csv_path)
    return (method, name, rows) if rows else None


def group_runs(paths):
    groups = {}
    for path in paths:
        run = load_run(path)
        if run:
            groups.setdefault(run[0], []).append((run[1], run[2]))
    return groups


def accuracy_at(rows, labels):
    """model_accuracy_after of the first round with at least `labels` labels; None if the run has not got there."""
    for row in rows:
        if row["labels"] >= labels:
            return row["accuracy"]
    return None


def default_label_points(groups):
    """A quarter, half, three quarters of and the whole of the largest label count any run reached."""
    top = max(row["labels"] for runs in groups.values() for _, rows in runs for row in rows)
    return sorted({max(1, int(round(top * q))) for q in (0.25, 0.5, 0.75, 1.0)})


def table(groups, label_points):
    """Markdown lines and JSON records {name: reward_acc_round/<method>/<labels>, value, unit}."""
    lines = ["| method | " + " | ".join("%d labels" % n for n in label_points) + " | runs |",
             "|---|" + "---|" * (len(label_points) + 1)]
    records = []
    for method in sorted(groups):
        cells = []
        for n in label_points:
            values = [v for v in (accuracy_at(rows, n) for _, rows in groups[method]) if v is not None]
            if not values:
                cells.append("—")
                continue
            mean = float(np.mean(values))
            std = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
            cells.append("%.3f ± %.3f (%d)" % (mean, std, len(values)))
            records.append({"name": "reward_acc_round/%s/%d" % (method, n), "value": mean, "unit": "fraction"})
            records.append({"name": "reward_acc_round_std/%s/%d" % (method, n), "value": std, "unit": "fraction"})
        lines.append("| %s | %s | %d |" % (method, " | ".join(cells), len(groups[method])))
    return lines, records


def query_table(groups):
    """Markdown lines: per method, each query-quality column averaged over a run's rounds, then mean ± sample
    std over its runs; [] when no run has the columns."""
    lines = []
    for method in sorted(groups):
        cells = []
        for column in QUERY_COLUMNS:
            per_run = [np.nanmean([row[column] for row in rows]) for _, rows in groups[method]
                       if rows and column in rows[0] and not all(np.isnan(row[column]) for row in rows)]
            if per_run:
                std = float(np.std(per_run, ddof=1)) if len(per_run) > 1 else 0.0
                cells.append("%.3f ± %.3f (%d)" % (float(np.mean(per_run)), std, len(per_run)))
            else:
                cells.append("—")
        if any(c != "—" for c in cells):
            lines.append("| %s | %s |" % (method, " | ".join(cells)))
    if not lines:
        return []
    return ["| method | model accuracy on the queries, before the update | true reward gap per step | "
            "segment age (episodes) | policy's states to the nearest label (std units) |", "|---|---|---|---|---|"] + lines


def query_runs_table(groups, finals=None):
    """Markdown lines: per run (method, then its runs in order), the two query columns that speak to a label's
    worth, each averaged over the run's rounds, and with finals = {run name: value} the run's final return
    beside them; [] when no run has the columns. On walker the runs that found the walk asked queries with the
    larger true-reward gaps (docs/results/e2e-walker-beyond/), which a method's mean hides."""
    lines = []
    for method in sorted(groups):
        for name, rows in groups[method]:
            cells = []
            for column in ("query_reward_gap", "query_model_accuracy"):
                values = [row[column] for row in rows if column in row and not np.isnan(row[column])]
                cells.append("%.3f" % float(np.mean(values)) if values else "—")
            if all(c == "—" for c in cells):
                continue
            if finals is not None:
                cells.append("%.0f" % finals[name] if name in finals else "—")
            lines.append("| %s | %s |" % (name, " | ".join(cells)))
    if not lines:
        return []
    head = "| run | true reward gap per step | model accuracy on the queries, before the update |"
    return [head + (" return at the end |" if finals is not None else ""),
            "|---|---|---|" + ("---|" if finals is not None else "")] + lines


def plot(groups, out, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for method in sorted(groups):
        runs = groups[method]
        rounds = min(len(rows) for _, rows in runs)  # runs of one method share their schedule; cut to the shortest
        labels = np.array([np.mean([rows[i]["labels"] for _, rows in runs]) for i in range(rounds)])
        acc = np.array([[rows[i]["accuracy"] for i in range(rounds)] for _, rows in runs])
        mean = acc.mean(axis=0)
        line, = ax.plot(labels, mean, marker=".", label="%s (%d run%s)" % (method, len(runs), "s" * (len(runs) > 1)))
        if len(runs) > 1:
            std = acc.std(axis=0, ddof=1)
            ax.fill_between(labels, mean - std, mean + std, alpha=0.2, color=line.get_color())
    ax.axhline(0.5, color="grey", linewidth=0.8, linestyle=":", label="chance")
    ax.set_xlabel("labelled queries")
    ax.set_ylabel("reward-model accuracy vs. the true reward\n(own latest episodes, after each round)")
    ax.set_ylim(0.4, 1.0)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def gap_points(groups, finals):
    """{method: [(run, mean true reward gap of its queries over its rounds, final return)]} for the runs with both."""
    points = {}
    for method in sorted(groups):
        for name, rows in groups[method]:
            gaps = [row["query_reward_gap"] for row in rows
                    if "query_reward_gap" in row and not np.isnan(row["query_reward_gap"])]
            if gaps and name in finals:
                points.setdefault(method, []).append((name, float(np.mean(gaps)), finals[name]))
    return points


def gap_plot(groups, finals, out, title):
    """Each run's final return against its queries' mean true reward gap per step, one marker per method and the
    seed beside it: where the walk-or-plateau split of a campaign lines up with what its labels could tell.
    Returns the number of runs drawn (0: nothing written)."""
    points = gap_points(groups, finals)
    if not points:
        return 0
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    markers = "osD^vP*Xh<>"
    for i, method in enumerate(sorted(points)):
        runs = points[method]
        ax.scatter([g for _, g, _ in runs], [r for _, _, r in runs], marker=markers[i % len(markers)], s=40,
                   label="%s (%d run%s)" % (method, len(runs), "s" * (len(runs) > 1)))
        for name, gap, ret in runs:
            ax.annotate(name.rsplit("-", 1)[-1], (gap, ret), textcoords="offset points", xytext=(4, 3), fontsize=7)
    ax.set_xlabel("true reward gap per step of the run's queries (mean over its rounds)")
    ax.set_ylabel("return at the end of the run")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return sum(len(v) for v in points.values())


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", metavar="RUN", help="run folders or <method>-s<seed>-feedback.csv files")
    parser.add_argument("--labels", help="comma-separated label counts for the table (default: 1/4, 1/2, 3/4 and "
                        "all of the most labels any run reached)")
    parser.add_argument("--out", help="PNG to write: accuracy against labelled queries, mean ± std band per method")
    parser.add_argument("--title", default="reward-model accuracy over the feedback rounds")
    parser.add_argument("--json", help="write the table's figures as a JSON list of {name, value, unit}")
    args = parser.parse_args()
    groups = group_runs(args.runs)
    if not groups:
        raise SystemExit("reward_accuracy: none of the runs has feedback rounds with model accuracies "
                         "(feedback.csv rows with model_accuracy_after)")
    try:
        points = [int(x) for x in args.labels.split(",")] if args.labels else default_label_points(groups)
    except ValueError:
        raise SystemExit("reward_accuracy: --labels wants comma-separated integers, got %r" % args.labels)
    lines, records = table(groups, points)
    print("\n".join(lines))
    queries = query_table(groups)
    if queries:
        print("\nthe rounds' queries (mean over a run's rounds; mean ± sample std over runs):")
        print("\n".join(queries))
        print("\nper run (mean over its rounds):")
        print("\n".join(query_runs_table(groups)))
    if args.out:
        plot(groups, args.out, args.title)
        print("reward_accuracy: wrote %s" % args.out)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(records, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
