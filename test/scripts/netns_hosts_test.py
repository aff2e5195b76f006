#!/usr/bin/python3
"""Who may write into a run (issue 19, item 5), with two "hosts" made by the test itself: network namespaces A and B
joined by a veth pair with 10.x addresses that exist only inside them (root only; skipped otherwise).

(a) A runs a graph the default way (ROS_HOSTNAME=localhost, teacher:=external so the first round stays open).
    From B: the master and reward_node's service port (AddTransitions, SubmitLabels, RunFeedbackRound) do not
    accept connections, so no label or transition can be sent. What B CAN reach is measured and printed: the
    nodes' XML-RPC servers listen on every address, and a stranger's `shutdown` call stops a node (sim_node here).
(b) Unless SURF_NETNS_TWO_HOST=0 (about two smoke runs long): the documented two-host setup, sim_node on B and the
    rest on A with explicit ROS_IP, runs a pebble smoke experiment to its end with the same evaluation returns and
    agent checkpoint as the same experiment on one host."""
import os
import shutil
import signal
import subprocess
import sys
import time
import unittest

TAG = "%d" % (os.getpid() % 100000)
NS_A, NS_B = "surfA" + TAG, "surfB" + TAG
VETH_A, VETH_B = "vsa" + TAG, "vsb" + TAG
OCTET = 10 + os.getpid() % 200
ADDR_A, ADDR_B = "10.231.%d.1" % OCTET, "10.231.%d.2" % OCTET
PORT = 11311
LAUNCH = os.path.normpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "launch"))


def run(*args, check=True):
    return subprocess.run(list(args), check=check, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def in_ns(ns, env, *args, log=None):
    """Starts a process inside namespace `ns` in its own process group."""
    out = open(log, "w") if log else subprocess.DEVNULL
    return subprocess.Popen(["ip", "netns", "exec", ns] + list(args), env=env, stdout=out, stderr=subprocess.STDOUT,
                            start_new_session=True)


def stop(process, grace=15.0):
    if process is None or process.poll() is not None:
        return
    os.killpg(process.pid, signal.SIGINT)
    try:
        process.wait(grace)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(5)


def ns_python(ns, code, env=None):
    """Runs a short python3 program inside `ns`; returns its stdout lines."""
    result = subprocess.run(["ip", "netns", "exec", ns, sys.executable, "-c", code], env=env or os.environ.copy(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
    return result.stdout.strip().splitlines()


def ros_env(home, **extra):
    env = os.environ.copy()
    for key in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME"):
        env.pop(key, None)
    env["ROS_HOME"] = home
    env.update(extra)
    return env


def can_run_namespaces():
    if os.geteuid() != 0:
        return "not root: network namespaces need root (run scripts/test as root to include this test)"
    if shutil.which("ip") is None:
        return "no `ip` command (iproute2)"
    probe = "surfprobe" + TAG
    if run("ip", "netns", "add", probe, check=False).returncode != 0:
        return "`ip netns add` failed here (no CAP_SYS_ADMIN?)"
    run("ip", "netns", "del", probe, check=False)
    return ""


SKIP = can_run_namespaces()

# docs/security.md's nftables rule set: loopback, answers to our own connections, the peer (None: none), ssh.
FIREWALL = """table inet surf_ros {
  chain input {
    type filter hook input priority 0; policy accept;
    iif "lo" accept
    ct state established,related accept
%s    tcp dport 22 accept
    meta l4proto tcp drop
  }
}
"""


def apply_firewall(ns, peer):
    """Loads the rule set into namespace `ns`; returns "" or why it could not."""
    if shutil.which("nft") is None:
        return "no nft (nftables)"
    rules = FIREWALL % ("    ip saddr %s accept\n" % peer if peer else "")
    result = subprocess.run(["ip", "netns", "exec", ns, "nft", "-f", "-"], input=rules, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    return "" if result.returncode == 0 else "nft failed: " + result.stdout.strip()


def connect(ns, host, port):
    """'connects' or the error, from inside namespace `ns`."""
    code = ("import socket\ns = socket.socket()\ns.settimeout(3)\ntry:\n    s.connect((%r, %d))\n    print('connects')\n"
            "except Exception as e:\n    print(type(e).__name__)\n" % (host, port))
    return ns_python(ns, code)[-1]


@unittest.skipIf(SKIP, SKIP)
class TwoHosts(unittest.TestCase):
    def setUp(self):
        self.processes = []
        self.home = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "netns_hosts_" + TAG)
        shutil.rmtree(self.home, ignore_errors=True)
        os.makedirs(self.home)
        run("ip", "netns", "add", NS_A)
        run("ip", "netns", "add", NS_B)
        run("ip", "link", "add", VETH_A, "type", "veth", "peer", "name", VETH_B)
        run("ip", "link", "set", VETH_A, "netns", NS_A)
        run("ip", "link", "set", VETH_B, "netns", NS_B)
        for ns, dev, addr in ((NS_A, VETH_A, ADDR_A), (NS_B, VETH_B, ADDR_B)):
            run("ip", "netns", "exec", ns, "ip", "addr", "add", addr + "/24", "dev", dev)
            run("ip", "netns", "exec", ns, "ip", "link", "set", dev, "up")
            run("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")

    def tearDown(self):
        for p in reversed(self.processes):
            stop(p)
        run("ip", "netns", "del", NS_A, check=False)  # takes the veth pair with it
        run("ip", "netns", "del", NS_B, check=False)
        shutil.rmtree(self.home, ignore_errors=True)

    def start(self, ns, env, *args, log):
        p = in_ns(ns, env, *args, log=os.path.join(self.home, log))
        self.processes.append(p)
        return p

    def master_call(self, ns, env, method, *args):
        code = ("import xmlrpc.client\nm = xmlrpc.client.ServerProxy('http://localhost:%d')\nprint(m.%s('/netns_test', %s)[2])"
                % (PORT, method, ", ".join(repr(a) for a in args)))
        return ns_python(ns, code, env)[-1]

    def wait_for_service(self, ns, env, name, timeout=120):
        deadline = time.time() + timeout
        while time.time() < deadline:
            try:
                uri = self.master_call(ns, env, "lookupService", name)
                if uri.startswith("rosrpc://"):
                    return uri
            except (IndexError, subprocess.TimeoutExpired):
                pass
            time.sleep(1)
        self.fail("no %s inside %s after %d s" % (name, ns, timeout))

    def test_a_stranger_on_the_network_cannot_write_into_a_default_graph(self):
        env = ros_env(os.path.join(self.home, "a"), ROS_HOSTNAME="localhost", ROS_MASTER_URI="http://localhost:%d" % PORT)
        self.start(NS_A, env, "roslaunch", "-p", str(PORT), os.path.join(LAUNCH, "experiment.launch"),
                   "preset:=smoke", "method:=pebble", "teacher:=external", "record:=false", "commit:=test",
                   "results_dir:=" + os.path.join(self.home, "a_results"), "run_name:=default", log="a.log")
        labels_uri = self.wait_for_service(NS_A, env, "/surf/submit_labels")
        transitions_uri = self.wait_for_service(NS_A, env, "/surf/add_transitions")
        service_port = int(labels_uri.rsplit(":", 1)[1])
        self.assertEqual(int(transitions_uri.rsplit(":", 1)[1]), service_port)  # one TCPROS port per node
        reward_api = self.master_call(NS_A, env, "lookupNode", "/reward_node")
        sim_api = self.master_call(NS_A, env, "lookupNode", "/sim_node")
        reward_xmlrpc = int(reward_api.rstrip("/").rsplit(":", 1)[1])
        sim_xmlrpc = int(sim_api.rstrip("/").rsplit(":", 1)[1])

        # Inside A (the control: the same ports answer there).
        self.assertEqual(connect(NS_A, "127.0.0.1", PORT), "connects")
        self.assertEqual(connect(NS_A, "127.0.0.1", service_port), "connects")
        # From B: neither the master nor reward_node's services accept a connection on A's address.
        master_from_b = connect(NS_B, ADDR_A, PORT)
        services_from_b = connect(NS_B, ADDR_A, service_port)
        self.assertNotEqual(master_from_b, "connects")
        self.assertNotEqual(services_from_b, "connects")
        # A label sent locally arrives (refused for its unknown id: the channel works); none from B ever could.
        control = ns_python(NS_A, (
            "import rospy\nfrom surf_msgs.msg import PreferenceLabel\nfrom surf_msgs.srv import SubmitLabels\n"
            "rospy.init_node('control', anonymous=True)\nrospy.wait_for_service('/surf/submit_labels', 60)\n"
            "r = rospy.ServiceProxy('/surf/submit_labels', SubmitLabels)(labels=[PreferenceLabel(query_id=10**9)])\n"
            "print(list(r.refused_reasons))\n"), env)
        self.assertIn("unknown query id", control[-1])

        # What B can reach: the nodes' XML-RPC servers (roscpp binds them to every address).
        reward_xmlrpc_from_b = connect(NS_B, ADDR_A, reward_xmlrpc)
        sim_xmlrpc_from_b = connect(NS_B, ADDR_A, sim_xmlrpc)

        # docs/security.md's firewall for a one-machine run closes that door; the graph inside A still works.
        firewall = apply_firewall(NS_A, None)
        if firewall:
            print("netns: firewall not checked: " + firewall)
        else:
            self.assertNotEqual(connect(NS_B, ADDR_A, reward_xmlrpc), "connects")
            self.assertEqual(connect(NS_A, "127.0.0.1", reward_xmlrpc), "connects")
            again = ns_python(NS_A, (
                "import rospy\nfrom surf_msgs.msg import PreferenceLabel\nfrom surf_msgs.srv import SubmitLabels\n"
                "rospy.init_node('control', anonymous=True)\n"
                "r = rospy.ServiceProxy('/surf/submit_labels', SubmitLabels)(labels=[PreferenceLabel(query_id=10**9)])\n"
                "print(list(r.refused_reasons))\n"), env)
            self.assertIn("unknown query id", again[-1])
            run("ip", "netns", "exec", NS_A, "nft", "delete", "table", "inet", "surf_ros")

        # Without it, a stranger's `shutdown` stops a node (last: the run ends with sim_node).
        shutdown = "not reachable"
        if sim_xmlrpc_from_b == "connects":
            shutdown = ns_python(NS_B, "import xmlrpc.client\nprint(xmlrpc.client.ServerProxy('http://%s:%d/')"
                                       ".shutdown('/stranger', 'netns test'))" % (ADDR_A, sim_xmlrpc))[-1]
            time.sleep(2)
        sim_alive = connect(NS_A, "127.0.0.1", sim_xmlrpc) == "connects"  # its process, not the master (gone too)
        print("netns: from B, master %s, reward_node services %s, reward_node XML-RPC %s; %s; sim_node shutdown "
              "from B without it: %s (sim_node afterwards: %s)" %
              (master_from_b, services_from_b, reward_xmlrpc_from_b,
               "with the firewall in A the XML-RPC port is closed to B and A still works" if not firewall
               else "firewall not checked", shutdown, "running" if sim_alive else "gone"))

    @unittest.skipIf(os.environ.get("SURF_NETNS_TWO_HOST") == "0", "SURF_NETNS_TWO_HOST=0 skips the two-host experiment")
    def test_two_hosts_run_the_same_experiment_as_one(self):
        args = ["preset:=smoke", "method:=pebble", "precision:=fp32", "seed:=5", "record:=false", "commit:=test"]
        one = ros_env(os.path.join(self.home, "one"), ROS_HOSTNAME="localhost", ROS_MASTER_URI="http://localhost:%d" % PORT)
        p = self.start(NS_A, one, "roslaunch", "-p", str(PORT), os.path.join(LAUNCH, "experiment.launch"), *args,
                       "results_dir:=" + os.path.join(self.home, "one_results"), "run_name:=one", log="one.log")
        p.wait(600)
        # Both "hosts" behind docs/security.md's firewall, each accepting only the other.
        firewall = apply_firewall(NS_A, ADDR_B) or apply_firewall(NS_B, ADDR_A)
        master = "http://%s:%d" % (ADDR_A, PORT)
        a_env = ros_env(os.path.join(self.home, "two_a"), ROS_IP=ADDR_A, ROS_MASTER_URI=master)
        b_env = ros_env(os.path.join(self.home, "two_b"), ROS_IP=ADDR_B, ROS_MASTER_URI=master)
        a = self.start(NS_A, a_env, "roslaunch", "-p", str(PORT), os.path.join(LAUNCH, "experiment.launch"), *args,
                       "sim:=false", "results_dir:=" + os.path.join(self.home, "two_results"), "run_name:=two",
                       log="two_a.log")
        self.wait_for_service(NS_A, ros_env("/tmp", ROS_MASTER_URI="http://localhost:%d" % PORT), "/rosout/get_loggers", 60)
        self.start(NS_B, b_env, "roslaunch", os.path.join(LAUNCH, "sim_node.launch"), log="two_b.log")
        a.wait(600)
        for name in ("eval.csv",):
            rows = [open(os.path.join(self.home, d, name)).read().splitlines() for d in ("one_results/one", "two_results/two")]
            strip = [[",".join(r.split(",")[:-1]) for r in rs] for rs in rows]  # drop the wall-time column
            self.assertGreaterEqual(len(strip[0]), 4, "header and the three evaluations of a smoke run")
            self.assertEqual(strip[0], strip[1])
        for name in ("agent.ckpt", "reward.ckpt"):
            one_bytes = open(os.path.join(self.home, "one_results/one/checkpoint", name), "rb").read()
            two_bytes = open(os.path.join(self.home, "two_results/two/checkpoint", name), "rb").read()
            self.assertEqual(one_bytes, two_bytes, name)
        print("netns: the two-host run (sim_node in B%s) equals the one-host run: eval.csv and checkpoints" %
              (", both behind the firewall" if not firewall else "; firewall not applied: " + firewall))


if __name__ == "__main__":
    import rostest
    rostest.rosrun("surf_integration_tests", "netns_hosts", TwoHosts)
