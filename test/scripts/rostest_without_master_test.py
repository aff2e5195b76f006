#!/usr/bin/python3
"""Every C++ test node of the workspace's rostest files (the `<test type=...>` entries that are built binaries),
run by hand with no ROS master, fails at once with exit status 2 and says how to run it
(surf_msgs/rostest_main.h), where roscpp alone would wait for a master forever. The binaries are found from the
.test files, so a new rostest node that skips the shared main fails here."""
import glob
import os
import re
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # port_util, beside this script
from port_util import unused_port  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
DEVEL_LIB = os.path.join(ROOT, "devel", "lib")


def rostest_binaries():
    """(package, executable) of every C++ rostest node named by a .test file in the source tree."""
    found = set()
    for test_file in glob.glob(os.path.join(ROOT, "**", "*.test"), recursive=True):
        if os.sep + "build" + os.sep in test_file or os.sep + "devel" + os.sep in test_file:
            continue
        with open(test_file) as f:
            text = f.read()
        for tag in re.findall(r"<test\b[^>]*>", text):
            pkg, kind = re.search(r'pkg="([^"]+)"', tag), re.search(r'type="([^"]+)"', tag)
            if pkg and kind and not kind.group(1).endswith(".py"):
                found.add((pkg.group(1), kind.group(1)))
    return sorted(found)



class RostestWithoutMaster(unittest.TestCase):
    def test_every_rostest_node_fails_fast(self):
        binaries = rostest_binaries()
        self.assertGreaterEqual(len(binaries), 12, binaries)  # the 12 of 2026-12-24; more may come
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % unused_port())
        for package, name in binaries:
            exe = os.path.join(DEVEL_LIB, package, name)
            with self.subTest(node=name):
                self.assertTrue(os.access(exe, os.X_OK), exe + " is not built")
                try:
                    p = subprocess.run([exe], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                       text=True, timeout=60)
                except subprocess.TimeoutExpired:
                    self.fail(name + " waited for a ROS master instead of failing")
                self.assertEqual(p.returncode, 2, p.stdout[-2000:])
                self.assertIn("no ROS master at " + env["ROS_MASTER_URI"], p.stdout)
                self.assertIn("rostest", p.stdout)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "rostest_without_master", RostestWithoutMaster)
