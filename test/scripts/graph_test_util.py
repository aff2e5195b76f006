"""Small pieces the graph test scripts share (imported by path: `sys.path` gets this folder, the scripts' own,
resolved through catkin's relay)."""
import os
import xmlrpc.client

import rosgraph
import rospy
from surf_msgs.msg import PreferenceLabel


def eval_rows(folder):
    """eval.csv without its wall-time column."""
    with open(os.path.join(folder, "eval.csv")) as f:
        return [",".join(line.strip().split(",")[:-1]) for line in f if line.strip()]


def read(path):
    with open(path, "rb") as f:
        return f.read()


def node_pid(caller, node):
    """The process of `node`, from its own XML-RPC server (None while it is not registered)."""
    try:
        uri = rosgraph.Master(caller).lookupNode(node)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(caller)
        return int(pid) if code == 1 else None
    except Exception:
        return None


def external_label(query_id, round_, choice, teacher_id):
    """A PreferenceLabel from an outside teacher, shown and answered now."""
    m = PreferenceLabel()
    m.header.stamp = rospy.Time.now()
    m.query_id = query_id
    m.feedback_round = round_
    m.choice = choice
    m.teacher_kind = PreferenceLabel.TEACHER_EXTERNAL
    m.teacher_id = teacher_id
    m.shown_stamp = m.answered_stamp = m.header.stamp
    return m
