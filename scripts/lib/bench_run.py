#!/usr/bin/python3
"""Run-time benchmark (issue 16): how fast a whole experiment goes on this machine, not one kernel.

For each preset it starts the walker-walk SURF run of the e2e protocol (100 queries, 10 per round, every 20k steps,
500k steps) with the in-process runner, lets it run --window-<preset> steps (fast 40k, paper 20k; both include the
first feedback round at step 10k) and stops it. It records
  run_steps_per_s/<preset>            steps per wall second over the window (pre-training and a round included)
  run_projected_s/<preset>/500000     the run's own projection of its total time: elapsed + the progress line's
                                      ETA, which counts the feedback rounds still to come (surf/loop/run_eta.h)
With --full PRESET it runs that preset to its end instead and records run_wall_s/<preset>/500000 (eval.csv's last
wall_s). With --parallel it also times two runs at once (seeds s and s+1, SURF_NN_THREADS=1 each) over the same
window, right after the one run with both threads, and records
  run_steps_per_s/<preset>/2x1thread  the two runs' steps/s summed
  run_parallel_speedup/<preset>       that sum / the one run's steps/s: above 1, a campaign of many seeds finishes
                                      sooner with two one-thread runs side by side than with one two-thread run Runs alone only mean something on a quiet machine: the load average before and after is printed and
recorded (run_load_avg/<preset>) so that a shared figure is recognisable.
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PROTOCOL = ["--task", "walker-walk", "--method", "surf", "--budget", "100", "--per-round", "10",
            "--interval", "20000", "--steps", "500000"]
LINE = re.compile(r"\] step (\d+)/(\d+) .*\| elapsed (\S+) \| ETA (\S+)")


def seconds(text):
    """format_duration's text ("1h05m", "3m07s", "42s") in seconds; None for "?"."""
    m = re.fullmatch(r"(?:(\d+)h)?(?:(\d+)m)?(?:(\d+)s)?", text)
    if text == "?" or not m or not any(m.groups()):
        return None
    h, mi, s = (int(g) if g else 0 for g in m.groups())
    return 3600 * h + 60 * mi + s


def window_run(preset, steps, seed, out, precision, env=None, tag="window"):
    """Runs until the progress line reports >= steps; returns (steps/s, projected s, last line)."""
    folder = os.path.join(out, "%s-%s" % (preset, tag))
    shutil.rmtree(folder, ignore_errors=True)
    cmd = [os.path.join(ROOT, "scripts", "run"), "--preset", preset, "--seed", str(seed), "--precision", precision,
           "--progress-every", "5", "--out", folder] + PROTOCOL
    print("+ " + " ".join(cmd), flush=True)
    start = time.time()
    process = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True, env=env)
    last = None
    try:
        for line in process.stdout:
            m = LINE.search(line)
            if not m:
                continue
            last = line.strip()
            done = int(m.group(1))
            print("  %s%s" % ("[%s] " % tag if tag != "window" else "", last), flush=True)
            if done >= steps:
                wall = time.time() - start
                elapsed, eta = seconds(m.group(3)), seconds(m.group(4))
                projected = elapsed + eta if elapsed is not None and eta is not None else None
                return done / wall, projected, last
    finally:
        if process.poll() is None:
            os.killpg(process.pid, 9)
            process.wait()
    sys.exit("bench run: the %s run ended before step %d (last line: %s)" % (preset, steps, last))


def parallel_runs(preset, steps, seed, out, precision):
    """Two window runs at once, one nn thread each (SURF_NN_THREADS); returns their steps/s summed."""
    env = dict(os.environ, SURF_NN_THREADS="1", OMP_NUM_THREADS="1")  # the nn layer's cap, and OpenMP's
    rates = {}

    def one(s):
        rates[s] = window_run(preset, steps, s, out, precision, env=env, tag="parallel-s%d" % s)[0]

    threads = [threading.Thread(target=one, args=(s,)) for s in (seed, seed + 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if len(rates) != 2:
        sys.exit("bench run: a parallel %s run failed" % preset)
    return sum(rates.values())


def full_run(preset, seed, out, precision):
    # Through scripts/multiseed: an interrupted full run resumes from its checkpoint when started again.
    campaign = os.path.join(out, "%s-full" % preset)
    cmd = [os.path.join(ROOT, "scripts", "multiseed"), "--out", campaign,
           "--methods", "surf", "--seeds", str(seed), "--preset", preset, "--precision", precision] + PROTOCOL[2:]
    print("+ " + " ".join(cmd), flush=True)
    if subprocess.call(cmd) != 0:
        sys.exit("bench run: the full %s run failed" % preset)
    with open(os.path.join(campaign, "surf-s%d" % seed, "eval.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows or int(rows[-1]["step"]) != 500000:
        sys.exit("bench run: the full %s run did not reach step 500000" % preset)
    return float(rows[-1]["wall_s"])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presets", default="fast,paper", help="presets to time over a window (default fast,paper)")
    parser.add_argument("--window-fast", type=int, default=40000)
    parser.add_argument("--window-paper", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--precision", default="auto", help="auto | fp32 | bf16 (default auto)")
    parser.add_argument("--parallel", action="store_true",
                        help="also time two one-thread runs side by side over the same window (see above)")
    parser.add_argument("--full", metavar="PRESET", help="run PRESET to its end instead (hours) and record its wall time")
    parser.add_argument("--out", default=os.path.join(ROOT, "results", "bench-run"))
    parser.add_argument("--json", help="write the figures as a JSON list of {name, value, unit}")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    records = []

    def load(preset, when):
        one = os.getloadavg()[0]
        print("bench run: load average %s the %s run: %.2f (2 cores: above ~0.5 the figure is shared)" %
              (when, preset, one), flush=True)
        return one

    if args.full:
        before = load(args.full, "before")
        wall = time.time()
        value = full_run(args.full, args.seed, args.out, args.precision)
        records.append({"name": "run_wall_s/%s/500000" % args.full, "value": value, "unit": "s"})
        records.append({"name": "run_load_avg/%s" % args.full, "value": max(before, load(args.full, "after")),
                        "unit": "load"})
        print("| preset | wall of the 500k run (s) | hours |\n|---|---|---|\n| %s | %.0f | %.2f |" %
              (args.full, value, value / 3600))
    else:
        rows = []
        for preset in args.presets.split(","):
            window = getattr(args, "window_" + preset, None) or 20000
            before = load(preset, "before")
            rate, projected, _ = window_run(preset, window, args.seed, args.out, args.precision)
            after = load(preset, "after")
            records.append({"name": "run_steps_per_s/%s" % preset, "value": rate, "unit": "steps/s"})
            if projected is not None:
                records.append({"name": "run_projected_s/%s/500000" % preset, "value": projected, "unit": "s"})
            records.append({"name": "run_load_avg/%s" % preset, "value": max(before, after), "unit": "load"})
            both = None
            if args.parallel:
                both = parallel_runs(preset, window, args.seed, args.out, args.precision)
                after = max(after, load(preset, "after the parallel"))
                records.append({"name": "run_steps_per_s/%s/2x1thread" % preset, "value": both, "unit": "steps/s"})
                records.append({"name": "run_parallel_speedup/%s" % preset, "value": both / rate, "unit": "ratio"})
            rows.append((preset, window, rate, projected, max(before, after), both))
        print("\n| preset | window (steps) | steps/s | projected 500k run | two 1-thread runs: steps/s summed "
              "(speed-up) | load avg |\n|---|---|---|---|---|---|")
        for preset, window, rate, projected, loadavg, both in rows:
            print("| %s | %d | %.1f | %s | %s | %.2f |" % (
                preset, window, rate, "%.0f s (%.2f h)" % (projected, projected / 3600) if projected else "—",
                "%.1f (%.2fx)" % (both, both / rate) if both else "—", loadavg))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(records, f, indent=1)
        print("bench run: wrote %s" % args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
