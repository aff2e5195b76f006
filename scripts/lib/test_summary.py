#!/usr/bin/python3
"""Summarise the JUnit XML files that catkin's run_tests leaves under a results folder.

Prints every failing test case by name with the first lines of its message (so a CI log's tail says why), then one
closing line `N passed, N failed` (`, N skipped` when any).
Exit status: 0 when at least one test ran and none failed, 1 otherwise.

Counting: each gtest / rosunit <testcase> is one test. A rostest wrapper file (rostest-*.xml) adds a test only when the
wrapper itself failed (e.g. the test node crashed or timed out before writing its own results), so a passing rostest is
counted once, by its gtest cases.
"""
import argparse
import os
import sys
import xml.etree.ElementTree as ET


MESSAGE_LINES = 6


def failure_message(element):
    """A few lines of a <failure>/<error> that say why: its message attribute, else its text; of a traceback (rosunit
    puts the whole one in the message) the last lines, where the assertion and its message are."""
    text = (element.get("message") or "").strip() or (element.text or "").strip()
    lines = [l for l in text.splitlines() if l.strip()]
    if any(l.startswith("Traceback") for l in lines):
        return lines[-MESSAGE_LINES:]
    return lines[:MESSAGE_LINES]


def cases(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        yield ("%s (unreadable results: %s)" % (path, err), "failed", [])
        return
    for case in root.iter("testcase"):
        name = "%s.%s" % (case.get("classname", "?"), case.get("name", "?"))
        failure = case.find("failure")
        if failure is None:
            failure = case.find("error")
        if failure is not None:
            yield (name, "failed", failure_message(failure))
        elif case.find("skipped") is not None or case.get("status") == "notrun":
            yield (name, "skipped", [])
        else:
            yield (name, "passed", [])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results_dir", help="folder holding <package>/*.xml (catkin's CATKIN_TEST_RESULTS_DIR)")
    args = parser.parse_args()

    counts = {"passed": 0, "failed": 0, "skipped": 0}
    failures = []
    for dirpath, _, files in sorted(os.walk(args.results_dir)):
        for name in sorted(files):
            if not name.endswith(".xml"):
                continue
            path = os.path.join(dirpath, name)
            package = os.path.relpath(dirpath, args.results_dir)
            wrapper = name.startswith("rostest-")
            for case, status, message in cases(path):
                if wrapper and status != "failed":
                    continue
                counts[status] += 1
                if status == "failed":
                    failures.append(("%s: %s (%s)" % (package, case, name), message))
    for line, message in failures:
        print("FAILED  " + line)
        for text in message:
            print("        | " + text[:600])
    total = counts["passed"] + counts["failed"]
    summary = "%d passed, %d failed" % (counts["passed"], counts["failed"])
    if counts["skipped"]:
        summary += ", %d skipped" % counts["skipped"]
    if total == 0:
        print("no test results found under %s" % args.results_dir)
    print(summary)
    return 0 if total > 0 and counts["failed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
