"""base_sim over DDS, with the executor driving it on simulated time."""

import math

from nav_msgs.msg import Odometry
import pytest
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64, Header
from std_srvs.srv import Trigger

from bumper_mdp.nodes.common import EVENTS_QOS
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros


class Watch:
    def __init__(self, node, ns):
        self.node, self.bumps, self.odom, self.coverage, self.clock = node, [], [], [], []
        node.create_subscription(Header, f'/{ns}/bumper', self.bumps.append, EVENTS_QOS)
        node.create_subscription(Odometry, f'/{ns}/odom', self.odom.append, 10)
        node.create_subscription(Float64, f'/{ns}/coverage',
                                 lambda m: self.coverage.append(m.data), 10)
        node.create_subscription(Clock, '/clock', self.clock.append, 10)


def test_room_world_bumps_covers_and_stops_without_commands(ros_node, nodes):
    w = Watch(ros_node, 'room')
    sim = nodes('base_sim', {'publish_clock': True, 'real_time_factor': 10.0, 'seed': 3},
                remaps={'__ns': '/room'})
    ex = nodes('policy_executor', {'use_sim_time': True}, remaps={'__ns': '/room'})
    assert spin_until(ros_node, lambda: len(w.bumps) >= 3, 30), sim.output() + ex.output()
    assert {b.frame_id for b in w.bumps} <= {'left_bumper', 'right_bumper'}
    stamps = [b.stamp.sec + b.stamp.nanosec * 1e-9 for b in w.bumps]
    assert stamps == sorted(stamps) and stamps[0] > 0.0  # stamped with sim time
    for o in w.odom:  # never through a wall of the 4 m square
        p = o.pose.pose.position
        assert 0.17 - 1e-6 <= p.x <= 4 - 0.17 + 1e-6 and 0.17 - 1e-6 <= p.y <= 4 - 0.17 + 1e-6
    assert w.coverage[-1] > w.coverage[0] > 0.0
    ex.stop()
    spin_for(ros_node, 1.0)  # > cmd_vel_timeout of sim time at 10x
    n = len(w.odom)
    spin_for(ros_node, 0.5)
    still = w.odom[n:]
    assert still and all(o.twist.twist.linear.x == 0.0 for o in still)
    assert len({(o.pose.pose.position.x, o.pose.pose.position.y) for o in still}) == 1


def test_markov_world_and_reset(ros_node, nodes):
    w = Watch(ros_node, 'markov')
    nodes('base_sim', {'world': 'markov', 'seed': 5}, remaps={'__ns': '/markov'})
    nodes('policy_executor', {'backup_duration': 0.2, 'turn_rate': 6.0},
          remaps={'__ns': '/markov'})
    assert spin_until(ros_node, lambda: len(w.bumps) >= 4, 30)
    assert {b.frame_id for b in w.bumps} <= {'left_bumper', 'right_bumper'}
    far = max(math.hypot(o.pose.pose.position.x, o.pose.pose.position.y) for o in w.odom)
    assert far > 20.0  # payoffs of 23..93 units show up as metres of travel
    client = ros_node.create_client(Trigger, '/markov/base_sim/reset')
    assert client.wait_for_service(timeout_sec=5)
    future = client.call_async(Trigger.Request())
    assert spin_until(ros_node, future.done, 5)
    assert future.result().success and 'seed 5' in future.result().message
    n = len(w.odom)
    assert spin_until(ros_node, lambda: len(w.odom) > n + 2, 5)
    p = w.odom[n + 1].pose.pose.position
    assert math.hypot(p.x, p.y) < 1.0  # back at the start


def test_bumper_still_pressed_is_announced_again(ros_node, nodes):
    from geometry_msgs.msg import Twist
    w = Watch(ros_node, 'press')
    pub = ros_node.create_publisher(Twist, '/press/cmd_vel', 10)
    nodes('base_sim', {'world': 'markov', 'bump_repeat': 0.5}, remaps={'__ns': '/press'})
    forward = Twist()
    forward.linear.x = 0.3

    def push():
        pub.publish(forward)
        return len(w.bumps) >= 3
    assert spin_until(ros_node, push, 20)  # nobody reacts: it keeps pushing
    assert len({b.frame_id for b in w.bumps}) == 1
    stamps = [b.stamp.sec + b.stamp.nanosec * 1e-9 for b in w.bumps]
    assert all(b - a >= 0.5 - 1e-6 for a, b in zip(stamps, stamps[1:]))


def test_stamped_cmd_vel_and_room_markers(ros_node, nodes):
    from geometry_msgs.msg import TwistStamped
    from visualization_msgs.msg import MarkerArray
    from bumper_mdp.nodes.common import LATCHED_QOS
    w = Watch(ros_node, 'stamped')
    stamped, markers = [], []
    ros_node.create_subscription(TwistStamped, '/stamped/cmd_vel', stamped.append, 10)
    ros_node.create_subscription(MarkerArray, '/stamped/markers', markers.append, LATCHED_QOS)
    nodes('base_sim', {'enable_stamped_cmd_vel': True}, remaps={'__ns': '/stamped'})
    nodes('policy_executor', {'enable_stamped_cmd_vel': True}, remaps={'__ns': '/stamped'})
    assert spin_until(ros_node, lambda: len(w.odom) > 10 and stamped and markers, 20)
    first = w.odom[0].pose.pose.position
    assert spin_until(ros_node, lambda: math.hypot(
        w.odom[-1].pose.pose.position.x - first.x,
        w.odom[-1].pose.pose.position.y - first.y) > 0.1, 10)  # it drives on stamped
    assert stamped[-1].header.frame_id == 'base_link' and stamped[-1].twist.linear.x > 0
    walls = [m for m in markers[-1].markers if m.ns == 'room'][0]
    assert len(walls.points) == 8  # the square's four walls as a LINE_LIST
    assert {(p.x, p.y) for p in walls.points} == {(0, 0), (4, 0), (4, 4), (0, 4)}
    assert any(m.ns == 'path' for m in markers[-1].markers)


def test_lockstep_steps_once_per_command_and_steps_anyway_after_its_timeout(ros_node, nodes):
    from geometry_msgs.msg import Twist
    w = Watch(ros_node, 'lockstep')
    pub = ros_node.create_publisher(Twist, '/lockstep/cmd_vel', 10)
    sim = nodes('base_sim', {'world': 'markov', 'publish_clock': True, 'time_step': 0.05,
                             'real_time_factor': 10000.0, 'lockstep': True,
                             'lockstep_timeout': 0.5}, remaps={'__ns': '/lockstep'})
    assert spin_until(ros_node, lambda: len(w.clock) >= 1 and
                      pub.get_subscription_count() >= 1, 20), sim.output()
    spin_for(ros_node, 2.0)  # nobody commands: one step per lockstep_timeout
    idle = len(w.clock)
    assert 2 <= idle <= 7, idle  # free-running at 10000x it would be ~400,000
    cmd = Twist()
    cmd.linear.x = 0.2
    for _ in range(40):  # a controller answering each tick
        pub.publish(cmd)
        spin_for(ros_node, 0.02)
    spin_for(ros_node, 0.4)  # the last clock, late on a busy machine (< lockstep_timeout)
    stepped = len(w.clock) - idle
    assert 40 <= stepped <= 44, stepped  # one step per command (+ a timeout or two)
    t = [c.clock.sec + c.clock.nanosec * 1e-9 for c in w.clock]
    assert all(b - a == pytest.approx(0.05) for a, b in zip(t, t[1:]))


def test_a_paused_world_and_its_clock_stand_still_until_it_is_started(ros_node, nodes):
    """What a run does to start simulated time only once every node is connected."""
    from geometry_msgs.msg import Twist
    from ros_harness import set_parameter
    w = Watch(ros_node, 'paused')
    pub = ros_node.create_publisher(Twist, '/paused/cmd_vel', 10)
    sim = nodes('base_sim', {'publish_clock': True, 'time_step': 0.05, 'paused': True,
                             'real_time_factor': 100.0, 'lockstep': True,
                             'lockstep_timeout': 0.05}, remaps={'__ns': '/paused'})
    assert spin_until(ros_node, lambda: pub.get_subscription_count() >= 1, 20), sim.output()
    cmd = Twist()
    cmd.linear.x = 0.2
    for _ in range(20):  # commands while paused move nothing
        pub.publish(cmd)
        spin_for(ros_node, 0.05)
    assert w.clock == [] and all(o.pose.pose.position.x == w.odom[0].pose.pose.position.x
                                 for o in w.odom), sim.output()
    assert set_parameter(ros_node, '/paused/base_sim', 'paused', False).successful
    assert spin_until(ros_node, lambda: len(w.clock) >= 5, 10), sim.output()
    t = [c.clock.sec + c.clock.nanosec * 1e-9 for c in w.clock]
    assert t[0] == pytest.approx(0.05)  # from where it stood: no time made up for


def test_markers_at_most_once_per_wall_second_whatever_the_speed_up(ros_node, nodes):
    from visualization_msgs.msg import MarkerArray
    from bumper_mdp.nodes.common import LATCHED_QOS
    markers = []
    ros_node.create_subscription(MarkerArray, '/fast/markers', markers.append, LATCHED_QOS)
    w = Watch(ros_node, 'fast')
    nodes('base_sim', {'publish_clock': True, 'real_time_factor': 100.0, 'time_step': 0.05},
          remaps={'__ns': '/fast'})
    assert spin_until(ros_node, lambda: markers, 20)
    n, t0 = len(markers), len(w.clock)
    spin_for(ros_node, 3.0)
    simulated = (len(w.clock) - t0) * 0.05
    # 100x is more than a busy machine gives; markers once per simulated second would
    # still be more than the 4 that 3 wall seconds allow
    assert simulated > 6.0
    assert 1 <= len(markers) - n <= 4


def drive_segments(node, ns, segments, promise):
    """
    Drive a lock-stepped base_sim in ``ns`` through ``(v, w, seconds)`` segments.

    As the drivers do: at each tick, the segment's command (and, with ``promise``,
    first the promise that it holds to the segment's end), until its end or,
    cruising, the contact. Returns the last odometry, how many /clock messages the
    segments took, and the subscriptions and publishers used.
    """
    from geometry_msgs.msg import Twist, TwistStamped
    from rclpy.time import Time
    clock, odom = [], []
    node.create_subscription(Clock, f'/{ns}/clock', clock.append, 100)
    node.create_subscription(Odometry, f'/{ns}/odom', odom.append, 100)
    cmd_pub = node.create_publisher(Twist, f'/{ns}/cmd_vel', 10)
    promise_pub = node.create_publisher(TwistStamped, f'/{ns}/cmd_vel_horizon', 10)
    assert spin_until(node, lambda: clock and cmd_pub.get_subscription_count() and
                      promise_pub.get_subscription_count(), 20)
    ticks0 = len(clock)

    def now_ns():
        return Time.from_msg(clock[-1].clock).nanoseconds
    for v, w, seconds in segments:
        until = now_ns() + int(seconds * 1e9)
        twist = Twist()
        twist.linear.x, twist.angular.z = v, w
        while now_ns() < until:
            n = len(clock)
            if promise:
                msg = TwistStamped(twist=twist)
                msg.header.stamp = Time(nanoseconds=until).to_msg()
                promise_pub.publish(msg)
            cmd_pub.publish(twist)
            assert spin_until(node, lambda: len(clock) > n and odom and
                              odom[-1].header.stamp == clock[-1].clock, 10)
            if v > 0.0 and odom[-1].twist.twist.linear.x == 0.0:
                break  # against the wall: the contact ends the segment
    t_end = clock[-1].clock
    assert spin_until(node, lambda: odom and odom[-1].header.stamp == t_end, 10)
    return odom[-1], len(clock) - ticks0, (clock, cmd_pub, promise_pub)


def test_a_promised_horizon_is_one_step_with_the_fixed_ticks_physics(ros_node, nodes):
    """Back up, turn, cruise into the wall: tick by tick, or one step per segment."""
    from geometry_msgs.msg import Twist, TwistStamped
    from rclpy.time import Time
    segments = [(-0.2, 0.0, 0.5), (0.0, 2.0, 0.8), (0.25, 0.0, 12.0)]
    ends = {}
    for ns, promise in (('ticks', False), ('promised', True)):
        nodes('base_sim', {'publish_clock': True, 'time_step': 0.05, 'seed': 2,
                           'odom_rate': 1000.0, 'real_time_factor': 1000.0,
                           'lockstep': True, 'lockstep_timeout': 5.0},
              remaps={'__ns': f'/{ns}', '/clock': f'/{ns}/clock'})
        ends[ns] = drive_segments(ros_node, ns, segments, promise)
    (fixed, fixed_ticks, _), (long, long_ticks, io) = ends['ticks'], ends['promised']
    assert fixed.header.stamp == long.header.stamp  # the same time steps were taken
    a, b = fixed.pose.pose, long.pose.pose
    assert (a.position.x, a.position.y, a.orientation.z, a.orientation.w) == \
        pytest.approx((b.position.x, b.position.y, b.orientation.z, b.orientation.w),
                      abs=1e-9)
    assert fixed_ticks > 150  # cruising into the wall: the contact ends the segment
    assert long_ticks <= 2 * len(segments), long_ticks  # one step per segment (and contact)
    # Against the wall, a cruise promised before the bump was heard is one tick only:
    # the reaction comes with the next command, not a second later.
    clock, cmd_pub, promise_pub = io
    t0, n = Time.from_msg(clock[-1].clock).nanoseconds, len(clock)
    cruise = Twist()
    cruise.linear.x = 0.25
    late = TwistStamped(twist=cruise)
    late.header.stamp = Time(nanoseconds=t0 + 10**9).to_msg()
    promise_pub.publish(late)
    cmd_pub.publish(cruise)
    assert spin_until(ros_node, lambda: len(clock) > n, 10)
    spin_for(ros_node, 0.3)
    assert [Time.from_msg(c.clock).nanoseconds - t0 for c in clock[n:]] == [50_000_000]
