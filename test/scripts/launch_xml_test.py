#!/usr/bin/python3
"""Every launch and rostest file is well-formed XML. A malformed one (e.g. '--' inside a comment) makes its rostest
report only a missing result file, far from the cause; this names the file and the position."""
import glob
import os
import unittest
import xml.dom.minidom
from xml.parsers.expat import ExpatError

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
FILES = sorted(glob.glob(os.path.join(ROOT, "launch", "*.launch")) +
               glob.glob(os.path.join(ROOT, "test", "launch", "*.launch")) +
               glob.glob(os.path.join(ROOT, "test", "launch", "*.test")))


class LaunchXml(unittest.TestCase):
    def test_there_are_files(self):
        self.assertGreater(len(FILES), 20)

    def test_every_file_parses(self):
        bad = []
        for path in FILES:
            try:
                xml.dom.minidom.parse(path)
            except ExpatError as e:
                bad.append("%s: %s" % (os.path.relpath(path, ROOT), e))
        self.assertEqual(bad, [])

    def test_a_double_dash_in_a_comment_is_caught(self):
        with self.assertRaises(ExpatError):
            xml.dom.minidom.parseString("<!-- train_offline --checkpoint --><launch/>")


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("surf_integration_tests", "launch_xml", LaunchXml)
