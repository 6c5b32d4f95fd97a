"""The driving half of the executor and the operators, run in-process on a made-up clock."""

import math
from types import SimpleNamespace

import pytest
from rclpy.duration import Duration

from bumper_mdp.nodes.policy_executor import PolicyExecutor
from conftest import held_turn


def executor(make_node, clock):
    ex = make_node(PolicyExecutor, initial_strategy=['back_turn_left', 'back_turn_left'],
                   backup_duration=0.3, turn_rate=4.0, reaction_control='timed')
    ex.now = lambda: clock[0]
    sent = []  # (clock s, linear, angular)
    ex.cmd_pub.publish = lambda m: sent.append((clock[0], m.linear.x, m.angular.z))
    return ex, sent


def run(ex, sent, clock, ticks):
    """Bump at 0, then the control timer at ``ticks``; return the turn the base made."""
    clock[0] = 0.0
    ex.start_manoeuvre(0, 0)
    for t in ticks:
        clock[0] = t
        ex.on_timer()
    return held_turn(sent)


def test_a_late_control_tick_leaves_the_turn_whole(make_node):
    """A stall as the back-up ended once cut a 90 degree turn to 22 on a busy machine."""
    clock = [0.0]
    ex, sent = executor(make_node, clock)
    on_time = run(ex, sent, clock, [0.05 * n for n in range(1, 30)])
    assert on_time == math.pi / 2 or abs(on_time - math.pi / 2) <= 0.05 * 4.0
    ex, sent = executor(make_node, clock)
    stalled = run(ex, sent, clock, [0.05 * n for n in range(1, 6)]
                  + [0.65 + 0.05 * n for n in range(25)])
    assert sent[6][1:] == (0.0, 4.0)  # the turn starts at the late tick, 0.65 s
    assert math.pi / 2 <= stalled <= math.pi / 2 + 0.05 * 4.0 + 1e-9
    assert sent[-1][1:] == (0.25, 0.0)  # and then cruises


def test_a_driver_whose_clock_jumps_back_cancels_its_manoeuvre_and_stops(make_node):
    ex = make_node(PolicyExecutor, initial_strategy=['back_turn_left', 'back_turn_left'],
                   reaction_control='timed')
    sent = []
    ex.cmd_pub.publish = sent.append
    ex.start_manoeuvre(0, 0)
    assert ex.active is not None
    ex.on_clock_jump(SimpleNamespace(delta=Duration(seconds=5.0)))  # forward: nothing
    assert ex.active is not None and len(sent) == 1
    ex.on_clock_jump(SimpleNamespace(delta=Duration(seconds=-97.0)))
    assert ex.active is None and (sent[-1].linear.x, sent[-1].angular.z) == (0.0, 0.0)


def odometry(t, theta=0.0, x=0.0, w=0.0):
    """Return an odometry message stamped ``t`` s on the made-up clock."""
    from nav_msgs.msg import Odometry
    from bumper_mdp.nodes.messages import set_yaw
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round((t % 1) * 1e9))
    msg.pose.pose.position.x = x
    set_yaw(msg.pose.pose.orientation, theta)
    msg.twist.twist.angular.z = w
    return msg


def closed_executor(make_node, clock):
    ex = make_node(PolicyExecutor, initial_strategy=['back_turn_left', 'back_turn_left'],
                   backup_duration=0.0, turn_rate=2.0)
    ex.now = lambda: clock[0]
    sent, results = [], []
    ex.cmd_pub.publish = lambda m: sent.append((clock[0], m.linear.x, m.angular.z))
    ex.result_pub.publish = lambda m: results.append(list(m.data))
    return ex, sent, results


def test_a_closed_loop_executor_turns_until_its_odometry_says_so_and_reports_it(make_node):
    """Its base turns at half the rate commanded: the turn still ends at the angle."""
    clock = [0.0]
    ex, sent, results = closed_executor(make_node, clock)
    theta = 0.0
    ex.on_odom(odometry(0.0))
    ex.start_manoeuvre(0, 0)
    for n in range(1, 200):
        clock[0] = 0.05 * n
        w = sent[-1][2]
        theta += 0.5 * w * 0.05  # the slow base
        ex.on_odom(odometry(clock[0], theta, w=0.5 * w))
        ex.on_timer()
        if results:
            break
    assert abs(theta - math.pi / 2) <= math.radians(2)
    (state, decision, commanded, measured, backed, duration, ending) = results[0]
    assert (state, decision, ending) == (0, 0, 0)
    assert commanded == pytest.approx(math.pi / 2) and measured == pytest.approx(theta)
    assert duration > 1.4  # twice the nominal 0.79 s: it waited for the slow base
    assert sent[-1][1:] == (0.25, 0.0)  # then cruises


def test_without_odometry_a_closed_loop_executor_stands_still_and_says_so(make_node):
    clock = [0.0]
    ex, sent, results = closed_executor(make_node, clock)
    said = []
    ex.get_logger().warn = said.append
    for n in range(1, 5):
        clock[0] = 0.05 * n
        ex.on_timer()
    assert all(cmd[1:] == (0.0, 0.0) for cmd in sent) and len(sent) == 4
    assert len(said) == 1 and 'no odometry' in said[0]
    ex.start_manoeuvre(0, 0)  # a bump: no manoeuvre without odometry
    assert ex.active is None and sent[-1][1:] == (0.0, 0.0)
    ex.on_odom(odometry(clock[0]))
    ex.on_timer()
    assert sent[-1][1:] == (0.25, 0.0)  # odometry is back: it cruises
    ex.start_manoeuvre(0, 0)
    for n in range(5, 20):  # the odometry stops mid-turn
        clock[0] = 0.05 * n
        ex.on_timer()
    assert ex.active is None and sent[-1][1:] == (0.0, 0.0)
    assert results and results[-1][6] == 2  # ended: odometry lost


def test_a_new_bump_ends_the_running_manoeuvre_and_is_reacted_to(make_node):
    from std_msgs.msg import Header
    clock = [0.0]
    ex, sent, results = closed_executor(make_node, clock)
    ex.on_odom(odometry(0.0))
    ex.on_bump(Header(frame_id='left_bumper'))
    first = ex.active
    clock[0] = 0.1
    ex.on_odom(odometry(0.1, 0.2))
    ex.on_bump(Header(frame_id='right_bumper'))
    assert ex.active is not first and ex.active.state == 1
    assert first.run.ended == 'cut' and first in ex.settling


def test_with_a_context_the_executor_reacts_to_the_zone_and_the_leg_before_it(make_node):
    """short_leg: 'turn away by 90 after a short leg, turn around after a long one'."""
    from std_msgs.msg import Header
    clock = [0.0]
    ex = make_node(PolicyExecutor, context='short_leg', reaction_control='timed',
                   initial_strategy=['back_turn_right', 'back_turn_left',
                                     'back_turn_left', 'back_turn_right'])
    ex.now = lambda: clock[0]
    assert ex.states == ('left_bumper|short', 'left_bumper|long',
                         'right_bumper|short', 'right_bumper|long')
    states = []
    ex.start_manoeuvre = lambda i, k: states.append((ex.states[i], ex.decisions[k]))
    x = 0.0
    for zone, leg in (('left_bumper', 0.0), ('left_bumper', 3.0), ('right_bumper', 0.5),
                      ('right_bumper', 2.5), ('left_bumper', 1.0)):
        for _ in range(10):  # forward along x, as odometry
            x += leg / 10
            clock[0] += 0.05
            ex.on_odom(odometry(clock[0], x=x))
        ex.on_bump(Header(frame_id=zone))
    assert states == [('left_bumper|long', 'back_turn_left'),  # no leg before: long
                      ('left_bumper|long', 'back_turn_left'),
                      ('right_bumper|short', 'back_turn_left'),
                      ('right_bumper|long', 'back_turn_right'),
                      ('left_bumper|short', 'back_turn_right')]
    with pytest.raises(Exception, match='left_bumper.short'):
        ex.on_bump(Header(frame_id='left_bumper|short'))  # a bump names its zone
