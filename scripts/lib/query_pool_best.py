"""The best behaviour a run's teacher could have been shown: at each feedback round, the highest true return among
the training episodes that ended in the `window` steps before it (10k steps = the last 10 episodes: QPA's and
PPE's whole query pool, the newest tenth of SURF's and PEBBLE's 100). After the last round no label comes, so a
final return near this figure at the last round says the policy ended at the best behaviour its labels covered
(issue 18 item 5: where the gap is). Reads feedback.csv and train.csv only, so it covers runs whose checkpoints
are gone; imported runs without train.csv are left out."""
import csv
import os

import numpy as np

WINDOW = 10000


def per_round(folder, window=WINDOW):
    """[(round step, best true return of the training episodes ending in (step - window, step])], or None."""
    feedback, train = os.path.join(folder, "feedback.csv"), os.path.join(folder, "train.csv")
    if not (os.path.exists(feedback) and os.path.exists(train)):
        return None
    with open(train) as f:
        episodes = [(int(r["step"]), float(r["true_return"])) for r in csv.DictReader(f)]
    with open(feedback) as f:
        steps = [int(r["step"]) for r in csv.DictReader(f)]
    out = []
    for step in steps:
        returns = [ret for end, ret in episodes if step - window < end <= step]
        out.append((step, max(returns) if returns else float("nan")))
    return out or None


def points(runs, finals, window=WINDOW):
    """[(run name, best at the last round, final return)] of the runs with both files and a final return."""
    out = []
    for name, folder in runs:
        rounds = per_round(folder, window)
        if rounds and name in finals and np.isfinite(rounds[-1][1]):
            out.append((name, rounds[-1][1], finals[name]))
    return out


def table(runs, finals, window=WINDOW):
    """Markdown lines, runs sorted by final return, and the Pearson correlation over them."""
    pts = points(runs, finals, window)
    if not pts:
        return []
    lines = ["| run | best episode before the last round | final return | final − best |", "|---|---|---|---|"]
    for name, best, final in sorted(pts, key=lambda p: p[2]):
        lines.append("| %s | %.0f | %.0f | %+.0f |" % (name, best, final, final - best))
    if len(pts) >= 3:
        r = np.corrcoef([p[1] for p in pts], [p[2] for p in pts])[0, 1]
        lines.append("")
        lines.append("Pearson over %d runs: %.3f; final − best: median %+.0f, range %+.0f … %+.0f" %
                     (len(pts), r, np.median([p[2] - p[1] for p in pts]), min(p[2] - p[1] for p in pts),
                      max(p[2] - p[1] for p in pts)))
    return lines


def plot(runs, finals, out, title, window=WINDOW):
    """Final return against the best episode before the last round, one marker per method, y = x drawn.
    Returns the number of runs drawn (0: nothing written)."""
    pts = points(runs, finals, window)
    if not pts:
        return 0
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.8), dpi=110)
    methods = sorted({name.rsplit(" s", 1)[0] for name, _, _ in pts})
    markers = "osD^vP*Xh<>"
    for i, method in enumerate(methods):
        mine = [p for p in pts if p[0].rsplit(" s", 1)[0] == method]
        ax.scatter([p[1] for p in mine], [p[2] for p in mine], marker=markers[i % len(markers)], s=40,
                   label="%s (%d)" % (method, len(mine)))
        for name, best, final in mine:
            ax.annotate(name.rsplit(" ", 1)[-1], (best, final), textcoords="offset points", xytext=(4, 3),
                        fontsize=7)
    ax.plot([0, 1000], [0, 1000], color="grey", lw=0.8, ls="--", label="final = best shown")
    ax.set_xlim(0, 1000)
    ax.set_ylim(0, 1000)
    ax.set_xlabel("best true return among the training episodes of the %dk steps before the last round" %
                  (window // 1000))
    ax.set_ylabel("return at the end of the run")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return len(pts)


def report(runs, finals, png, task, window=WINDOW):
    """Prints the table of the e2e report and draws `png`; nothing when no run has the files."""
    lines = table(runs, finals, window)
    if not lines:
        return
    print("\nthe best behaviour the last round could show (highest true return among the training episodes of "
          "the %dk steps before it: QPA / PPE's whole query pool) beside the final return, finished runs with a "
          "train.csv:" % (window // 1000))
    print("\n".join(lines))
    if plot(runs, finals, png, "%s: final return against the best episode before the last round" % task, window):
        print("plot: %s" % png)
