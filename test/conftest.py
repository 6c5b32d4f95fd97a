"""Shared fixtures; DDS stays on loopback in every process the tests start."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TABLE1 = ROOT / 'config' / 'paper_table1.yaml'

# Before anything imports rclpy: loopback only, a domain of our own, logs in tmp.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))


@pytest.fixture(scope='session', autouse=True)
def ros_log_dir(tmp_path_factory):
    """Give every node started by the tests a log directory under tmp."""
    path = tmp_path_factory.mktemp('ros_log')
    os.environ['ROS_LOG_DIR'] = str(path)
    return path


@pytest.fixture
def table1():
    """Load the paper's Table 1 as a validated model."""
    from bumper_mdp.core.model import load_model
    return load_model(TABLE1)


@pytest.fixture(scope='module')
def ros_node():
    """Give the test its own rclpy node (one context per test module)."""
    import rclpy
    rclpy.init()
    node = rclpy.create_node(f'test_probe_{os.getpid()}')
    yield node
    node.destroy_node()
    rclpy.try_shutdown()


@pytest.fixture
def nodes():
    """Start NodeProcess objects through this; all are stopped after the test."""
    from ros_harness import NodeProcess
    started = []

    def start(*args, **kwargs):
        p = NodeProcess(*args, **kwargs)
        started.append(p)
        return p
    yield start
    for p in started:
        p.stop()
