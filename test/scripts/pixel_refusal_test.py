#!/usr/bin/python3
"""Pixel PEBBLE is refused through the graph (docs/pixels.md, "Not done"): experiment.launch with observation:=pixels
method:=pebble ends by itself, agent_node's error names the in-process command, and no run folder is written."""
import os
import shutil
import subprocess
import unittest

HERE = os.path.dirname(os.path.realpath(__file__))
LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "launch", "experiment.launch"))


class PixelPebbleRefused(unittest.TestCase):
    def test_launch_refuses_pixel_pebble_with_the_in_process_command(self):
        results = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "pixel_refusal_%d" % os.getpid())
        shutil.rmtree(results, ignore_errors=True)
        out = subprocess.run(["roslaunch", LAUNCH, "method:=pebble", "observation:=pixels", "task:=cheetah-run",
                              "results_dir:=" + results, "commit:=test"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120, text=True).stdout
        self.assertIn("pixel PEBBLE and SURF run in process only today: scripts/run --task cheetah-run --method pebble "
                      "--observation pixels", out)
        self.assertIn("REQUIRED process [agent_node", out)
        self.assertFalse(os.path.exists(results) and os.listdir(results), "a run folder was written")


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_integration_tests", "pixel_refusal_test", PixelPebbleRefused)
