"""
The driving half shared by the executor and the operators: cruise, react, cruise.

A subclass says which decision to take on a bump (``choose``); this class runs its
manoeuvre on ``cmd_vel`` and drives forward otherwise. ``enabled`` hands the robot
to someone else: while false nothing is published.

With each command it also publishes how long that command holds, on
``cmd_vel_horizon`` (geometry_msgs/TwistStamped: the same twist, ``header.stamp`` =
until when): the end of the manoeuvre's segment, or ``command_horizon`` s of cruising
(0: no promises). A lock-stepped simulator integrates that stretch in one step; a
real base ignores the topic. The promise is published first, then the command.
"""

from dataclasses import dataclass

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.time import Time
from std_msgs.msg import Header

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.model import describe_strategy
from bumper_mdp.nodes.common import (
    declare_manoeuvre, declare_names, declare_params, EVENTS_QOS, Param, STREAM_QOS,
    subscribe)
from bumper_mdp.robot.reactions import (
    DEFAULT_MANOEUVRE, Manoeuvre, manoeuvre, ManoeuvreRun)

#: A driver's parameters (and ``model_file``, ``states``, ``decisions``, ``turn_angles``:
#: ``declare_names``, ``declare_manoeuvre``). The manoeuvre's numbers default to
#: robot.reactions.DEFAULT_MANOEUVRE.
PARAMETERS = tuple(
    Param(key, getattr(DEFAULT_MANOEUVRE, key), doc, writable=True, float_range=bounds,
          attr=key)
    for key, doc, bounds in (('forward_speed', 'cruise speed (m/s)', (0.0, 2.0)),
                             ('backup_speed', 'back-up speed (m/s)', (0.0, 2.0)),
                             ('backup_duration', 'back-up time (s)', (0.0, 10.0)),
                             ('turn_rate', 'turn rate in place (rad/s)', (0.01, 10.0)))) + (
    Param('enabled', True, 'drive the robot (false: another operator is in control and '
          'nothing is published)', writable=True, attr='enabled'),
    Param('control_rate', 20.0, 'command rate (Hz)', float_range=(1.0, 1000.0)),
    Param('enable_stamped_cmd_vel', False, 'publish cmd_vel as TwistStamped', attr='stamped'),
)
#: A driver that plans its commands ahead (``PROMISES``) also has this one.
HORIZON = Param('command_horizon', 1.0, "promise each cruise command for this long on "
                "cmd_vel_horizon, each manoeuvre command to its segment's end (s, 0: no "
                'promises)', writable=True, float_range=(0.0, 10.0), attr='horizon')


@dataclass
class RunningManoeuvre:
    """The manoeuvre running for one bump."""

    run: ManoeuvreRun  # the manoeuvre, its segments on the node clock
    state: int      # 0-based state that was bumped
    decision: int   # 0-based decision being run

    @property
    def manoeuvre(self) -> Manoeuvre:
        """Return the manoeuvre being run."""
        return self.run.manoeuvre


class ReactiveDriver(Node):
    """Base class: subclasses implement ``choose(state)`` -> decision or None."""

    #: Whether its commands are planned ahead, so it can say how long each holds
    #: (not for a person at the keyboard, who may change it at any moment).
    PROMISES = True

    def __init__(self, name, **kwargs):
        super().__init__(name, **kwargs)
        self.states, self.decisions = declare_names(self)
        self.turn_angles = declare_manoeuvre(self, self.decisions,
                                             apply=lambda v: setattr(self, 'turn_angles', v))
        self.active = None  # the RunningManoeuvre, if any
        self.horizon, self.horizon_pub = 0.0, None
        spec = PARAMETERS + ((HORIZON,) if self.PROMISES else ())
        rate = declare_params(self, spec, apply={'enabled': self.set_enabled}.get)['control_rate']
        self.cmd_pub = self.create_publisher(TwistStamped if self.stamped else Twist,
                                             'cmd_vel', STREAM_QOS)
        if self.PROMISES:
            self.horizon_pub = self.create_publisher(TwistStamped, 'cmd_vel_horizon',
                                                     STREAM_QOS)
        subscribe(self, Header, 'bumper', self.on_bump, EVENTS_QOS)
        self.create_timer(1.0 / rate, self.on_timer)
        # a clock that jumps back (a simulator reset) would stretch a manoeuvre timed on
        # it for as long as the jump: cancel it and stop
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(seconds=-0.001),
                          on_clock_change=False), post_callback=self.on_clock_jump)

    def on_clock_jump(self, jump):
        """Cancel the manoeuvre and stop when the clock jumped back, and say so."""
        if jump.delta.nanoseconds >= 0:
            return
        self.cut_manoeuvre()
        if self.enabled:
            self.publish(0.0, 0.0)
        self.get_logger().warn(f'the clock jumped by {jump.delta.nanoseconds * 1e-9:.3f} s: '
                               'manoeuvre cancelled, stopped')

    def show(self, strategy):
        """Show a 0-based strategy with 1-based numbers and names."""
        return describe_strategy(strategy, self.states, self.decisions)

    def now(self):
        """Return the node clock's time in seconds (sim time with use_sim_time)."""
        return self.get_clock().now().nanoseconds * 1e-9

    # -- to override ---------------------------------------------------------------------
    def choose(self, state):
        """Return the 0-based decision for 0-based ``state``, or None to wait."""
        raise NotImplementedError

    def manoeuvre_done(self):
        """Call after each manoeuvre, before cruising on."""

    def turn_of(self, state, decision):
        """Return the turn (rad) to run for ``decision`` in ``state``: its turn angle."""
        return self.turn_angles[decision]

    def idle_command(self):
        """Return the command between manoeuvres: cruise forward (None: publish nothing)."""
        return (self.forward_speed, 0.0)

    # -- parameters ----------------------------------------------------------------------
    def set_enabled(self, value):
        """Hand the robot over (false) or take it (true); a running manoeuvre is cut."""
        self.enabled = value
        self.cut_manoeuvre()
        if not value and self.horizon_pub is not None:
            # a promise that ends now: the mux need not wait for the last one to end
            self.promise(Twist(), self.get_clock().now())
        self.get_logger().info('enabled' if value else 'disabled')

    def cut_manoeuvre(self):
        """End the running manoeuvre, if any, as if it had finished."""
        if self.active is not None:
            self.active = None
            self.manoeuvre_done()

    def promise(self, twist, until):
        """Publish on ``cmd_vel_horizon`` that ``twist`` holds until ``until`` (a Time)."""
        msg = TwistStamped(twist=twist)
        msg.header.stamp = until.to_msg()
        msg.header.frame_id = 'base_link'
        self.horizon_pub.publish(msg)

    # -- driving -------------------------------------------------------------------------
    def on_bump(self, msg):
        """React to a bump: start the chosen decision's manoeuvre at once."""
        state = msg.frame_id
        if state not in self.states:
            raise InputError('bumper.frame_id', state, f'unknown bumper, expected one of '
                             f'{list(self.states)}')
        if not self.enabled or self.active is not None:
            return  # mid-manoeuvre contacts are part of the manoeuvre
        i = self.states.index(state)
        k = self.choose(i)
        if k is not None:
            self.start_manoeuvre(i, k)

    def start_manoeuvre(self, i, k):
        """Run decision ``k``'s manoeuvre for a bump in state ``i``."""
        m = manoeuvre(self.turn_of(i, k), self.backup_speed, self.backup_duration,
                      self.turn_rate)
        now = self.now()
        self.active = RunningManoeuvre(ManoeuvreRun(m, now), i, k)
        self.get_logger().debug(f'bump {self.states[i]}: {self.decisions[k]}')
        first = self.active.run.command(now)
        if first is None:
            self.publish(0.0, 0.0)
        else:
            self.publish(first[0], first[1], until=first[2])

    def on_timer(self):
        """Publish the manoeuvre's command, or cruise."""
        if not self.enabled:
            return
        now = self.now()
        if self.active is not None:
            cmd = self.active.run.command(now)
            if cmd is not None:
                self.publish(cmd[0], cmd[1], until=cmd[2])
                return
            self.active = None
            self.manoeuvre_done()
        cmd = self.idle_command()
        if cmd is not None:
            self.publish(*cmd, until=now + self.horizon if self.cruising(cmd) else None)

    def cruising(self, cmd):
        """Whether ``cmd`` from ``idle_command`` is the plain cruise, planned ahead."""
        return cmd == (self.forward_speed, 0.0)

    def publish(self, v, w, until=None):
        """
        Publish one velocity command, stamped or not.

        ``until`` (node clock, s): the command holds till then; promised on
        ``cmd_vel_horizon`` first, when promises are on.
        """
        twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(w)
        if until is not None and self.horizon > 0.0 and self.horizon_pub is not None:
            self.promise(twist, Time(nanoseconds=int(round(
                min(until, self.now() + self.horizon) * 1e9))))
        if self.stamped:
            msg = TwistStamped(twist=twist)
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = 'base_link'
            self.cmd_pub.publish(msg)
        else:
            self.cmd_pub.publish(twist)
