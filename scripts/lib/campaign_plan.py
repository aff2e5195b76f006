#!/usr/bin/python3
"""The runs of a campaign in the order scripts/multiseed would go (its --plan), each as done, resume or new, with
the run time each needs, and the campaign's time left.

A run is done, resumable or new by run_state.py's rules, the ones multiseed runs by. The run time of a method is
the mean final `wall_s` of this folder's finished runs of it (eval.csv; a resumed run's wall_s is its compute
time), so it holds for runs made the same way (task, preset, --jobs) on the same machine; a resumable run needs
that time times the fraction of its steps still to do. The campaign's time left is the sum over the runs left
divided by --jobs: arithmetic on measured times, not a measurement."""
import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from progress_report import hours, read_csv  # noqa: E402
from run_state import has_checkpoint, is_done, is_locked  # noqa: E402


def config_steps(folder):
    """`steps:` of a run's config.yaml (top level), or None."""
    try:
        with open(os.path.join(folder, "config.yaml")) as f:
            for line in f:
                if line.startswith("steps:"):
                    return int(line.split(":", 1)[1].split("#")[0])
    except (OSError, ValueError):
        pass
    return None


def final_wall(folder):
    rows = read_csv(os.path.join(folder, "eval.csv"))
    try:
        return float(rows[-1]["wall_s"]) if rows else None
    except (KeyError, ValueError):
        return None


def last_eval_step(folder):
    rows = read_csv(os.path.join(folder, "eval.csv"))
    return int(float(rows[-1]["step"])) if rows else 0


def running_note(folder):
    """A run going now in another multiseed holds its folder's lock; one started otherwise (by hand, or by a
    multiseed from before the lock) shows only by its fresh log."""
    if is_locked(folder):
        return "; running now (another process holds its lock)"
    log = os.path.join(folder, "run.log.tmp")
    if os.path.exists(log) and os.path.getmtime(log) > time.time() - 120:
        return "; running now? (its run.log.tmp changed in the last 2 minutes)"
    return ""


def method_walls(out):
    """method -> the final wall_s of its finished runs in the campaign folder."""
    walls = {}
    for name in sorted(os.listdir(out)) if os.path.isdir(out) else []:
        folder = os.path.join(out, name)
        method = name.rsplit("-s", 1)[0]
        if "-s" in name and is_done(folder) and final_wall(folder) is not None:
            walls.setdefault(method, []).append(final_wall(folder))
    return walls


def run_time_needed(out, method, seed, walls=None):
    """The run time [s] (method, seed) still needs by the rules above: 0 when done, the method's mean times the
    fraction of steps left for a resumable run, the mean for a new one; None when no finished run of the method
    is here to time it by (or a resumable run's steps are unknown)."""
    folder = os.path.join(out, "%s-s%s" % (method, seed))
    if is_done(folder):
        return 0.0
    walls = method_walls(out) if walls is None else walls
    if method not in walls:
        return None
    mean = statistics.mean(walls[method])
    if has_checkpoint(folder):
        steps = config_steps(folder)
        return mean * max(0.0, 1.0 - last_eval_step(folder) / float(steps)) if steps else None
    return mean


def plan(out, pairs, jobs):
    """Rows (n, method, seed, state, estimate) and the closing summary line."""
    folders = [(m, s, os.path.join(out, "%s-s%s" % (m, s))) for m, s in pairs]
    walls = method_walls(out)
    rows, left_s, counts, unknown = [], 0.0, {"done": 0, "resume": 0, "new": 0}, set()
    for n, (method, seed, folder) in enumerate(folders, 1):
        mean = statistics.mean(walls[method]) if method in walls else None
        basis = "mean of %d finished %s run%s here" % (len(walls.get(method, [])), method,
                                                       "" if len(walls.get(method, [])) == 1 else "s")
        if is_done(folder):
            state, wall = "done", final_wall(folder)
            if os.path.exists(os.path.join(folder, "imported.md")):
                state += " (imported, imported.md)"
            estimate = "took %s" % hours(wall) if wall is not None else ""
            counts["done"] += 1
        elif has_checkpoint(folder):
            counts["resume"] += 1
            step, steps = last_eval_step(folder), config_steps(folder)
            state = "resume" + (" (last evaluation at step %d of %s)" % (step, steps or "?") if step else "")
            state += running_note(folder)
            need = run_time_needed(out, method, seed, walls)
            if need is not None:
                left_s += need
                estimate = "~%s left (%s)" % (hours(need), basis)
            else:
                unknown.add(method)
                estimate = "time unknown (no finished %s run here)" % method
        else:
            counts["new"] += 1
            state = "new" + running_note(folder)
            if mean is not None:
                left_s += mean
                estimate = "~%s (%s)" % (hours(mean), basis)
            else:
                unknown.add(method)
                estimate = "time unknown (no finished %s run here)" % method
        rows.append((n, method, seed, state, estimate))
    summary = "%d runs: %d done, %d to resume, %d new" % (len(folders), counts["done"], counts["resume"],
                                                          counts["new"])
    timed = any(m not in unknown for m, _, f in folders if not is_done(f))
    if counts["resume"] + counts["new"] and not timed:
        summary += "; no time known yet (no finished run here of %s)" % ", ".join(sorted(unknown))
    elif counts["resume"] + counts["new"]:
        summary += "; ~%s of run time left, ~%s of machine time with --jobs %d" % (hours(left_s),
                                                                                  hours(left_s / jobs), jobs)
        if unknown:
            summary += ", not counting the runs of %s (no finished run here to time them by)" % ", ".join(
                sorted(unknown))
    return rows, summary


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="the campaign folder")
    parser.add_argument("--jobs", type=int, default=1, help="runs at once (multiseed --jobs)")
    parser.add_argument("--need", action="store_true",
                        help="print only the run time (whole seconds) each run still needs, or 'unknown' (no "
                             "finished run of its method here), one per line: scripts/multiseed --fit")
    parser.add_argument("pairs", nargs="+", metavar="METHOD:SEED", help="the runs, in their order")
    args = parser.parse_args()
    if args.jobs < 1:
        parser.error("--jobs must be >= 1")
    pairs = []
    for p in args.pairs:
        method, sep, seed = p.partition(":")
        if not sep or not method or not seed:
            parser.error("expected METHOD:SEED, got %r" % p)
        pairs.append((method, seed))
    if args.need:
        walls = method_walls(args.out)
        for method, seed in pairs:
            need = run_time_needed(args.out, method, seed, walls)
            print("unknown" if need is None else "%d" % round(need))
        return
    rows, summary = plan(args.out, pairs, args.jobs)
    for n, method, seed, state, estimate in rows:
        print("%3d  %-16s seed %-4s %s   %s" % (n, method, seed, state, estimate))
    print(summary)


if __name__ == "__main__":
    main()
