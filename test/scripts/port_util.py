"""A free TCP port on localhost, for the script tests that start their own ROS master or must point at none
(no ROS import here: those tests run from a plain shell; imported by path from this folder)."""
import socket


def unused_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]
