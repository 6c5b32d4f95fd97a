"""
Operator take-over over DDS: cmd_vel_mux between the executor and an operator.

Real nodes: the executor (cruising at 0.1 m/s) and a scripted operator (0.3 m/s)
both drive their own topics all along; the mux alone publishes the base's
``cmd_vel``. The operator takes over when it starts publishing and hands back by
falling silent (its ``enabled``), as a person does with a teleop.
"""

import time

from geometry_msgs.msg import Twist
import pytest
from std_msgs.msg import Bool, String

from bumper_mdp.nodes.common import LATCHED_QOS
from ros_harness import set_parameter, spin_for, spin_until

pytestmark = pytest.mark.ros

NS = 'takeover'


def test_the_operator_takes_over_and_hands_back_never_two_at_once(ros_node, nodes):
    cmds, sources = [], []
    ros_node.create_subscription(Twist, f'/{NS}/cmd_vel', lambda m: cmds.append(
        (time.monotonic(), round(m.linear.x, 3))), 50)
    ros_node.create_subscription(String, f'/{NS}/cmd_vel_source',
                                 lambda m: sources.append(m.data), LATCHED_QOS)
    pause = ros_node.create_publisher(Bool, f'/{NS}/pause_executor', 10)
    nodes('cmd_vel_mux', remaps={'__ns': f'/{NS}', 'cmd_vel_out': 'cmd_vel'})
    # no base here, so no odometry: timed drivers (closed ones would stand still)
    nodes('policy_executor', {'forward_speed': 0.1, 'reaction_control': 'timed'},
          remaps={'__ns': f'/{NS}', 'cmd_vel': 'executor_cmd_vel'})
    nodes('scripted_operator', {'forward_speed': 0.3, 'enabled': False,
                                'reaction_control': 'timed'},
          remaps={'__ns': f'/{NS}', 'cmd_vel': 'teleop_cmd_vel'})

    def drives(speed, timeout=15.0):
        t = time.monotonic()
        assert spin_until(ros_node, lambda: any(c[1] == speed for c in cmds if c[0] > t),
                          timeout), (speed, cmds[-5:])
        return next(c[0] for c in cmds if c[0] > t and c[1] == speed)

    drives(0.1)
    assert spin_until(ros_node, lambda: bool(sources) and sources[-1] == 'executor', 2.0)

    def publishers():  # a node's name arrives in discovery after its endpoints
        names = [i.node_name for i in ros_node.get_publishers_info_by_topic(f'/{NS}/cmd_vel')]
        return None if '_NODE_NAME_UNKNOWN_' in names else names
    assert spin_until(ros_node, publishers, 5.0)
    assert publishers() == ['cmd_vel_mux']
    fqn = f'/{NS}/scripted_operator'
    assert set_parameter(ros_node, fqn, 'enabled', True).successful
    took = drives(0.3, 5.0)
    spin_for(ros_node, 1.0)
    assert sources[-1] == 'teleop'
    assert {c[1] for c in cmds if c[0] > took} == {0.3}  # the executor never got through
    assert set_parameter(ros_node, fqn, 'enabled', False).successful
    released = time.monotonic()
    back = drives(0.1, 5.0)
    assert 0.3 < back - released < 2.0  # the teleop's timeout (0.5 s), then the executor
    assert spin_until(ros_node, lambda: bool(sources) and sources[-1] == 'executor', 2.0)
    # the pause lock stops the executor; the base gets one zero, then nothing
    pause.publish(Bool(data=True))
    assert spin_until(ros_node, lambda: bool(sources) and sources[-1] == '', 5.0)
    spin_for(ros_node, 0.5)
    stopped = [c for c in cmds if c[0] > back]
    assert stopped and stopped[-1][1] == 0.0
    n = len(cmds)
    spin_for(ros_node, 0.5)
    assert len(cmds) == n
