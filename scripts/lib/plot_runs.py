#!/usr/bin/python3
"""Learning curves of experiment runs (their eval.csv files).

One run folder: its curve (mean +- std over the evaluation episodes). Several folders: grouped by method (read
from each folder's config.yaml), mean +- sample std (n - 1) across the runs of a method at each evaluation step,
plus a markdown table of the returns at chosen steps (the figures scripts/bench e2e reports). --reference puts
published figures beside the curves: a diamond with its std bar per method at --reference-step, in the colour of
that method's curve (grey for a method not plotted), e.g.
    --reference pebble=453.4:159.4,ppe=908.1:55.3 --reference-step 500000 --reference-label "PPE Table 1"
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402


def read_eval(folder):
    path = os.path.join(folder, "eval.csv")
    if not os.path.exists(path):
        raise SystemExit("plot_runs: %s has no eval.csv" % folder)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    steps = np.array([int(r["step"]) for r in rows])
    mean = np.array([float(r["mean_return"]) for r in rows])
    std = np.array([float(r["std_return"]) for r in rows])
    success = np.array([float(r.get("success_rate", 0) or 0) for r in rows])
    return steps, mean, std, success


def read_round_steps(folder):
    """Steps of the run's feedback rounds (feedback.csv), empty for sac or a run without rounds."""
    path = os.path.join(folder, "feedback.csv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [int(r["step"]) for r in csv.DictReader(f)]


def has_success(task):
    """Tasks with a success flag (Meta-world, "mw-..."): their plots show the success rate too."""
    return str(task).startswith("mw-")


def read_config(folder):
    path = os.path.join(folder, "config.yaml")
    with open(path) as f:
        return yaml.safe_load(f)


def parse_reference(text):
    """"method=mean:std,..." -> [(method, mean, std)]; a clear error for anything else."""
    out = []
    for item in [x for x in text.split(",") if x]:
        try:
            method, figures = item.split("=")
            mean, std = (float(v) for v in figures.split(":"))
        except ValueError:
            raise SystemExit("plot_runs: --reference wants method=mean:std[,...], got %r" % item)
        out.append((method, mean, std))
    return out


def draw_reference(ax, reference, step, label, colours):
    """The published figures at `step`: one diamond ± std per method, side by side around the step so the bars do
    not hide each other, coloured like the method's curve."""
    left, right = ax.get_xlim()
    width = 0.015 * (right - left)
    ax.set_xlim(left, max(right, step + (len(reference) / 2 + 1) * width))
    for i, (method, mean, std) in enumerate(reference):
        x = step + (i - (len(reference) - 1) / 2) * width
        ax.errorbar([x], [mean], yerr=[std], fmt="D", markersize=5, capsize=3, color=colours.get(method, "grey"),
                    markeredgecolor="black", markeredgewidth=0.6,
                    label="%s:\n%s" % (label, ", ".join(m for m, _, _ in reference)) if i == 0 else None)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", help="run folders (each with eval.csv and config.yaml)")
    parser.add_argument("--out", help="PNG to write (default: <folder>/learning_curve.png for one run)")
    parser.add_argument("--table-steps", default="", help="comma-separated steps for the markdown table")
    parser.add_argument("--title", default="")
    parser.add_argument("--reference", default="", help="published figures method=mean:std[,...] (see above)")
    parser.add_argument("--reference-step", type=int, help="step of the published figures (default: the last "
                        "plotted step)")
    parser.add_argument("--reference-label", default="published", help="legend text for the published figures")
    args = parser.parse_args()
    reference = parse_reference(args.reference)

    groups = {}
    for folder in args.folders:
        config = read_config(folder)
        groups.setdefault(config.get("method", "?"), []).append((folder, config, read_eval(folder)))
    first_config = groups[next(iter(groups))][0][1]
    out = args.out or (os.path.join(args.folders[0], "learning_curve.png") if len(args.folders) == 1 else None)
    if not out:
        raise SystemExit("plot_runs: --out is required for several runs")

    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    success_ax = ax.twinx() if has_success(first_config.get("task")) else None
    table, colours, last_step = [], {}, 0
    for method, runs in sorted(groups.items()):
        if len(runs) == 1:
            _, _, (steps, mean, std, success) = runs[0]
            label = "%s (seed %s)" % (method, runs[0][1].get("seed"))
            success_std = np.zeros_like(success)
        else:
            common = sorted(set.intersection(*[set(r[2][0].tolist()) for r in runs]))
            per_run = np.array([[dict(zip(r[2][0], r[2][1]))[s] for s in common] for r in runs])
            per_run_success = np.array([[dict(zip(r[2][0], r[2][3]))[s] for s in common] for r in runs])
            steps, mean, std = np.array(common), per_run.mean(axis=0), per_run.std(axis=0, ddof=1)
            success = per_run_success.mean(axis=0)
            success_std = per_run_success.std(axis=0, ddof=1)
            label = "%s (%d seeds)" % (method, len(runs))
        line, = ax.plot(steps, mean, label=label)
        colours[method] = line.get_color()
        last_step = max(last_step, int(steps[-1])) if len(steps) else last_step
        ax.fill_between(steps, mean - std, mean + std, alpha=0.2)
        if success_ax is not None:
            success_ax.plot(steps, success, linestyle="--", color=line.get_color(), label=label + ", success %")
        for s in [int(x) for x in args.table_steps.split(",") if x]:
            if s in steps.tolist():
                i = steps.tolist().index(s)
                table.append((method, s, mean[i], std[i], (success[i], success_std[i]), len(runs)))
    if len(args.folders) == 1:  # the feedback rounds of one run, as thin vertical lines
        for i, s in enumerate(read_round_steps(args.folders[0])):
            ax.axvline(s, color="grey", linewidth=0.6, linestyle=":", label="feedback round" if i == 0 else None)
    reference_step = args.reference_step or last_step
    if reference:
        draw_reference(ax, reference, reference_step, args.reference_label, colours)
    if success_ax is not None:
        success_ax.set_ylabel("success rate [%] (dashed)")
        success_ax.set_ylim(-5, 105)
    if first_config.get("observation") == "pixels":  # steps count agent steps of action_repeat frames
        repeat = (first_config.get("pixels") or {}).get("action_repeat", 1)
        ax.set_xlabel("agent steps (%s frames each)" % repeat)
    else:
        ax.set_xlabel("environment steps")
    ax.set_ylabel("true episode return")
    budget = first_config.get("feedback", {}).get("budget")
    setting = "from pixels" if first_config.get("observation") == "pixels" else "preset %s" % first_config.get("preset")
    ax.set_title(args.title or "%s, %s, budget %s" % (first_config.get("task"), setting, budget))
    ax.grid(alpha=0.3)
    entries = len(ax.get_legend_handles_labels()[0])
    if entries > 5:  # a campaign's many methods: the legend beside the axes, where it hides no curve
        fig.set_size_inches(9, 4.8)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01 if success_ax is None else 1.1, 1.0), fontsize=8)
    else:
        ax.legend()
    fig.tight_layout()
    fig.savefig(out)
    print("plot_runs: wrote %s%s" % (out, "; published figures at step %d: %s" % (
        reference_step, ", ".join("%s %g ± %g%s" % (m, a, b, "" if m in colours else " (no curve)")
                                  for m, a, b in reference)) if reference else ""))
    # Several runs of a method: mean ± sample std over the runs (before 2026-12-24 the return's was the population
    # std, n-divided); one run: the std of the return over its evaluation episodes. Meta-world: the success rate next to the return.
    if table:
        with_success = success_ax is not None
        print("| method | step | return (mean ± std) |%s runs |" % (" success % |" if with_success else ""))
        print("|---|---|---|%s---|" % ("---|" if with_success else ""))
        for method, s, m, sd, rate, n in table:
            print("| %s | %d | %.1f ± %.1f |%s %d |" % (method, s, m, sd, " %.0f ± %.0f |" % rate if with_success else "",
                                                      n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
