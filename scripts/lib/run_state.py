#!/usr/bin/python3
"""Where one run folder of a campaign stands: done, resume or new. The one place these rules live: scripts/multiseed
runs by them and its --plan (campaign_plan.py) reports by them.

  done    eval.csv exists, and run.log has the results line (RESULTS_DIR) or the folder has an imported.md (a run
          taken over from an earlier campaign; it says from where). No checkpoint is needed, so finished runs
          committed without theirs (campaigns under docs/results/) count as done on a fresh clone.
  resume  not done, with config.yaml and a checkpoint (checkpoint/ or checkpoint.old/ holding experiment.ckpt):
          scripts/run --resume continues it.
  new     anything else: the run starts (again) from its first step.

Usage: run_state.py FOLDER [FOLDER ...]  prints one state per line, in order."""
import os
import sys


def is_done(folder):
    if not os.path.exists(os.path.join(folder, "eval.csv")):
        return False
    if os.path.exists(os.path.join(folder, "imported.md")):
        return True
    try:
        with open(os.path.join(folder, "run.log"), errors="replace") as f:
            return "RESULTS_DIR" in f.read()
    except OSError:
        return False


def has_checkpoint(folder):
    return os.path.exists(os.path.join(folder, "config.yaml")) and any(
        os.path.exists(os.path.join(folder, c, "experiment.ckpt")) for c in ("checkpoint", "checkpoint.old"))


def state(folder):
    if is_done(folder):
        return "done"
    return "resume" if has_checkpoint(folder) else "new"


def is_locked(folder):
    """Whether a process holds an flock on the folder, as scripts/multiseed does while it runs the run: read from
    /proc/locks (the folder's device and inode), without touching the lock."""
    try:
        st = os.stat(folder)
        with open("/proc/locks") as f:
            lines = f.read().splitlines()
    except OSError:
        return False
    key = "%02x:%02x:%d" % (os.major(st.st_dev), os.minor(st.st_dev), st.st_ino)
    return any(len(p) > 5 and p[1] == "FLOCK" and p[5] == key for p in (line.split() for line in lines))


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    for folder in argv:
        print(state(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
