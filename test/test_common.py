"""What the nodes share: a parameter spec declared on a real rclpy node."""

from dataclasses import dataclass

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter

from bumper_mdp.nodes.common import declare_params, declare_settings, Param

SPEC = (Param('speed', 0.25, 'cruise speed (m/s)', writable=True, float_range=(0.0, 2.0)),
        Param('frame', 'odom', 'odometry frame'),
        Param('mode', 'a', 'a mode', writable=True, choices=('a', 'b')),
        Param('topics.teleop.count', 3, 'a count', int_range=(1, 10)))


@dataclass
class SpecSettings:
    speed: float
    frame: str
    mode: str
    topics_teleop_count: int
    fixed: bool = True  # a setting of this kind of node, with no parameter


class Spec(Node):
    def __init__(self, **kwargs):
        super().__init__('spec', **kwargs)
        self.modes = []
        self.settings = declare_settings(self, SpecSettings, SPEC, apply=lambda name: (
            self.seen if name == 'mode' else None))

    def seen(self, mode):
        self.modes.append((mode, self.settings.mode))  # the new one, and the one before


def test_a_spec_declares_its_parameters_as_a_typed_record_a_set_updates(make_node):
    node = make_node(Spec, speed=0.5)
    s = node.settings
    assert (s.speed, s.frame, s.mode, s.topics_teleop_count, s.fixed) == (
        0.5, 'odom', 'a', 3, True)
    d = node.describe_parameter('speed')
    assert d.description == 'cruise speed (m/s)' and not d.read_only
    assert d.floating_point_range[0].to_value == 2.0
    assert node.describe_parameter('frame').read_only
    assert node.describe_parameter('topics.teleop.count').integer_range[0].to_value == 10
    assert node.set_parameters([Parameter('speed', value=1.5)])[0].successful
    assert node.settings.speed == 1.5  # a writable one: its field follows
    assert node.set_parameters([Parameter('mode', value='b')])[0].successful
    assert node.modes == [('b', 'a')] and node.settings.mode == 'b'  # its setter first
    result = node.set_parameters([Parameter('mode', value='c')])[0]
    assert not result.successful and 'mode' in result.reason and node.settings.mode == 'b'
    assert not node.set_parameters([Parameter('frame', value='map')])[0].successful
    assert node.settings.frame == 'odom'


def test_settings_and_parameters_that_differ_are_refused_at_declaration(make_node):
    @dataclass
    class Short:
        speed: float

    class Bad(Node):
        def __init__(self, **kwargs):
            super().__init__('bad', **kwargs)
            declare_settings(self, Short, SPEC)
    with pytest.raises(TypeError, match=r"Short: fields and parameters differ: \['frame'"):
        make_node(Bad)


def test_plain_values_by_name_for_a_node_that_keeps_none(make_node):
    class Plain(Node):
        def __init__(self, **kwargs):
            super().__init__('plain', **kwargs)
            self.values = declare_params(self, SPEC[1:2] + SPEC[3:])
    assert make_node(Plain).values == {'frame': 'odom', 'topics.teleop.count': 3}


def test_a_writable_parameter_without_a_setter_is_refused_at_declaration(
        make_node):
    class Bad(Node):
        def __init__(self, **kwargs):
            super().__init__('bad', **kwargs)
            declare_params(self, (Param('x', 1.0, 'x', writable=True),))
    with pytest.raises(TypeError, match='x: a writable parameter needs apply'):
        make_node(Bad)


def run_node_script(script, log_dir):
    """Run ``script`` in a Python process of its own; fail if it has not ended in 20 s."""
    import os
    import subprocess
    import sys
    try:
        return subprocess.run([sys.executable, '-c', script], timeout=20, text=True,
                              env=dict(os.environ, ROS_LOG_DIR=str(log_dir)),
                              capture_output=True)
    except subprocess.TimeoutExpired:
        pytest.fail('the node kept spinning after its context was shut down')


#: A node whose context is shut down the way rclpy's signal thread does it on Ctrl-C:
#: in C, after its guard condition woke the executor, and without waking it again.
LATE_SHUTDOWN = '''
import sys, threading
import rclpy
from rclpy.node import Node
from bumper_mdp.nodes.common import run

class Quiet(Node):
    def __init__(self):
        super().__init__('quiet')  # no timer, no subscription: nothing else wakes it
        context = self.context
        threading.Timer(1.0, lambda: context.handle.shutdown()).start()

sys.exit(run(Quiet))
'''


def test_a_node_stops_when_its_context_is_shut_down_behind_the_executors_back(tmp_path):
    """
    On a busy machine Ctrl-C can shut the context down after the executor has woken.

    rclpy's signal thread wakes the executors, then shuts the contexts down; an
    executor that looked before the shutdown waits again, for ever if nothing else
    comes (a teleop_recorder once needed SIGKILL after its inputs had stopped).
    """
    out = run_node_script(LATE_SHUTDOWN, tmp_path)
    assert out.returncode == 0, out.stderr
    assert '[quiet] stopped cleanly' in out.stdout


#: A node whose start is cut short by Ctrl-C: the context goes while it is being built.
EARLY_SHUTDOWN = '''
import sys
from std_msgs.msg import String
from rclpy.node import Node
from bumper_mdp.nodes.common import run

class Slow(Node):
    def __init__(self):
        super().__init__('slow')  # already in the graph: a test may signal it now
        self.context.handle.shutdown()
        self.create_publisher(String, 'late', 10)

sys.argv[0] = 'slow'  # as an installed executable is named
sys.exit(run(Slow))
'''


def test_a_node_stopped_while_it_starts_says_so_and_exits_cleanly(tmp_path):
    """A node is in the graph before its constructor ends; Ctrl-C then left no word."""
    out = run_node_script(EARLY_SHUTDOWN, tmp_path)
    assert out.returncode == 0, out.stderr
    assert '[slow] stopped while starting' in out.stdout, (out.stdout, out.stderr)
    assert 'Traceback' not in out.stderr
