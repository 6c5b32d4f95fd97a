"""
``cmd_vel_mux``: one driver on the base at a time, the way twist_mux arbitrates.

Parameters as twist_mux reads them: ``topics.<name>.topic``, ``.timeout`` (s, 0:
never expires) and ``.priority`` (0-255, higher wins) per velocity source, and
``locks.<name>.topic``, ``.timeout``, ``.priority`` per lock, so a twist_mux YAML
works here and a real robot's twist_mux can replace this node. Without any
``topics.*`` parameter the sources are ``executor`` (``executor_cmd_vel``, 0.5 s,
priority 10) and ``teleop`` (``teleop_cmd_vel``, 0.5 s, priority 100), and the lock
``pause_executor`` (``pause_executor``, no timeout, priority 50) stops the executor
but not the operator. Timeouts and priorities can be set at run time.

Subscribes: each source's topic (geometry_msgs/Twist, or TwistStamped with
``enable_stamped_cmd_vel``), each lock's topic (std_msgs/Bool).
Publishes: ``cmd_vel_out`` (the same type; remap it to the base's ``cmd_vel``) and
``cmd_vel_source`` (std_msgs/String, latched: the name of the source now driving,
empty when none is), which the recorder uses to mark who decided each reaction.
Command horizons: each source's ``<topic>_horizon`` (geometry_msgs/TwistStamped,
the promise that its command holds until ``header.stamp``) goes out on
``cmd_vel_out_horizon`` while the source drives. Only with ``lockstepped_base`` (a
lock-stepped simulator, whose clock jumps over a promised stretch) does it keep that
source from expiring before then (at most ``MAX_PROMISE`` s ahead); on a robot, the
default, a source that stops sending commands expires after its timeout whatever it
promised, and a zero twist goes out. A promise never selects a source.
Arbitration: :mod:`bumper_mdp.robot.mux`.
"""

import math

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Bool, String

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.common import (
    configured_names, declare_params, LATCHED_QOS, Param, run, STREAM_QOS, subscribe)
from bumper_mdp.nodes.messages import stamp_s
from bumper_mdp.robot.mux import (
    Arbiter, check_input, clipped, Input, MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED, PRIORITY_RANGE)

#: Most sources, and most locks, a mux takes.
MAX_INPUTS = 64
#: The sources' names (``cmd_vel_source``, the recorder's ``decided_by``).
EXECUTOR_SOURCE, TELEOP_SOURCE = 'executor', 'teleop'
DEFAULT_TOPICS = ((EXECUTOR_SOURCE, 'executor_cmd_vel', 0.5, 10),
                  (TELEOP_SOURCE, 'teleop_cmd_vel', 0.5, 100))
DEFAULT_LOCKS = (('pause_executor', 'pause_executor', 0.0, 50),)
#: How often the selection is checked for a source that timed out (Hz, wall clock).
CHECK_RATE = 50.0
#: The furthest ahead a source's promise keeps it from expiring (s).
MAX_PROMISE = 10.0


#: Its fixed parameters; each source and lock has three more (``input_spec``).
PARAMETERS = (
    Param('enable_stamped_cmd_vel', False, 'sources and output are TwistStamped'),
    Param('lockstepped_base', False, 'the base is a simulator lock-stepped on simulated '
          'time: a promise (<topic>_horizon) keeps its source from expiring until it ends '
          '(false: a robot, a source expires after its timeout whatever it promised)'),
    Param('max_linear_speed', MAX_LINEAR_SPEED, 'commands going out are clipped to this '
          'speed (m/s)', float_range=(0.01, 10.0)),
    Param('max_angular_speed', MAX_ANGULAR_SPEED, 'commands going out are clipped to this '
          'turn rate (rad/s)', float_range=(0.01, 100.0)),
)


def input_spec(group: str, name: str, topic: str, timeout: float, priority: int):
    """Return the topic, timeout and priority of source (``group`` topics) or lock ``name``."""
    what = f'{group[:-1]} {name}'
    kind = 'a command' if group == 'topics' else 'a heartbeat (0: not needed)'
    return (Param(f'{group}.{name}.topic', topic, f'{what}: topic'),
            Param(f'{group}.{name}.timeout', float(timeout), f'{what}: seconds without '
                  f'{kind} before it expires', writable=True, float_range=(0.0, 1e6)),
            Param(f'{group}.{name}.priority', int(priority), f'{what}: priority, higher wins',
                  writable=True, int_range=PRIORITY_RANGE))


class CmdVelMux(Node):
    """Forwards the selected source's commands to ``cmd_vel_out``."""

    def __init__(self, **kwargs):
        super().__init__('cmd_vel_mux', **kwargs)
        values = declare_params(self, PARAMETERS)
        self.msg_type = TwistStamped if values['enable_stamped_cmd_vel'] else Twist
        self.limits = (values['max_linear_speed'], values['max_angular_speed'])
        sources = [self.declare_input('topics', *d)
                   for d in self.configured('topics', DEFAULT_TOPICS)]
        locks = [self.declare_input('locks', *d)
                 for d in self.configured('locks', DEFAULT_LOCKS)]
        self.arbiter = Arbiter(sources, locks, values['lockstepped_base'])
        self.out = self.create_publisher(self.msg_type, 'cmd_vel_out', STREAM_QOS)
        self.source_pub = self.create_publisher(String, 'cmd_vel_source', LATCHED_QOS)
        self.horizon_out = self.create_publisher(TwistStamped, 'cmd_vel_out_horizon',
                                                 STREAM_QOS)
        for s in sources:
            subscribe(self, TwistStamped, s.topic + '_horizon', self.promiser(s.name),
                      STREAM_QOS)
            subscribe(self, self.msg_type, s.topic, self.forwarder(s.name), STREAM_QOS)
        for lk in locks:
            subscribe(self, Bool, lk.topic, self.locker(lk.name), STREAM_QOS)
        self.current = None   # the source selected now (None: nobody)
        self.driver = None    # the last source that drove
        self.source_pub.publish(String(data=''))
        # on the wall clock: a source's expiry is judged on the node's clock, but checked
        # CHECK_RATE times a wall second, so a fast simulated clock costs no more
        self.create_timer(1.0 / CHECK_RATE, self.check,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info('sources: ' + ', '.join(
            f'{s.name} ({s.topic}, priority {s.priority}, timeout {s.timeout} s)'
            for s in sources) + '; locks: ' + (', '.join(
                f'{lk.name} ({lk.topic}, priority {lk.priority})' for lk in locks) or 'none'))

    def configured(self, group, defaults):
        """
        Return ``(name, topic, timeout, priority)`` defaults per configured name.

        The names come from the parameter overrides (a YAML file's ``topics:`` or
        ``locks:`` section, or ``-p topics.<name>.topic:=...``), as twist_mux lists
        them. A group with none configured keeps the defaults, except that sources
        of your own come without the default lock.
        """
        given = configured_names(self, group)
        if len(given) > MAX_INPUTS:
            # each is three parameters and a subscription: 10,000 took 1.9 GB and 41 s
            raise InputError(group, f'{len(given)} names', f'more than {MAX_INPUTS}: a mux '
                             'arbitrates a few drivers (twist_mux configurations list 2-6)')
        if not given:
            return defaults if group == 'topics' or not configured_names(self, 'topics') else []
        known = {d[0]: d for d in defaults}
        return [known.get(name, (name, '', 0.5, 0)) for name in given]

    def declare_input(self, group, name, topic, timeout, priority):
        """Declare one source's or lock's parameters; returns its :class:`Input`."""
        spec = input_spec(group, name, topic, timeout, priority)  # topic, timeout, priority
        values = declare_params(self, spec, apply={
            spec[1].name: lambda v: setattr(x, 'timeout', v),
            spec[2].name: lambda v: setattr(x, 'priority', v)}.get)
        topic, timeout, priority = (values[p.name] for p in spec)
        check_input(f'{group}.{name}', topic, timeout, priority)
        x = Input(name, topic, timeout, priority)
        return x

    def forwarder(self, name):
        """Return the callback of source ``name``: forward it if it is selected."""
        def on_command(msg):
            twist = msg.twist if self.msg_type is TwistStamped else msg
            lin, ang = twist.linear, twist.angular
            # refused whole if one is not finite (nothing is set before both are checked),
            # clipped as base_sim clips
            linear = clipped((lin.x, lin.y, lin.z), self.limits[0], f'{name}: twist')
            angular = clipped((ang.x, ang.y, ang.z), self.limits[1], f'{name}: twist')
            (lin.x, lin.y, lin.z), (ang.x, ang.y, ang.z) = linear, angular
            if self.arbiter.command(name, self.now()):
                self.out.publish(msg)
            self.check()
        return on_command

    def promiser(self, name):
        """Return the callback of source ``name``'s command horizon."""
        def on_promise(msg):
            twist = msg.twist
            for v in (twist.linear.x, twist.angular.z):
                if not math.isfinite(v):
                    raise InputError(f'{name}: horizon twist', v, 'must be finite')
            now = self.now()
            until = min(stamp_s(msg.header.stamp), now + MAX_PROMISE)
            if self.arbiter.promise(name, until, now):
                self.horizon_out.publish(msg)
        return on_promise

    def locker(self, name):
        """Return the callback of lock ``name``."""
        def on_lock(msg):
            self.arbiter.lock(name, msg.data, self.now())
            self.check()
        return on_lock

    def now(self):
        """Return the node clock's time in seconds (sim time with use_sim_time)."""
        return self.get_clock().now().nanoseconds * 1e-9

    def check(self):
        """Announce a change of the selected source; stop the base when nobody drives."""
        selected = self.arbiter.selected(self.now())
        name = selected.name if selected is not None else None
        if name == self.current:
            return
        if name is not None and name != self.driver:
            # who drives, in words; a source falling silent for a moment is only debug
            self.get_logger().info(f'{self.driver or "nobody"} -> {name} drives')
            self.driver = name
        else:
            self.get_logger().debug(f'{self.current or "nobody"} -> {name or "nobody"}')
        self.current = name
        self.source_pub.publish(String(data=name or ''))
        if name is None:
            msg = self.msg_type()
            if self.msg_type is TwistStamped:
                msg.header.stamp = self.get_clock().now().to_msg()
                msg.header.frame_id = 'base_link'
            self.out.publish(msg)


def main(args=None):
    """Run the cmd_vel_mux node."""
    return run(CmdVelMux, args)


if __name__ == '__main__':
    main()
