"""Does a run's final reward model rate a better run's behaviour above its own? (issue 18 item 5, the e2e report's
--versus-run). surf_score_reward --versus cuts 5000 pairs of 50 steps, the first segment from the run's own last
training episodes (checkpoint/episodes.ckpt, where its policy plateaued) and the second from the other run's, and
counts how often the model and the true reward prefer the other run's segment.

A model that prefers its own run's segments while the true reward prefers the other's has its optimum at the
plateau: more agent training on that reward would not leave it, so the gap lies in the reward model (what its
labels covered), not in the agent. The scores are kept in each run's reward_versus.csv, so they outlive the
checkpoints (campaigns committed under docs/results/ have none)."""
import csv
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, "devel", "lib", "surf_core", "surf_score_reward")
VERSUS_FILE = "reward_versus.csv"
COLUMNS = ["versus", "accuracy", "pearson", "model_prefers_versus", "true_prefers_versus"]


def score(folder, versus_folder, exe=EXE):
    """(accuracy, pearson, model prefers versus, true reward prefers versus), or None when a checkpoint or the
    tool is missing or the tool fails."""
    episodes = os.path.join(folder, "checkpoint", "episodes.ckpt")
    versus = os.path.join(versus_folder, "checkpoint", "episodes.ckpt")
    if not all(os.path.exists(p) for p in (exe, episodes, versus, os.path.join(folder, "checkpoint", "reward.ckpt"))):
        return None
    cmd = [exe, "--model", folder, "--episodes", episodes, "--versus", versus]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        print("reward_versus: %s failed: %s" % (" ".join(cmd), out.stderr.strip()), file=sys.stderr)
        return None
    model = truth = None
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 6 and parts[0] == "0":
            model = (float(parts[2]), float(parts[3]), float(parts[4]))
        elif line.startswith("the true reward prefers the versus segment in "):
            truth = float(parts[-4])
    if model is None or truth is None:
        print("reward_versus: unexpected output of %s:\n%s" % (" ".join(cmd), out.stdout), file=sys.stderr)
        return None
    return model + (truth,)


def cached(folder):
    path = os.path.join(folder, VERSUS_FILE)
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return {row["versus"]: tuple(float(row[c]) for c in COLUMNS[1:]) for row in csv.DictReader(f)}


def score_once(folder, versus_folder, exe=EXE):
    """score(), computed once per (run, versus run) and kept in the run's reward_versus.csv."""
    name = os.path.basename(os.path.normpath(versus_folder))
    known = cached(folder)
    if name in known:
        return known[name]
    result = score(folder, versus_folder, exe)
    if result:
        path = os.path.join(folder, VERSUS_FILE)
        new_file = not os.path.exists(path)
        with open(path, "a") as f:
            if new_file:
                f.write(",".join(COLUMNS) + "\n")
            f.write("%s,%s\n" % (name, ",".join("%.6f" % v for v in result)))
    return result


def report(runs, versus_folder, versus_return, records, exe=EXE, tag=""):
    """Prints the table for `runs` [(method, seed, folder, final return)] against versus_folder; appends records
    (reward_prefers_versus/[<tag>/]<method>/s<seed>)."""
    name = os.path.basename(os.path.normpath(versus_folder))
    print("\ndo the final reward models prefer %s's behaviour (return %.0f) to their own run's? (surf_score_reward "
          "--versus: 5000 pairs of 50 steps, one segment from the run's own last episodes, one from %s's):" %
          (name, versus_return, name))
    print("| run | return at the end | model prefers %s | true reward prefers %s | model accuracy on these pairs |"
          % (name, name))
    print("|---|---|---|---|---|")
    for method, seed, folder, final in runs:
        if os.path.normpath(folder) == os.path.normpath(versus_folder):
            continue
        result = score_once(folder, versus_folder, exe)
        cells = ["%.3f" % result[2], "%.3f" % result[3], "%.3f" % result[0]] if result else ["—"] * 3
        print("| %s s%s | %.0f | %s |" % (method, seed, final, " | ".join(cells)))
        if result:
            records.append({"name": "reward_prefers_versus/%s%s/s%s" % (tag + "/" if tag else "", method, seed),
                            "value": result[2],
                            "unit": "fraction"})
    print("(below 0.5 where the true reward is near 1: the model rates its own run's plateau higher, so the policy "
          "sits at its learned reward's optimum)")
