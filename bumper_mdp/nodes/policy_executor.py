"""
``policy_executor``: drives forward and reacts to bumps with the active strategy.

Subscribes:
  ``bumper`` (std_msgs/Header): ``frame_id`` names the state (bumper) that fired.
  ``strategy`` (std_msgs/Int32MultiArray, latched): the latest strategy, dim
  ``state``, ``data[i]`` = 0-based decision in state i. It is swapped in between
  manoeuvres, never during one; a message that does not fit is rejected with a
  logged reason and the active strategy stays.
Publishes:
  ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``enable_stamped_cmd_vel``).
  ``active_strategy`` (std_msgs/Int32MultiArray, latched): the strategy in use.
A decision's manoeuvre: back up at ``backup_speed`` for ``backup_duration``, then
turn in place by ``turn_angles[k]`` at ``turn_rate``; then forward at
``forward_speed``. Runtime-settable: the speeds, durations, angles and ``enabled``.
"""

from geometry_msgs.msg import Twist, TwistStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import Header, Int32MultiArray

from bumper_mdp.core.errors import InputError
from bumper_mdp.core.reactions import check_turn_angles, manoeuvre
from bumper_mdp.nodes.common import (
    declare, declare_manoeuvre, declare_names, describe, EVENTS, LATCHED, run, STREAM,
    strategy_from_msg, strategy_msg)

TUNABLE = ('forward_speed', 'backup_speed', 'backup_duration', 'turn_rate')


class PolicyExecutor(Node):
    """Runs the active strategy's reactions; hot-swaps new strategies between them."""

    def __init__(self):
        super().__init__('policy_executor')
        self.states, self.decisions = declare_names(self)
        self.turn_angles = declare_manoeuvre(self, self.decisions)
        self.forward_speed = declare(self, 'forward_speed', 0.25, 'cruise speed (m/s)',
                                     float_range=(0.0, 2.0))
        self.backup_speed = declare(self, 'backup_speed', 0.2, 'back-up speed (m/s)',
                                    float_range=(0.0, 2.0))
        self.backup_duration = declare(self, 'backup_duration', 0.5, 'back-up time (s)',
                                       float_range=(0.0, 10.0))
        self.turn_rate = declare(self, 'turn_rate', 2.0, 'turn rate in place (rad/s)',
                                 float_range=(0.01, 10.0))
        self.enabled = declare(self, 'enabled', True, 'drive the robot (false: another '
                               'operator is in control and nothing is published)')
        rate = declare(self, 'control_rate', 20.0, 'command rate (Hz)', read_only=True,
                       float_range=(1.0, 1000.0))
        initial = declare(self, 'initial_strategy', [''], 'decision names, one per state '
                          '(empty: the first decision everywhere)', read_only=True)
        self.stamped = declare(self, 'enable_stamped_cmd_vel', False,
                               'publish cmd_vel as TwistStamped', read_only=True)
        self.strategy = self.parse_initial(initial)
        self.pending = None
        self.active = None  # (manoeuvre, start time s, state, decision)
        self.reactions = 0

        self.cmd_pub = self.create_publisher(TwistStamped if self.stamped else Twist,
                                             'cmd_vel', STREAM)
        self.active_pub = self.create_publisher(Int32MultiArray, 'active_strategy', LATCHED)
        self.create_subscription(Header, 'bumper', self.on_bump, EVENTS)
        self.create_subscription(Int32MultiArray, 'strategy', self.on_strategy, LATCHED)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.create_timer(1.0 / rate, self.on_timer)
        self.active_pub.publish(strategy_msg(self.strategy))
        self.get_logger().info(f'active strategy {self.show(self.strategy)}')

    def show(self, strategy):
        return describe(strategy, self.states, self.decisions)

    def parse_initial(self, names):
        names = [n for n in names if n]
        if not names:
            return tuple(0 for _ in self.states)
        if len(names) != len(self.states):
            raise InputError('initial_strategy', names, f'needs one decision per state '
                             f'({len(self.states)})')
        for n in names:
            if n not in self.decisions:
                raise InputError('initial_strategy', n, f'unknown decision, expected one of '
                                 f'{list(self.decisions)}')
        return tuple(self.decisions.index(n) for n in names)

    def now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    # -- parameters ----------------------------------------------------------------------
    def on_set_parameters(self, params):
        for p in params:
            if p.name == 'turn_angles':
                try:
                    check_turn_angles(p.value, self.decisions)
                except InputError as e:
                    return SetParametersResult(successful=False, reason=str(e))
        for p in params:
            if p.name == 'turn_angles':
                self.turn_angles = check_turn_angles(p.value, self.decisions)
            elif p.name in TUNABLE or p.name == 'enabled':
                setattr(self, p.name, p.value)
                if p.name == 'enabled' and not p.value:
                    self.active = None
        return SetParametersResult(successful=True)

    # -- strategy hot swap ---------------------------------------------------------------
    def on_strategy(self, msg):
        try:
            strategy = strategy_from_msg(msg, self.states, self.decisions)
        except InputError as e:
            self.get_logger().error(f'strategy rejected: {e}; keeping '
                                    f'{self.show(self.strategy)}')
            return
        if self.active is None:
            self.swap(strategy)
        else:
            self.pending = strategy  # never mid-manoeuvre: applied when this one ends

    def swap(self, strategy):
        self.pending = None
        if strategy == self.strategy:
            return
        self.get_logger().info(f'strategy swapped: {self.show(self.strategy)} -> '
                               f'{self.show(strategy)}')
        self.strategy = strategy
        self.active_pub.publish(strategy_msg(strategy))

    # -- driving -------------------------------------------------------------------------
    def on_bump(self, msg):
        state = msg.frame_id
        if state not in self.states:
            self.get_logger().warn(f'bump ignored: unknown bumper frame_id {state!r}, '
                                   f'expected one of {list(self.states)}')
            return
        if not self.enabled or self.active is not None:
            return  # mid-manoeuvre contacts are part of the manoeuvre
        i = self.states.index(state)
        k = self.strategy[i]
        m = manoeuvre(self.turn_angles[k], self.backup_speed, self.backup_duration,
                      self.turn_rate)
        self.active = (m, self.now(), i, k)
        self.reactions += 1
        self.get_logger().debug(f'bump {state}: {self.decisions[k]}')
        first = m.command_at(0.0)
        self.publish(*(first if first is not None else (0.0, 0.0)))

    def on_timer(self):
        if not self.enabled:
            return
        if self.active is not None:
            m, start, _, _ = self.active
            cmd = m.command_at(self.now() - start)
            if cmd is not None:
                self.publish(*cmd)
                return
            self.active = None
            if self.pending is not None:
                self.swap(self.pending)
        self.publish(self.forward_speed, 0.0)

    def publish(self, v, w):
        twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(w)
        if self.stamped:
            msg = TwistStamped(twist=twist)
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = 'base_link'
            self.cmd_pub.publish(msg)
        else:
            self.cmd_pub.publish(twist)


def main(args=None):
    """Run the policy_executor node."""
    run(PolicyExecutor, args)


if __name__ == '__main__':
    main()
