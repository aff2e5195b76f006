"""Where a run's policy went in state space and where its labels were (issue 18 item 5: the policy's state
coverage). surf_state_coverage counts the states of a run's checkpoint (replay.ckpt: every state visited, row i =
step i; labelled_pairs.ckpt, of checkpoint/ or a graph run's reward_node/: the judged steps of every labelled
pair, in the window of the round that asked it)
in a histogram of two observation coordinates. For walker-walk these are the torso height (obs `height`, exact)
and the rootx joint's speed (`velocity:1`, a close proxy of the torso subtree velocity the reward reads):
"standing" is height >= 1.2 (the stand term's bound, full marks above it), "walking" is standing and moving at
>= 1 m/s (walk speed). Checkpoints are not committed, so the counts are kept in the run folder:
state_coverage.csv (the histogram over three phases: before the first round, the labelling rounds, after the
last) and state_coverage_by_step.csv (standing / walking counts per 10k steps)."""
import csv
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_state_coverage")
HISTOGRAM_FILE = "state_coverage.csv"
BY_STEP_FILE = "state_coverage_by_step.csv"
BY_STEP_COLUMNS = ["source", "window_start", "window_end", "states", "standing", "walking"]

# Per task: the two coordinates, the histogram's ranges and bins, and the region bounds (on bin edges).
TASKS = {
    "walker-walk": {"x": "height", "y": "velocity:1", "x_range": (0.0, 1.6), "y_range": (-2.0, 4.0),
                    "x_bins": 32, "y_bins": 48, "x_min": 1.2, "y_min": 1.0,
                    "x_label": "torso height (m)", "y_label": "rootx speed (m/s)"},
}


def task_of(folder):
    with open(os.path.join(folder, "config.yaml")) as f:
        for line in f:
            if line.startswith("task: "):
                return line.split(":", 1)[1].strip()
    return None


def schedule_phases(folder):
    """For a run without labels (sac): the phases its config's feedback schedule would have had (first round
    after seed_steps + unsup_steps, then one every feedback.interval until the budget), so that it compares
    with the preference runs of its campaign."""
    import yaml
    with open(os.path.join(folder, "config.yaml")) as f:
        c = yaml.safe_load(f)
    first = c["schedule"]["seed_steps"] + c["schedule"]["unsup_steps"]
    rounds = -(-c["feedback"]["budget"] // c["feedback"]["per_round"])
    last = first + (rounds - 1) * c["feedback"]["interval"]
    return [0, first, last + 1, max(c["steps"], last + 2)]


def _tool(folder, spec, out, x_range, y_range, x_bins, y_bins, windows=None, exe=EXE):
    cmd = [exe, "--run", folder, "--x", spec["x"], "--y", spec["y"], "--x-range", "%g:%g" % x_range,
           "--y-range", "%g:%g" % y_range, "--x-bins", str(x_bins), "--y-bins", str(y_bins), "--out", out]
    if windows:
        cmd += ["--windows", ",".join(str(w) for w in windows)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print("state_coverage: %s failed: %s" % (" ".join(cmd), p.stderr.strip()), file=sys.stderr)
        return False
    return True


def measure_once(folder, exe=EXE):
    """Writes the run's two coverage files from its checkpoint unless they exist. True when they exist after."""
    hist, by_step = os.path.join(folder, HISTOGRAM_FILE), os.path.join(folder, BY_STEP_FILE)
    if os.path.exists(hist) and os.path.exists(by_step):
        return True
    task = task_of(folder) if os.path.exists(os.path.join(folder, "config.yaml")) else None
    spec = TASKS.get(task)
    checkpoint = os.path.join(folder, "checkpoint", "replay.ckpt")
    if spec is None or not os.path.exists(checkpoint) or not os.path.exists(exe):
        return False
    if not _tool(folder, spec, hist + ".part", spec["x_range"], spec["y_range"], spec["x_bins"], spec["y_bins"],
                 None if any(os.path.exists(os.path.join(folder, d, "labelled_pairs.ckpt"))
                             for d in ("checkpoint", "reward_node")) else schedule_phases(folder), exe=exe):
        return False
    # Two bins per axis split exactly at the region bounds (values beyond a range count in its end bins).
    steps = int(float(read_histogram(hist + ".part")["windows"][-1][1]))
    windows = list(range(0, steps, 10000)) + [steps]
    with tempfile.TemporaryDirectory() as tmp:
        split = os.path.join(tmp, "split.csv")
        x0, y0 = spec["x_range"][0], spec["y_range"][0]
        if not _tool(folder, spec, split, (x0, 2 * spec["x_min"] - x0), (y0, 2 * spec["y_min"] - y0), 2, 2,
                     windows, exe=exe):
            return False
        counts = {}
        with open(split) as f:
            for row in csv.DictReader(f):
                key = (row["source"], int(row["window_start"]), int(row["window_end"]))
                c = counts.setdefault(key, [0, 0, 0])
                if row["x_lo"] == "all":
                    c[0] = int(row["count"])
                elif float(row["x_lo"]) >= spec["x_min"] - 1e-9:
                    c[1] += int(row["count"])
                    if float(row["y_lo"]) >= spec["y_min"] - 1e-9:
                        c[2] += int(row["count"])
    with open(by_step + ".part", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(BY_STEP_COLUMNS)
        for (source, start, end), (states, standing, walking) in sorted(counts.items()):
            w.writerow([source, start, end, states, standing, walking])
    os.replace(hist + ".part", hist)
    os.replace(by_step + ".part", by_step)
    return True


def read_histogram(path):
    """{"windows": [(start, end)], "cells": {(source, start): [(x_lo, x_hi, y_lo, y_hi, count)]},
    "totals": {(source, start): count}}."""
    cells, totals, windows = {}, {}, []
    with open(path) as f:
        for row in csv.DictReader(f):
            key = (row["source"], int(row["window_start"]))
            if row["x_lo"] == "all":
                totals[key] = int(row["count"])
                if (int(row["window_start"]), int(row["window_end"])) not in windows:
                    windows.append((int(row["window_start"]), int(row["window_end"])))
            else:
                cells.setdefault(key, []).append(tuple(float(row[k]) for k in ("x_lo", "x_hi", "y_lo", "y_hi")) +
                                                 (int(row["count"]),))
    return {"windows": windows, "cells": cells, "totals": totals}


def read_by_step(path):
    with open(path) as f:
        return [dict(row, **{k: int(row[k]) for k in BY_STEP_COLUMNS[1:]}) for row in csv.DictReader(f)]


def phase_fractions(folder, spec):
    """[(phase start, end, replay standing, replay walking, labelled standing or None, labelled walking or
    None)] over the histogram's phases."""
    h = read_histogram(os.path.join(folder, HISTOGRAM_FILE))
    out = []
    for start, end in h["windows"]:
        row = [start, end]
        for source in ("replay", "labelled"):
            total = h["totals"].get((source, start), 0)
            if not total:
                row += [None, None]
                continue
            cells = h["cells"].get((source, start), [])
            standing = sum(c[4] for c in cells if c[0] >= spec["x_min"] - 1e-9)
            walking = sum(c[4] for c in cells if c[0] >= spec["x_min"] - 1e-9 and c[2] >= spec["y_min"] - 1e-9)
            row += [standing / total, walking / total]
        out.append(tuple(row))
    return out


def table(runs, finals):
    """Markdown lines: per run, its final return and the standing / walking fractions of its visited and its
    labelled states in each phase."""
    lines = ["| run | return | before the rounds: visited standing / walking | rounds: visited | rounds: labelled "
             "| after the rounds: visited |", "|---|---|---|---|---|---|"]
    for name, folder in runs:
        spec = TASKS[task_of(folder)]
        phases = phase_fractions(folder, spec)
        cell = lambda a, b: "—" if a is None else "%.3f / %.3f" % (a, b)
        if len(phases) == 3:
            before, rounds, after = phases
            cells = [cell(before[2], before[3]), cell(rounds[2], rounds[3]), cell(rounds[4], rounds[5]),
                     cell(after[2], after[3])]
        else:  # no labels (sac): one window
            cells = [cell(phases[0][2], phases[0][3]) + " (whole run)", "—", "—", "—"]
        final = finals.get(name)
        lines.append("| %s | %s | %s |" % (name, "%.0f" % final if final is not None else "—", " | ".join(cells)))
    return lines


def plot(runs, finals, out, title):
    """Two figures: <out> (per run, the visited states' log density in each phase, labelled states as dots in
    the rounds' panel) and <out minus .png>_by_step.png (the standing fraction per 10k steps)."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError:
        print("state_coverage: matplotlib missing, no plot", file=sys.stderr)
        return False
    if not runs:
        return False
    spec = TASKS[task_of(runs[0][1])]
    fig, axes = plt.subplots(len(runs), 3, figsize=(11, 2.6 * len(runs)), squeeze=False, sharex=True, sharey=True)
    extent = [spec["x_range"][0], spec["x_range"][1], spec["y_range"][0], spec["y_range"][1]]
    for r, (name, folder) in enumerate(runs):
        h = read_histogram(os.path.join(folder, HISTOGRAM_FILE))
        windows = h["windows"] if len(h["windows"]) == 3 else [None, h["windows"][0], None]
        for c, window in enumerate(windows):
            ax = axes[r][c]
            if window is None:
                ax.set_axis_off()
                continue
            grid = np.zeros((spec["y_bins"], spec["x_bins"]))
            dx = (extent[1] - extent[0]) / spec["x_bins"]
            dy = (extent[3] - extent[2]) / spec["y_bins"]
            for x_lo, _, y_lo, _, count in h["cells"].get(("replay", window[0]), []):
                grid[int(round((y_lo - extent[2]) / dy)), int(round((x_lo - extent[0]) / dx))] = count
            total = max(h["totals"].get(("replay", window[0]), 1), 1)
            ax.imshow(np.log10(np.maximum(grid / total, 1e-6)), origin="lower", extent=extent, aspect="auto",
                      cmap="viridis", vmin=-6, vmax=-1)
            labelled = h["cells"].get(("labelled", window[0]), [])
            if labelled:  # the labelled steps' density as contours (10 %, 1 %, 0.1 % of the peak cell)
                lab = np.zeros_like(grid)
                for x_lo, _, y_lo, _, count in labelled:
                    lab[int(round((y_lo - extent[2]) / dy)), int(round((x_lo - extent[0]) / dx))] = count
                xs = extent[0] + dx * (np.arange(spec["x_bins"]) + 0.5)
                ys = extent[2] + dy * (np.arange(spec["y_bins"]) + 0.5)
                ax.contour(xs, ys, lab / lab.max(), levels=[0.001, 0.01, 0.1], colors=["#ff9999", "#ff3333",
                                                                                      "#cc0000"], linewidths=0.9)
            ax.axvline(spec["x_min"], color="white", lw=0.8, ls="--")
            ax.axhline(spec["y_min"], color="white", lw=0.8, ls=":")
            final = finals.get(name)
            ax.set_title("%s (%s)  steps %dk-%dk" % (name, "%.0f" % final if final is not None else "?",
                                                     window[0] // 1000, window[1] // 1000), fontsize=8)
            if r == len(runs) - 1:
                ax.set_xlabel(spec["x_label"])
            if c == 0:
                ax.set_ylabel(spec["y_label"])
    fig.suptitle(title + "\nvisited states (log10 share, viridis) and labelled steps (red contours at 0.1, 1 and 10 % of their peak); dashed: stand "
                 "height, dotted: walk speed", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = plt.get_cmap("tab10")
    for i, (name, folder) in enumerate(runs):
        rows = read_by_step(os.path.join(folder, BY_STEP_FILE))
        final = finals.get(name, 0.0)
        color = colors(i % 10)
        visited = [r for r in rows if r["source"] == "replay" and r["states"]]
        ax.plot([r["window_end"] / 1000 for r in visited], [r["standing"] / r["states"] for r in visited],
                color=color, lw=1.2, label="%s (%.0f)" % (name, final))
        labelled = [r for r in rows if r["source"] == "labelled" and r["states"]]
        ax.scatter([r["window_start"] / 1000 for r in labelled], [r["standing"] / r["states"] for r in labelled],
                   color=color, marker="x", s=25)
    ax.set_xlabel("environment steps (k)")
    ax.set_ylabel("share of states standing (height >= %.1f)" % spec["x_min"])
    ax.set_yscale("symlog", linthresh=0.01)
    ax.set_title(title + ": standing share per 10k steps (lines) and of each round's labelled steps (x)",
                 fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out[:-4] + "_by_step.png", dpi=90)
    plt.close(fig)
    return True


def report(runs, finals, png, task):
    """Prints the table of the e2e report and draws `png` and its _by_step twin; nothing without runs."""
    if not runs:
        return
    print("\nstate coverage of the finished runs (surf_state_coverage on each run's replay and labelled pairs; "
          "share of states standing, torso height >= 1.2 / walking, also rootx speed >= 1 m/s; the rounds' "
          "window runs from the first round's step to the last's):")
    print("\n".join(table(runs, finals)))
    if plot(runs, finals, png, "%s: state coverage per run" % task):
        print("plots: %s, %s" % (png, png[:-4] + "_by_step.png"))
