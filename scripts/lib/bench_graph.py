#!/usr/bin/python3
"""Graph benchmark (issue 6): environment steps per second of the same run through the split ROS graph
(roslaunch launch/experiment.launch: sim_node, agent_node writing run.bag, reward_node, scripted teacher) and in one
process (surf_run), measured in the same invocation on the same configuration. Steps/s = last episode's step /
its wall time since the experiment started (start-up and connection excluded on both sides; evaluation episodes
and feedback rounds included). Target: the graph within 10 % of in-process.

Runs are sequential (never two at once on this machine); each graph run has its own master port and ROS_HOME.
"""
import argparse
import csv
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEVEL = os.path.join(ROOT, "devel")


def steps_per_second(folder):
    with open(os.path.join(folder, "train.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise RuntimeError("no finished episode in %s" % folder)
    last = rows[-1]
    return float(last["step"]) / float(last["wall_s"])


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_inprocess(args, out):
    cmd = [os.path.join(DEVEL, "lib", "surf_core", "surf_run"), "--preset", args.preset, "--method", args.method,
           "--steps", str(args.steps), "--seed", str(args.seed), "--precision", args.precision, "--out", out,
           "--progress-every", "0"]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return steps_per_second(out)


def run_graph(args, results, name, record):
    env = dict(os.environ)
    env["ROS_HOME"] = tempfile.mkdtemp(prefix="surf_bench_graph_")
    env["ROS_MASTER_URI"] = "http://localhost:%d" % free_port()
    cmd = ["roslaunch", "-p", env["ROS_MASTER_URI"].rsplit(":", 1)[1], os.path.join(ROOT, "launch", "experiment.launch"),
           "preset:=" + args.preset, "method:=" + args.method, "steps:=%d" % args.steps, "seed:=%d" % args.seed,
           "precision:=" + args.precision, "results_dir:=" + results, "run_name:=" + name,
           "record:=" + ("true" if record else "false"), "commit:=bench"]
    with open(os.path.join(results, name + ".log"), "w") as log:
        subprocess.run(cmd, check=True, env=env, stdout=log, stderr=subprocess.STDOUT)
    shutil.rmtree(env["ROS_HOME"], ignore_errors=True)
    return steps_per_second(os.path.join(results, name)), simulator_waits(os.path.join(results, name + ".log"))


def simulator_waits(log):
    """agent_node's closing line: mean ms it waited for sim_node per training / evaluation step."""
    with open(log, errors="replace") as f:
        m = re.search(r"waited for the simulator ([0-9.]+) ms per training step \((\d+)\), ([0-9.]+) ms per "
                      r"evaluation step \((\d+)\)", f.read())
    return (float(m.group(1)), float(m.group(3))) if m else (float("nan"), float("nan"))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--preset", default="fast")
    parser.add_argument("--method", default="surf", help="sac | pebble | surf (default surf)")
    parser.add_argument("--steps", type=int, default=12000,
                        help="environment steps per run (default 12000: the fast preset's first feedback round)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--precision", default="auto")
    parser.add_argument("--repeats", type=int, default=1, help="alternating in-process / graph pairs")
    parser.add_argument("--out", default=None, help="keep the run folders here (default: a temporary folder)")
    parser.add_argument("--json", help="write the figures as a JSON list of {name, value, unit}")
    args = parser.parse_args()

    results = args.out or tempfile.mkdtemp(prefix="surf_bench_graph_runs_")
    os.makedirs(results, exist_ok=True)
    inproc, graph, graph_nobag = [], [], []
    for r in range(args.repeats):
        t = time.time()
        inproc.append(run_inprocess(args, os.path.join(results, "inprocess-%d" % r)))
        speed, waits = run_graph(args, results, "graph-%d" % r, True)
        graph.append(speed)
        graph_nobag.append(run_graph(args, results, "graph-nobag-%d" % r, False)[0])
        print("pair %d: in-process %.1f steps/s, graph %.1f (without bag %.1f) steps/s (%.0f s); the agent waited "
              "%.3f ms per training step and %.3f ms per evaluation step for sim_node"
              % (r, inproc[-1], graph[-1], graph_nobag[-1], time.time() - t, waits[0], waits[1]), flush=True)
    best = lambda v: max(v)  # the least disturbed run of each kind (the machine is shared)
    ratio = best(graph) / best(inproc)
    print("\n| %s %s, %d steps | steps/s (best of %d) |" % (args.method, args.preset, args.steps, args.repeats))
    print("|---|---|")
    print("| in process (surf_run) | %.1f |" % best(inproc))
    print("| ROS graph, bag on | %.1f |" % best(graph))
    print("| ROS graph, no bag | %.1f |" % best(graph_nobag))
    print("| graph / in-process | %.3f (target >= 0.90: %s) |" % (ratio, "met" if ratio >= 0.9 else "NOT met"))
    if args.json:
        records = [{"name": "graph_steps_per_s", "value": best(graph), "unit": "steps/s"},
                   {"name": "graph_nobag_steps_per_s", "value": best(graph_nobag), "unit": "steps/s"},
                   {"name": "inprocess_steps_per_s", "value": best(inproc), "unit": "steps/s"},
                   {"name": "graph_over_inprocess", "value": ratio, "unit": "ratio"}]
        with open(args.json, "w") as f:
            json.dump(records, f, indent=1)
        print("bench graph: wrote %s" % args.json)
    if not args.out:
        shutil.rmtree(results, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
