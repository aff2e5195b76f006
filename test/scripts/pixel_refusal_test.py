#!/usr/bin/python3
"""Who may answer a pixel run's queries through the graph (docs/pixels.md): the reward model trains inside agent_node,
so experiment.launch with observation:=pixels starts no reward_node for any teacher, the GUI only for teacher:=human
and nothing for external; and what still cannot work is refused at start with agent_node's reason, before anything
is published: asynchronous feedback (a pixel session holds the agent until its labels are in)."""
import os
import re
import shutil
import subprocess
import unittest

HERE = os.path.dirname(os.path.realpath(__file__))
LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "launch", "experiment.launch"))


def launch_nodes(*args):
    """The nodes roslaunch would start (roslaunch --nodes: parsed, nothing run)."""
    out = subprocess.run(["roslaunch", "--nodes", LAUNCH] + list(args), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, timeout=60, text=True).stdout
    return {line.strip().lstrip("/") for line in out.splitlines() if line.startswith("/")}


class PixelTeacherRefused(unittest.TestCase):
    def test_which_nodes_answer_a_pixel_run(self):
        pixel = ["method:=pebble", "observation:=pixels", "task:=cheetah-run"]
        self.assertEqual(launch_nodes(*pixel, "teacher:=human"), {"agent_node", "sim_node", "human_teacher"})
        self.assertEqual(launch_nodes(*pixel, "teacher:=external"), {"agent_node", "sim_node"})
        self.assertEqual(launch_nodes(*pixel, "teacher:=scripted"), {"agent_node", "sim_node"})
        # a state run still has its reward node and teacher
        self.assertEqual(launch_nodes("method:=pebble", "teacher:=human"),
                         {"agent_node", "sim_node", "reward_node", "human_teacher"})

    def test_launch_refuses_asynchronous_feedback_for_a_pixel_run(self):
        results = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "pixel_refusal_%d" % os.getpid())
        shutil.rmtree(results, ignore_errors=True)
        out = subprocess.run(["roslaunch", LAUNCH, "method:=pebble", "observation:=pixels", "task:=cheetah-run",
                              "teacher:=external", "feedback:=async", "results_dir:=" + results, "commit:=test"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120, text=True).stdout
        self.assertIn("observation = pixels with method 'pebble' and feedback 'async': a pixel session holds the "
                      "agent until its labels are in", out)
        # roslaunch's NODES summary: no reward node, teacher node or GUI is started for this pixel run.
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
