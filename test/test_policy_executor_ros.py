"""The policy executor over DDS: reactions, hot swap between manoeuvres, late start."""

import math
import time

from geometry_msgs.msg import TwistStamped
import pytest
from std_msgs.msg import Header, Int32MultiArray

from bumper_mdp.nodes.common import EVENTS_QOS, LATCHED_QOS
from bumper_mdp.nodes.messages import stamp_s, strategy_msg
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros

# stamped commands, so that the probe knows when the executor sent each one; the
# reactions close on the probe's odometry, so what a reaction turned is read off the
# probe's pose (what the base did), not off the commands' times, which a busy machine
# bunches up while the executor makes up for it on the odometry
FAST = {'backup_duration': 0.3, 'backup_speed': 0.2, 'turn_rate': 4.0,
        'control_rate': 50.0, 'enable_stamped_cmd_vel': True}


class Probe:
    """
    Publishes bumps and strategies, records cmd_vel and active_strategy (system clock).

    It is the executor's base too: it integrates the commands it hears into the
    odometry it publishes at 50 Hz, as a robot's base does, so that the executor's
    reactions, closed on that odometry, turn what the commands say.
    """

    def __init__(self, node, ns, bump_qos=EVENTS_QOS):
        from nav_msgs.msg import Odometry
        from bumper_mdp.nodes.common import STREAM_QOS
        self.node = node
        self.cmds, self.active = [], []
        self.pose = [0.0, 0.0, 0.0]   # x, y, heading
        self.twist, self.twist_since = (0.0, 0.0), time.time()
        self.odom_pub = node.create_publisher(Odometry, f'/{ns}/odom', STREAM_QOS)
        self.odom_timer = node.create_timer(0.02, self.publish_odom)
        self.bump_pub = node.create_publisher(Header, f'/{ns}/bumper', bump_qos)
        self.strategy_pub = node.create_publisher(Int32MultiArray, f'/{ns}/strategy', LATCHED_QOS)
        node.create_subscription(TwistStamped, f'/{ns}/cmd_vel', self.on_cmd, 50)
        node.create_subscription(Int32MultiArray, f'/{ns}/active_strategy',
                                 lambda m: self.active.append((time.time(),
                                                               list(m.data))), LATCHED_QOS)

    def on_cmd(self, msg):
        self.integrate()
        self.twist = (msg.twist.linear.x, msg.twist.angular.z)
        self.cmds.append((stamp_s(msg.header.stamp), msg.twist.linear.x, msg.twist.angular.z))

    def integrate(self):
        """Move the pose along the last command up to now."""
        now = time.time()
        dt, self.twist_since = now - self.twist_since, now
        v, w = self.twist
        self.pose[2] += w * dt
        self.pose[0] += v * dt * math.cos(self.pose[2])
        self.pose[1] += v * dt * math.sin(self.pose[2])

    def publish_odom(self):
        from nav_msgs.msg import Odometry
        from bumper_mdp.nodes.messages import set_yaw
        self.integrate()
        msg = Odometry()
        t = time.time()
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int((t % 1) * 1e9)
        msg.pose.pose.position.x, msg.pose.pose.position.y = self.pose[:2]
        set_yaw(msg.pose.pose.orientation, self.pose[2])
        msg.twist.twist.linear.x, msg.twist.twist.angular.z = self.twist
        self.odom_pub.publish(msg)

    def bump(self, state):
        t = time.time()
        self.bump_pub.publish(Header(frame_id=state))
        self.heading_at_bump = self.pose[2]
        return t

    def turned(self):
        """Return the heading change of the base since the last bump (rad)."""
        return self.pose[2] - self.heading_at_bump

    def reaction(self, since, timeout=5.0):
        """
        Return (first command, turn the base made, commands) of the reaction after ``since``.

        Spins until the robot turned and drove on (``timeout`` s at most): on a busy
        machine the bump and the commands arrive late, and a fixed wait cut the turn.
        """
        def drove_on():
            cmds = [c for c in self.cmds if c[0] >= since]
            turned = next((n for n, c in enumerate(cmds) if c[2] != 0.0), None)
            return turned is not None and any(v > 0.0 and w == 0.0
                                              for _, v, w in cmds[turned:])
        spin_until(self.node, drove_on, timeout)
        spin_for(self.node, 0.1)
        cmds = [c for c in self.cmds if c[0] >= since]
        # a cruise command or two may have left before the bump arrived, and a stop
        # while the reaction waits for odometry after the bump: skip them
        while cmds and cmds[0][2] == 0.0 and cmds[0][1] >= 0.0:
            cmds.pop(0)
        return cmds[0], self.turned(), cmds


def driving_executor(ros_node, nodes, ns, *initial, bump_qos=EVENTS_QOS):
    """
    Start an executor in ``/ns`` (``initial``: its initial_strategy) beside a probe.

    Returns the probe once the executor drives and said its strategy; fails with its
    output if it does not within 30 s.
    """
    probe = Probe(ros_node, ns, bump_qos)
    params = dict(FAST, initial_strategy=list(initial)) if initial else FAST
    ex = nodes('policy_executor', params, remaps={'__ns': f'/{ns}'})
    # and hears the probe: a bump sent before the match goes to nobody
    assert spin_until(ros_node, lambda: len(probe.cmds) > 3 and probe.active and
                      probe.bump_pub.get_subscription_count() >= 1 and
                      probe.odom_pub.get_subscription_count() >= 1, 30), ex.output()
    spin_for(ros_node, 0.3)  # the executor's side of the matches
    return probe


def test_reacts_with_the_strategy_decision(ros_node, nodes):
    probe = driving_executor(ros_node, nodes, 'react', 'back_turn_left', 'back_turn_right')
    assert probe.cmds[-1][1] == pytest.approx(0.25)  # cruising forward
    first, turn, cmds = probe.reaction(probe.bump('left_bumper'))
    assert first[1] < 0.0                      # backs up first
    # then turns left, closed on the odometry: the base turned the angle, whenever
    # the commands came
    assert turn == pytest.approx(math.pi / 2, abs=math.radians(4))
    assert cmds[-1][1] > 0.0 and cmds[-1][2] == 0.0      # and drives on
    first, turn, _ = probe.reaction(probe.bump('right_bumper'))
    assert first[1] < 0.0 and turn == pytest.approx(-math.pi / 2, abs=0.35)


def test_a_best_effort_bumper_publisher_is_heard(ros_node, nodes):
    # a robot bridge publishes its bumps best effort: a reliable subscription never
    # matched it, and the executor never reacted
    from rclpy.qos import qos_profile_sensor_data
    probe = driving_executor(ros_node, nodes, 'besteffort', 'back_turn_left',
                             'back_turn_right', bump_qos=qos_profile_sensor_data)
    first, turn, _ = probe.reaction(probe.bump('right_bumper'))
    assert first[1] < 0.0 and turn == pytest.approx(-math.pi / 2, abs=0.35)


def test_hot_swap_waits_for_the_manoeuvre_to_end(ros_node, nodes):
    probe = driving_executor(ros_node, nodes, 'swap', 'back_turn_left', 'back_turn_left')
    assert probe.active[-1][1] == [0, 0]
    t0 = probe.bump('left_bumper')
    spin_for(ros_node, 0.1)  # mid back-up
    probe.strategy_pub.publish(strategy_msg((1, 1)))
    first, turn, cmds = probe.reaction(t0)
    assert turn == pytest.approx(math.pi / 2, abs=0.35)  # the old decision, finished
    manoeuvre_end = next(t for t, v, w in cmds if v > 0)
    swapped = [t for t, data in probe.active if data == [1, 1]]
    assert swapped and swapped[0] >= manoeuvre_end - 0.05
    _, turn, _ = probe.reaction(probe.bump('left_bumper'))
    assert turn == pytest.approx(-math.pi / 2, abs=0.35)  # the next bump: new strategy


def test_late_executor_gets_the_latched_strategy_and_rejects_bad_ones(ros_node, nodes):
    probe = Probe(ros_node, 'late')
    probe.strategy_pub.publish(strategy_msg((1, 0)))  # before the executor exists
    spin_for(ros_node, 0.2)
    ex = nodes('policy_executor', FAST, remaps={'__ns': '/late'})
    assert spin_until(ros_node, lambda: probe.active and probe.active[-1][1] == [1, 0], 15)
    # wrong length, then an unknown decision: both rejected, the active one stays
    probe.strategy_pub.publish(strategy_msg((1, 0, 1)))
    spin_for(ros_node, 0.3)  # latched depth 1: the next would replace it unsent
    probe.strategy_pub.publish(strategy_msg((0, 7)))
    spin_for(ros_node, 0.5)
    assert probe.active[-1][1] == [1, 0]
    _, turn, _ = probe.reaction(probe.bump('left_bumper'))
    assert turn == pytest.approx(-math.pi / 2, abs=0.35)
    probe.bump('no_such_bumper')
    spin_for(ros_node, 0.3)
    assert ex.alive()
    out = ex.output()
    assert 'strategy: message rejected (1 so far): data: must have' in out
    assert "data[1]: unknown decision" in out
    assert "bumper.frame_id: unknown bumper" in out and "'no_such_bumper'" in out


def test_runtime_parameters_apply_to_the_next_manoeuvre(ros_node, nodes):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    probe = driving_executor(ros_node, nodes, 'param')
    client = ros_node.create_client(SetParameters, '/param/policy_executor/set_parameters')
    assert client.wait_for_service(timeout_sec=10)

    def set_angles(values):
        req = SetParameters.Request(parameters=[Parameter(
            name='turn_angles', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=values))])
        future = client.call_async(req)
        assert spin_until(ros_node, future.done, 10)
        return future.result().results[0]
    bad = set_angles([1.0])  # one angle for two decisions
    assert not bad.successful and 'turn_angles' in bad.reason
    assert set_angles([0.8, -0.8]).successful
    _, turn, _ = probe.reaction(probe.bump('left_bumper'))
    assert turn == pytest.approx(0.8, abs=0.25)


def test_a_pending_strategy_survives_a_hand_over(ros_node, nodes):
    from ros_harness import set_parameter
    probe = driving_executor(ros_node, nodes, 'handover', 'back_turn_left',
                             'back_turn_left')
    fqn = '/handover/policy_executor'
    # received mid-manoeuvre, then the manoeuvre is cut by a hand-over and back
    since = probe.bump('left_bumper')
    # the manoeuvre has begun (on a busy machine the bump can come after a strategy
    # published 0.1 s later: two topics keep no order between them)
    assert spin_until(ros_node, lambda: any(t >= since - 0.05 and (v < 0.0 or w != 0.0)
                                            for t, v, w in probe.cmds), 5)
    probe.strategy_pub.publish(strategy_msg((1, 1)))
    spin_for(ros_node, 0.1)
    assert probe.active[-1][1] == [0, 0]  # pending: the manoeuvre still runs
    assert set_parameter(ros_node, fqn, 'enabled', False).successful
    assert spin_until(ros_node, lambda: probe.active[-1][1] == [1, 1], 5)
    assert set_parameter(ros_node, fqn, 'enabled', True).successful
    spin_for(ros_node, 0.3)
    _, turn, _ = probe.reaction(probe.bump('left_bumper'))
    assert turn == pytest.approx(-math.pi / 2, abs=0.35)  # the new strategy's decision
    # while disabled (the operator drives), a new strategy is taken at once
    assert set_parameter(ros_node, fqn, 'enabled', False).successful
    probe.strategy_pub.publish(strategy_msg((0, 1)))
    assert spin_until(ros_node, lambda: probe.active[-1][1] == [0, 1], 5)


def test_executor_never_logs_a_huge_strategy_whole(ros_node, nodes):
    pub = ros_node.create_publisher(Int32MultiArray, '/huge/strategy', LATCHED_QOS)
    ex = nodes('policy_executor', remaps={'__ns': '/huge'})
    active = []
    ros_node.create_subscription(Int32MultiArray, '/huge/active_strategy',
                                 lambda m: active.append(list(m.data)), LATCHED_QOS)
    assert spin_until(ros_node, lambda: active, 30), ex.output()
    pub.publish(strategy_msg([1] * 4_000_000))
    assert spin_until(ros_node, lambda: 'message rejected' in ex.output(), 20)
    assert ex.alive() and active[-1] == [0, 0]
    assert max(len(line) for line in ex.output().splitlines()) < 1000
