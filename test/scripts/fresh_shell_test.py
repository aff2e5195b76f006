#!/usr/bin/python3
"""Every scripts/* entry point works from a fresh shell (issue 22): each one's quickest mode runs under
`env -i` with only PATH=/usr/bin:/bin and HOME, and must succeed without "Resource not found" or a missing
workspace. Writes a JUnit file (catkin's run_tests target) at the path given as the only argument, and prints
one line per case."""
import os
import subprocess
import sys
import time
from xml.sax.saxutils import escape

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# (name, command, text the output must contain): the quickest mode of each entry point that still needs its
# environment (the workspace's packages, the built executables, the shipped config).
CASES = [
    ("setup_help", ["scripts/setup", "--help"], "usage: scripts/setup"),
    ("test_help", ["scripts/test", "--help"], "usage: scripts/test"),
    ("run_print_config", ["scripts/run", "--print-config", "--preset", "smoke"], "surf_update: 20"),
    ("multiseed_help", ["scripts/multiseed", "--help"], "usage"),
    # Two short runs at once (--jobs): both must finish; their folders are removed again.
    ("multiseed_jobs", ["bash", "-c", "d=$(mktemp -d) && scripts/multiseed --out $d --methods sac,pebble --seeds 1 "
                        "--jobs 2 --preset smoke --set steps=1200 && ls $d/sac-s1/eval.csv $d/pebble-s1/eval.csv && "
                        "rm -rf $d"], "pebble seed 1 finished"),
    ("bench_list", ["scripts/bench", "--help"], "Benchmarks"),
    ("bench_graph_help", ["scripts/bench", "graph", "--help"], "usage"),
    # roslaunch resolves $(find surf_agent) etc. to list the launch file's arguments: the bug of issue 22.
    ("experiment_ros_args", ["scripts/experiment", "--ros-args"], "preset"),
    ("rospack_finds_packages", ["bash", "-c", "source scripts/lib/env.sh && rospack find surf_agent"], "surf_agent"),
]


def run(command):
    env = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root")}
    start = time.time()
    p = subprocess.run(command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=300)
    return p.returncode, p.stdout, time.time() - start


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "fresh_shell_test.xml")
    cases = []
    for name, command, expected in CASES:
        code, text, seconds = run(command)
        problems = []
        if code != 0:
            problems.append("exit status %d" % code)
        if expected not in text:
            problems.append("output lacks %r" % expected)
        # "command not found": a help text whose backticks the shell ran (an unquoted heredoc).
        for bad in ("Resource not found", "setup.bash missing", "command not found"):
            if bad in text:
                problems.append("output says %r" % bad)
        cases.append((name, " ".join(command), problems, text, seconds))
        print("%-24s %s (%.1f s)%s" % (name, "ok" if not problems else "FAILED", seconds,
                                       "" if not problems else ": " + "; ".join(problems)))
    failures = sum(1 for c in cases if c[2])
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="fresh_shell" tests="%d" errors="0" failures="%d">\n'
                % (len(cases), failures))
        for name, command, problems, text, seconds in cases:
            f.write('  <testcase classname="FreshShell" name="%s" time="%.2f">\n' % (name, seconds))
            if problems:
                f.write('    <failure message="%s">%s</failure>\n' % (escape("; ".join(problems), {'"': "&quot;"}),
                                                                      escape(command + "\n" + text[-4000:])))
            f.write("  </testcase>\n")
        f.write("</testsuite>\n")
    # As catkin's test wrappers: the verdict is in the result file (scripts/test reads them all); a non-zero exit
    # would stop `make run_tests` before the other tests.
    return 0


if __name__ == "__main__":
    sys.exit(main())
