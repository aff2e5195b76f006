#!/usr/bin/python3
"""A pixel run through the graph labels its queries inside agent_node with the perfect teacher (docs/pixels.md):
experiment.launch with observation:=pixels method:=pebble teacher:=human ends by itself with agent_node's reason,
starts no GUI, and writes no run folder."""
import os
import re
import shutil
import subprocess
import unittest

HERE = os.path.dirname(os.path.realpath(__file__))
LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "launch", "experiment.launch"))


class PixelTeacherRefused(unittest.TestCase):
    def test_launch_refuses_a_human_teacher_for_a_pixel_run(self):
        results = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "pixel_refusal_%d" % os.getpid())
        shutil.rmtree(results, ignore_errors=True)
        out = subprocess.run(["roslaunch", LAUNCH, "method:=pebble", "observation:=pixels", "task:=cheetah-run", "teacher:=human",
                              "results_dir:=" + results, "commit:=test"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120, text=True).stdout
        self.assertIn("observation = pixels with method 'pebble' and teacher 'human': a pixel run labels its queries "
                      "inside agent_node with the perfect teacher", out)
        # roslaunch's NODES summary: no reward node, teacher node or GUI is started for a pixel run.
        self.assertIn("NODES", out)
        nodes = re.split(r"auto-starting|ROS_MASTER_URI=|process\[", out.split("NODES", 1)[1], maxsplit=1)[0]
        self.assertIn("agent_node", nodes)
        for name in ("reward_node", "scripted_teacher", "human_teacher", "preference_gui"):
            self.assertNotIn(name, nodes)
        self.assertIn("REQUIRED process [agent_node", out)
        self.assertFalse(os.path.exists(results) and os.listdir(results), "a run folder was written")


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_integration_tests", "pixel_refusal_test", PixelTeacherRefused)
