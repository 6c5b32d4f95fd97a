"""Shared fixtures; DDS stays on loopback in every process the tests start."""

import os
from pathlib import Path
import signal
import warnings

import pytest

from bumper_mdp.robot.reactions import DEFAULT_DECISIONS, DEFAULT_STATES

ROOT = Path(__file__).resolve().parent.parent
#: The shipped state and decision names, as ``(states, decisions)``.
NAMES = (DEFAULT_STATES, DEFAULT_DECISIONS)
TABLE1 = ROOT / 'config' / 'paper_table1.yaml'
#: Table 1 with its decisions' rows swapped (the optimum flips to (2,1)): a changed world.
TABLE1_SWAPPED = ROOT / 'config' / 'paper_table1_swapped.yaml'


class Said:
    """A log for the ROS-free learner that keeps what it was told."""

    def __init__(self):
        self.lines = []

    def info(self, message):
        self.lines.append(('info', message))

    def warn(self, message):
        self.lines.append(('warn', message))


def worker_domain(inherited, worker):
    """Return the ROS domain of xdist worker ``worker`` ('gw1') from the inherited one."""
    return str(1 + (int(inherited) - 1 + int(worker.lstrip('gw'))) % 101)


# Before anything imports rclpy: loopback only, a domain of our own (0-101 are the
# ids whose ports are safe on Linux; 0 is everyone's default), logs in tmp. Under
# pytest-xdist the workers inherit the domain the controller chose (or the user's),
# and worker N talks on the Nth domain after it, so no two tests hear each other.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 101))
if 'PYTEST_XDIST_WORKER' in os.environ:  # pytest -n: each worker the next domain on
    os.environ['ROS_DOMAIN_ID'] = worker_domain(os.environ['ROS_DOMAIN_ID'],
                                                os.environ['PYTEST_XDIST_WORKER'])


def held_turn(commands):
    """
    Return the turn (rad) a base makes of ``(time s, linear, angular)`` commands.

    As a base does it: each command holds until the next one (a zero-order hold).
    """
    return sum(w * (t2 - t1) for (t1, _, w), (t2, _, _) in zip(commands, commands[1:]))


@pytest.fixture
def new_world(monkeypatch):
    """
    Register a world kind of the tests' own, as a new world's one registry line does.

    ``arena``: the kinematic room world in the corridor by default. Returns its name.
    """
    from bumper_mdp.sim import worlds
    room = worlds.WORLDS['room']
    monkeypatch.setitem(worlds.WORLDS, 'arena', worlds.WorldKind(
        'arena', 'room_file', 'rooms/corridor.yaml', room.load, room.check_drift,
        room.build, room.decisions, scans=True))
    return 'arena'


@pytest.fixture(scope='session', autouse=True)
def ros_log_dir(tmp_path_factory):
    """Give every node started by the tests a log directory under tmp."""
    path = tmp_path_factory.mktemp('ros_log')
    os.environ['ROS_LOG_DIR'] = str(path)
    return path


@pytest.fixture
def table1():
    """Load the paper's Table 1 as a validated model."""
    from bumper_mdp.mdp.model import load_model
    return load_model(TABLE1)


@pytest.fixture
def table1_swapped():
    """Load Table 1 with its decisions swapped, the shipped drift model."""
    from bumper_mdp.mdp.model import load_model
    return load_model(TABLE1_SWAPPED)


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
def nodes(ros_log_dir):
    """
    Start node processes, e.g. ``start('learner', {'prior': 2.0}, remaps=...)``.

    Each is a :class:`bumper_mdp.app.processes.NodeProcess` (the installed executable,
    its own process group, logs under the test's ROS_LOG_DIR); all are stopped with
    SIGINT after the test.
    """
    from bumper_mdp.app.processes import NodeProcess, stop_processes
    started = []

    def start(name, params=None, **kwargs):
        kwargs.setdefault('cwd', ROOT)
        p = NodeProcess(name, ros_log_dir, params=params, **kwargs)
        started.append(p)
        return p
    yield start
    running = [p for p in started if p.alive()]
    stop_processes([p.proc for p in running])  # all at once, as ros2 launch stops them
    for p in running:
        if p.proc.returncode == -signal.SIGKILL:  # it ignored SIGINT for 10 s: say so
            warnings.warn(f'{p.name} needed SIGKILL to stop; its last output: '
                          f'{p.output()[-1500:]}')
    for p in started:
        p.close()


@pytest.fixture
def make_node():
    """
    Build real rclpy nodes in this process, each with its parameters and namespace.

    ``make(Learner, checkpoint='x.json')``: the node class gets its own context (so
    nothing leaks between tests) and a unique namespace (so it talks to no one).
    """
    import rclpy
    from rclpy.parameter import Parameter
    context = rclpy.Context()
    rclpy.init(context=context)
    made = []

    def make(node_class, **params):
        node = node_class(context=context, namespace=f'/inproc{os.getpid()}_{len(made)}',
                          parameter_overrides=[Parameter(k, value=v)
                                               for k, v in params.items()])
        made.append(node)
        return node
    yield make
    for node in made:
        node.destroy_node()
    context.try_shutdown()
