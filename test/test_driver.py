"""The driving half of the executor and the operators, run in-process on a made-up clock."""

import math
from types import SimpleNamespace

from rclpy.duration import Duration

from bumper_mdp.nodes.policy_executor import PolicyExecutor
from conftest import held_turn


def executor(make_node, clock):
    ex = make_node(PolicyExecutor, initial_strategy=['back_turn_left', 'back_turn_left'],
                   backup_duration=0.3, turn_rate=4.0)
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
    ex = make_node(PolicyExecutor, initial_strategy=['back_turn_left', 'back_turn_left'])
    sent = []
    ex.cmd_pub.publish = sent.append
    ex.start_manoeuvre(0, 0)
    assert ex.active is not None
    ex.on_clock_jump(SimpleNamespace(delta=Duration(seconds=5.0)))  # forward: nothing
    assert ex.active is not None and len(sent) == 1
    ex.on_clock_jump(SimpleNamespace(delta=Duration(seconds=-97.0)))
    assert ex.active is None and (sent[-1].linear.x, sent[-1].angular.z) == (0.0, 0.0)
