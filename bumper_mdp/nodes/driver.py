"""
The driving half shared by the executor and the operators: cruise, react, cruise.

A subclass says which decision to take on a bump (``choose``); this class runs its
manoeuvre on ``cmd_vel`` and drives forward otherwise. ``enabled`` hands the robot
to someone else: while false nothing is published.

With ``reaction_control`` ``odometry`` (the default) a manoeuvre is closed on
``odom`` (nav_msgs/Odometry, any QoS): the back-up ends once the robot moved its
distance, the turn once the heading changed by the angle since the bump, each phase
with a timeout (robot.reactions.ClosedLoopRun). A new bump ends a running manoeuvre
and is reacted to. While odometry is lost (none for ``odom_timeout`` s) the driver
stands still: zero twists, no cruise, no manoeuvre (a person's driving keys still
drive). ``timed`` runs each phase for its nominal time instead, which only a
lock-stepped base turns into the angle asked for.
After each manoeuvre it publishes what it did on ``reaction_result``
(std_msgs/Float64MultiArray, layout in nodes.messages): the turn commanded and the
turn measured on the odometry from the bump to ``settle`` s after the end, how far
it backed up, how long it took, and how it ended.

With each command it also publishes how long that command holds, on
``cmd_vel_horizon`` (geometry_msgs/TwistStamped: the same twist, ``header.stamp`` =
until when): the end of the manoeuvre's segment, or ``command_horizon`` s of cruising
(0: no promises). A lock-stepped simulator integrates that stretch in one step; a
real base ignores the topic. The promise is published first, then the command.
"""

from dataclasses import dataclass
import math
from typing import List, Optional

from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from std_msgs.msg import Float64MultiArray, Header

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.context import ContextTracker, forward_path
from bumper_mdp.mdp.model import describe_strategy
from bumper_mdp.nodes.common import (
    BUMPER_QOS, declare_manoeuvre, declare_names, declare_settings, EVENTS_QOS, Param, STREAM_QOS,
    subscribe)
from bumper_mdp.nodes.messages import reaction_result_msg, stamp_s, yaw_of
from bumper_mdp.robot.reactions import (
    ClosedLoop, ClosedLoopRun, DEFAULT_MANOEUVRE, Manoeuvre, manoeuvre, ManoeuvreRun,
    MeasuredRun, OdomSample, REACTION_CONTROLS)

#: An odometry stamp this far from the driver's clock is on another clock (s): the
#: sample is taken as of its arrival.
CLOCK_MISMATCH = 1.0

#: A driver's parameters (and ``model_file``, ``states``, ``decisions``, ``turn_angles``:
#: ``declare_names``, ``declare_manoeuvre``). The manoeuvre's numbers default to
#: robot.reactions.DEFAULT_MANOEUVRE.
PARAMETERS = tuple(
    Param(key, getattr(DEFAULT_MANOEUVRE, key), doc, writable=True, float_range=bounds)
    for key, doc, bounds in (('forward_speed', 'cruise speed (m/s)', (0.0, 2.0)),
                             ('backup_speed', 'back-up speed (m/s)', (0.0, 2.0)),
                             ('backup_duration', 'back-up time (s)', (0.0, 10.0)),
                             ('turn_rate', 'turn rate in place (rad/s)', (0.01, 10.0)))) + (
    Param('enabled', True, 'drive the robot (false: another operator is in control and '
          'nothing is published)', writable=True),
    Param('control_rate', 20.0, 'command rate (Hz)', float_range=(1.0, 1000.0)),
    Param('enable_stamped_cmd_vel', False, 'publish cmd_vel as TwistStamped'),
    Param('reaction_control', REACTION_CONTROLS[0], 'end each phase of a reaction on the '
          "odometry ('odometry') or on the clock ('timed': only for a lock-stepped base); "
          'from the next reaction', choices=REACTION_CONTROLS, writable=True),
    Param('odom_timeout', ClosedLoop.odom_timeout, 'odometry older than this is lost: the '
          'robot stands still (s)', writable=True, float_range=(0.01, 10.0)),
)
#: A driver that plans its commands ahead (``PROMISES``) also has this one.
HORIZON = Param('command_horizon', 1.0, "promise each cruise command for this long on "
                "cmd_vel_horizon, each manoeuvre command to its segment's end (s, 0: no "
                'promises)', writable=True, float_range=(0.0, 10.0))


@dataclass
class DriverSettings:
    """A driver's parameters, by name (:data:`PARAMETERS`, and :data:`HORIZON`)."""

    forward_speed: float
    backup_speed: float
    backup_duration: float
    turn_rate: float
    enabled: bool
    control_rate: float
    enable_stamped_cmd_vel: bool
    reaction_control: str
    odom_timeout: float
    command_horizon: float = 0.0  # a driver that makes no promises (PROMISES) has none


@dataclass
class RunningManoeuvre:
    """The manoeuvre running for one bump."""

    run: MeasuredRun  # the manoeuvre, timed or closed on odometry, on the node clock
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
    #: Whether it stands still while odometry is lost (a person's driving keys need
    #: none, only the reactions do).
    STILL_WITHOUT_ODOMETRY = True

    def __init__(self, name, **kwargs):
        super().__init__(name, **kwargs)
        #: the states: bumper zones (the frame ids) under the context observed at a bump
        self.state_space, self.decisions = declare_names(self)
        self.states = self.state_space.names
        self.tracker = ContextTracker()
        self.turn_angles = declare_manoeuvre(self, self.decisions, apply=self.set_turn_angles)
        self.active = None  # the RunningManoeuvre, if any
        self.odom: Optional[OdomSample] = None  # the latest odometry
        self.settling: List[RunningManoeuvre] = []  # ended, their turn still measured
        self._stale_ticks = 0   # control ticks since the last odometry message
        self._lost_said = False
        self.horizon_pub = None
        spec = PARAMETERS + ((HORIZON,) if self.PROMISES else ())
        self.settings = declare_settings(self, DriverSettings, spec,
                                         apply={'enabled': self.set_enabled}.get)
        rate = self.settings.control_rate
        stamped = self.settings.enable_stamped_cmd_vel
        self.cmd_pub = self.create_publisher(TwistStamped if stamped else Twist, 'cmd_vel',
                                             STREAM_QOS)
        if self.PROMISES:
            self.horizon_pub = self.create_publisher(TwistStamped, 'cmd_vel_horizon',
                                                     STREAM_QOS)
        self.result_pub = self.create_publisher(Float64MultiArray, 'reaction_result',
                                                EVENTS_QOS)
        subscribe(self, Header, 'bumper', self.on_bump, BUMPER_QOS)
        # best effort takes a reliable publisher too: any base's odometry
        subscribe(self, Odometry, 'odom', self.on_odom, qos_profile_sensor_data)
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
        if self.settings.enabled:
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
        return (self.settings.forward_speed, 0.0)

    # -- parameters ----------------------------------------------------------------------
    def set_turn_angles(self, angles):
        """Run each decision's new turn angle from the next manoeuvre on."""
        self.turn_angles = angles

    def set_enabled(self, value):
        """Hand the robot over (false) or take it (true); a running manoeuvre is cut."""
        self.settings.enabled = value
        self.cut_manoeuvre()
        if not value and self.horizon_pub is not None:
            # a promise that ends now: the mux need not wait for the last one to end
            self.promise(Twist(), self.get_clock().now())
        self.get_logger().info('enabled' if value else 'disabled')

    def cut_manoeuvre(self):
        """End the running manoeuvre, if any, as if it had finished."""
        if self.active is not None:
            active, self.active = self.active, None
            active.run.cut(self.now())
            self.ended(active)
            self.manoeuvre_done()

    def ended(self, running):
        """Keep an ended manoeuvre measured until its turn settles (if odometry comes)."""
        if running.run.measured:
            self.settling.append(running)

    # -- odometry ------------------------------------------------------------------------
    def on_odom(self, msg):
        """Keep the latest pose for the closed-loop manoeuvres, on this node's clock."""
        p, tw = msg.pose.pose, msg.twist.twist
        values = (p.position.x, p.position.y, yaw_of(p.orientation), tw.linear.x,
                  tw.angular.z)
        for field, value in zip(('pose.position.x', 'pose.position.y', 'pose.orientation',
                                 'twist.linear.x', 'twist.angular.z'), values):
            if not math.isfinite(value):
                raise InputError(f'odom.{field}', value, 'must be finite')
        now = self.now()
        t = stamp_s(msg.header.stamp)
        if abs(t - now) > CLOCK_MISMATCH:
            t = now  # the base stamps on a clock of its own: as of its arrival
        if self.odom is not None and t < self.odom.t:
            return  # older than what we have (a reordered message)
        if self.odom is not None:
            o = self.odom
            self.tracker.moved(forward_path((o.x, o.y, o.theta), values[:3]))
        self.odom = OdomSample(t, *values)
        self._stale_ticks = 0
        if self._lost_said:
            self._lost_said = False
            self.get_logger().info('odometry is back')
        for running in ([self.active] if self.active else []) + self.settling:
            running.run.observe(self.odom)

    def odometry_lost(self, now):
        """Whether odometry has been silent for ``odom_timeout`` s (and 3 control ticks)."""
        return self.odom is None or (now - self.odom.t > self.settings.odom_timeout and
                                     self._stale_ticks >= 3)

    def publish_results(self, now):
        """Publish ``reaction_result`` for each ended manoeuvre whose turn has settled."""
        keep = []
        for running in self.settling:
            if not running.run.settled(now) and not self.odometry_lost(now):
                keep.append(running)
                continue
            r = running.run.result(now)
            self.result_pub.publish(reaction_result_msg(running.state, running.decision, r))
            self.get_logger().debug(f'reaction {self.decisions[running.decision]}: turned '
                                    f'{math.degrees(r.measured_turn):.1f} deg of '
                                    f'{math.degrees(r.commanded_turn):.1f} ({r.ended})')
        self.settling = keep

    def promise(self, twist, until):
        """Publish on ``cmd_vel_horizon`` that ``twist`` holds until ``until`` (a Time)."""
        msg = TwistStamped(twist=twist)
        msg.header.stamp = until.to_msg()
        msg.header.frame_id = 'base_link'
        self.horizon_pub.publish(msg)

    # -- driving -------------------------------------------------------------------------
    def on_bump(self, msg):
        """React to a bump: start the chosen decision's manoeuvre at once."""
        zone = msg.frame_id
        if zone not in self.state_space.zones:
            raise InputError('bumper.frame_id', zone, f'unknown bumper, expected one of '
                             f'{list(self.state_space.zones)}')
        # the state: the zone under the context (the leg, the zone before) at this bump
        i = self.state_space.state(self.tracker.bumped(self.state_space.zones.index(zone)))
        if not self.settings.enabled:
            return
        if self.active is not None:  # a new contact ends the manoeuvre: react to it
            self.cut_manoeuvre()
        k = self.choose(i)
        if k is not None:
            self.start_manoeuvre(i, k)

    def start_manoeuvre(self, i, k):
        """Run decision ``k``'s manoeuvre for a bump in state ``i``."""
        s = self.settings
        m = manoeuvre(self.turn_of(i, k), s.backup_speed, s.backup_duration, s.turn_rate)
        now = self.now()
        if self.settings.reaction_control == 'timed':
            run = ManoeuvreRun(m, now, self.odom)
        elif self.odometry_lost(now):
            self.say_lost()
            self.publish(0.0, 0.0)
            return
        else:
            run = ClosedLoopRun(m, now, self.odom, ClosedLoop(odom_timeout=s.odom_timeout))
        self.active = RunningManoeuvre(run, i, k)
        self.get_logger().debug(f'bump {self.states[i]}: {self.decisions[k]}')
        first = self.active.run.command(now)
        if first is None:
            self.publish(0.0, 0.0)
        else:
            self.publish(first[0], first[1], until=first[2])

    def say_lost(self):
        """Say once that odometry is lost and the robot stands still."""
        if not self._lost_said:
            self._lost_said = True
            self.get_logger().warn(f'no odometry on {self.resolve_topic_name("odom")} for '
                                   f'{self.settings.odom_timeout:g} s: standing still until '
                                   'it comes')

    def on_timer(self):
        """Publish the manoeuvre's command, or cruise; stand still while odometry is lost."""
        now = self.now()
        self._stale_ticks += 1
        if self.settling:
            self.publish_results(now)
        if not self.settings.enabled:
            return
        if self.active is not None:
            cmd = self.active.run.command(now)
            if cmd is not None:
                self.publish(cmd[0], cmd[1], until=cmd[2])
                return
            ended, self.active = self.active, None
            self.ended(ended)
            self.manoeuvre_done()
        if self.settings.reaction_control != 'timed' and self.STILL_WITHOUT_ODOMETRY and \
                self.odometry_lost(now):
            self.say_lost()
            self.publish(0.0, 0.0)
            return
        cmd = self.idle_command()
        if cmd is not None:
            ahead = self.settings.command_horizon
            self.publish(*cmd, until=now + ahead if self.cruising(cmd) else None)

    def cruising(self, cmd):
        """Whether ``cmd`` from ``idle_command`` is the plain cruise, planned ahead."""
        return cmd == (self.settings.forward_speed, 0.0)

    def publish(self, v, w, until=None):
        """
        Publish one velocity command, stamped or not.

        ``until`` (node clock, s): the command holds till then; promised on
        ``cmd_vel_horizon`` first, when promises are on.
        """
        twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(w)
        ahead = self.settings.command_horizon
        if until is not None and ahead > 0.0 and self.horizon_pub is not None:
            self.promise(twist, Time(nanoseconds=int(round(
                min(until, self.now() + self.settings.command_horizon) * 1e9))))
        if self.settings.enable_stamped_cmd_vel:
            msg = TwistStamped(twist=twist)
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.header.frame_id = 'base_link'
            self.cmd_pub.publish(msg)
        else:
            self.cmd_pub.publish(twist)
