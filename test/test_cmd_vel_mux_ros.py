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
from ros_harness import set_parameter, spin_for, spin_until, wait_subscribed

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


def test_a_dead_executor_s_promise_keeps_nothing_moving_and_promises_select_nothing(
        ros_node, nodes):
    """
    On the wall clock, as on a robot: the executor promised 10 s ahead, then died.

    The mux once kept such a driver selected to the end of its promise (the stop went
    out after 10.55 s), and let a teleop that sent only promises take over.
    """
    from geometry_msgs.msg import TwistStamped
    from rclpy.time import Time
    from std_msgs.msg import Header
    from bumper_mdp.nodes.common import EVENTS_QOS, STREAM_QOS
    ns = '/deadmux'
    out, heard, sources = [], [], []
    ros_node.create_subscription(Twist, f'{ns}/cmd_vel', lambda m: out.append(
        (time.monotonic(), m.linear.x, m.angular.z)), 100)
    ros_node.create_subscription(Twist, f'{ns}/executor_cmd_vel', lambda m: heard.append(
        (time.monotonic(), m.linear.x, m.angular.z)), 100)
    ros_node.create_subscription(String, f'{ns}/cmd_vel_source',
                                 lambda m: sources.append(m.data), LATCHED_QOS)
    bump = ros_node.create_publisher(Header, f'{ns}/bumper', EVENTS_QOS)
    promise = ros_node.create_publisher(TwistStamped, f'{ns}/teleop_cmd_vel_horizon',
                                        STREAM_QOS)
    teleop = ros_node.create_publisher(Twist, f'{ns}/teleop_cmd_vel', STREAM_QOS)
    nodes('cmd_vel_mux', remaps={'__ns': ns, 'cmd_vel_out': 'cmd_vel'})
    executor = nodes('policy_executor', {'command_horizon': 10.0, 'reaction_control': 'timed',
                                         'initial_strategy': ['back_turn_left',
                                                              'back_turn_left']},
                     remaps={'__ns': ns, 'cmd_vel': 'executor_cmd_vel',
                             'cmd_vel_horizon': 'executor_cmd_vel_horizon'})
    assert spin_until(ros_node, lambda: bool(sources) and sources[-1] == 'executor', 30)

    def ahead(seconds):  # a promise stamped that far ahead on the wall clock
        msg = TwistStamped()
        msg.twist.linear.x = 0.3
        msg.header.stamp = (ros_node.get_clock().now() + rclpy_duration(seconds)).to_msg()
        return msg
    # a teleop that drove 1.5 s ago, then sends only promises: it drives no more
    assert wait_subscribed(ros_node, {f'{ns}/teleop_cmd_vel': ['cmd_vel_mux']},
                           publishers=[teleop, promise, bump])
    teleop.publish(Twist())
    assert spin_until(ros_node, lambda: sources[-1] == 'teleop', 5)
    spin_for(ros_node, 1.5)
    assert sources[-1] == 'executor'
    for _ in range(40):
        promise.publish(ahead(10.0))
        spin_for(ros_node, 0.05)
    assert sources[-1] == 'executor' and sources.count('teleop') == 1
    # the executor cruises, promising each command 10 s ahead, then reacts to a bump
    assert spin_until(ros_node, lambda: any(h[1] > 0 for h in heard), 10)
    bump.publish(Header(stamp=Time().to_msg(), frame_id='left_bumper'))
    assert spin_until(ros_node, lambda: any(h[2] != 0.0 or h[1] < 0 for h in heard), 10)
    spin_for(ros_node, 0.3)  # in the middle of the manoeuvre
    executor.kill()
    killed = time.monotonic()
    last = max(h[0] for h in heard)
    assert spin_until(ros_node, lambda: any(o[0] > killed and o[1:] == (0.0, 0.0)
                                            for o in out), 5), out[-5:]
    stop = next(o[0] for o in out if o[0] > killed and o[1:] == (0.0, 0.0))
    print(f'stop {stop - last:.3f} s after the last command')
    assert stop - last < 0.5 + 0.1  # its timeout, then a check (50 Hz)
    assert spin_until(ros_node, lambda: sources[-1] == '', 2)


def rclpy_duration(seconds):
    from rclpy.duration import Duration
    return Duration(nanoseconds=int(seconds * 1e9))
