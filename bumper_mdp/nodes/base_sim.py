"""
``base_sim``: a simulated differential-drive base with front bumpers.

Subscribes:
  ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with ``enable_stamped_cmd_vel``):
  the velocity command. The base stops when it falls silent for ``cmd_vel_timeout``.
Publishes:
  ``bumper`` (std_msgs/Header): one message per new contact; ``header.frame_id`` names
  the bumper zone that fired (the state name, as the Create 3 names its hazard zones),
  ``header.stamp`` is the contact time. Debounced as a real bumper driver debounces
  its switch (:mod:`bumper_mdp.sim.bumper_switch`): a contact within
  ``bump_debounce`` s of the bumper's release is the same contact (a command still in
  flight when the robot stopped pushes it against the wall again), no new event. The
  odometry stamped at the contact is published before the bump, so a subscriber that
  hears the bump already has the pose there.
  ``odom`` (nav_msgs/Odometry): pose and twist in ``odom`` -> ``base_link``; in the
  ``mujoco`` world integrated from the wheel encoders, so wheel slip shows.
  ``ground_truth`` (nav_msgs/Odometry, ``mujoco`` world only): the chassis' true pose
  in the room, in ``world``, with each odometry message (for benchmarks; a robot has
  none).
  ``coverage`` (std_msgs/Float64): area swept so far, m^2.
  ``markers`` (visualization_msgs/MarkerArray, latched): room walls and the path, once
  per wall-clock second (a display: once per simulated second would cost a fast
  simulation much of its time).
  ``/clock`` (rosgraph_msgs/Clock) when ``publish_clock``: simulated time, running
  ``real_time_factor`` times faster than the wall clock.
  ``scan`` (sensor_msgs/LaserScan, sensor-data QoS; room world, ``scan_rate`` > 0): a
  simulated lidar at the robot's centre in ``scan_frame``, like a TurtleBot 3's LDS
  by default (360 beams from 0 rad = ahead counter-clockwise, 0.12-3.5 m, 5 Hz);
  +inf where a beam hits nothing (REP 117). ``scan_bumper`` turns it into bumps.
  ``/tf`` (tf2_msgs/TFMessage): ``odom`` -> ``base_link`` with each odometry message,
  and ``/tf_static`` (latched): ``base_link`` -> ``base_scan`` (worlds with a lidar),
  so RViz places both; none where tf2_msgs is not installed (the PyPI venv).
Services:
  ``~/reset`` (std_srvs/Trigger): put the world back, with the current ``seed``.
Lockstep (with ``publish_clock`` and ``lockstep``): the world advances one time step
per ``cmd_vel`` message, as a lock-stepped simulator waits for its controller (one
that commands once per ``/clock`` tick, like the drivers here at ``control_rate`` =
1 / ``time_step``), and at most ``real_time_factor`` times faster than the wall clock;
with no command for ``lockstep_timeout`` wall seconds it steps anyway. At a high
``real_time_factor`` a free-running world outruns busy controllers: their clock
jumps, a manoeuvre's turn falls between two of its ticks, commands queue up and are
overwritten; lock-stepped, every manoeuvre is driven as commanded.
Paused (``paused``, writable): the world does not step and its clock stands still,
as a simulator paused; a run that must start only once every node is up and
connected starts it paused and sets ``paused`` false then (``bumper-mdp demo``).
Command horizons (lockstep only; :mod:`bumper_mdp.sim.pacing`): ``cmd_vel_horizon``
(geometry_msgs/TwistStamped) is a controller's promise that the command ``twist``
holds until ``header.stamp`` (the end of a manoeuvre's segment, or a bounded stretch
of cruising). A command on
``cmd_vel`` equal to the latest promise's twist, before its stamp, advances the world
in one step through every time step at whose start the controller would still have
sent it (at most ``pacing.MAX_HORIZON`` s), with the same sub-step physics, ending early at a
contact. The clock then jumps to the step's end; odometry and coverage are published
there and at each contact, not at ``odom_rate`` in between. Commands without a
promise (a person, any third-party teleop) step once each, as above, and so does a
forward command while the robot is against what it bumped (one sent before the bump
was heard); while someone subscribes to ``scan`` no promise is used (a bump from the
scan may come at any tick).
Worlds: ``room`` (polygon room from ``room_file``), ``markov`` (a model file) or
``mujoco`` (the room of ``room_file`` in the MuJoCo physics engine: a base with two
velocity-controlled wheels, sim.mujoco_world). On the system clock, and always in
the ``mujoco`` world (free-running: ``lockstep`` does not apply), the world runs free
on the wall clock (times ``real_time_factor`` on sim time): a late timer is made up
for, and nothing waits for a command, as a robot does not. The kinematic worlds on
sim time step once per timer call (or lock-stepped, per command) and run slower than
``real_time_factor`` on a starved machine rather than outrun their controllers.
A changing world: with ``drift_file`` (a room file in the room world, a model file
with the same names in the markov world) the world switches to it after
``drift_at_presentation`` presentations (that many times ``bumps_per_presentation``
bumps) or ``drift_at_time`` seconds of the world's clock, whichever comes first
(0: never); ``~/reset`` puts the first world back.
"""

from collections import deque
from dataclasses import dataclass
import math
import time

import numpy as np
from geometry_msgs.msg import Point, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float64, Header
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.resources import config_path
from bumper_mdp.nodes.common import (
    declare_manoeuvre, declare_settings, EVENTS_QOS, LATCHED_QOS, Param, run, STREAM_QOS,
    subscribe, WHOLE_STREAM_QOS)
from bumper_mdp.nodes.messages import set_yaw
from bumper_mdp.robot.mux import MAX_ANGULAR_SPEED, MAX_LINEAR_SPEED
from bumper_mdp.robot.recording import DEFAULT_BUMPS, DEFAULT_DEBOUNCE
from bumper_mdp.sim.bumper_switch import BumperSwitch
from bumper_mdp.sim.pacing import Promise, promised_until, steps_due
from bumper_mdp.sim.worlds import WORLDS, WorldOptions


#: Its parameters (``turn_angles`` too in the markov world: ``declare_manoeuvre``).
PARAMETERS = (
    Param('world', 'room', 'simulated world', choices=tuple(WORLDS)),
    Param('room_file', '', 'room YAML (empty: the shipped config/rooms/square.yaml)'),
    Param('model_file', '', 'model YAML for the markov world (empty: the paper Table 1)'),
    # read by reset_world, so ~/reset uses the new one
    Param('seed', 0, 'random seed; applied by ~/reset', writable=True,
          int_range=(0, 2**31 - 1)),
    Param('time_step', 0.02, 'simulated seconds per step', float_range=(1e-4, 1.0)),
    Param('publish_clock', False, 'publish /clock and run on simulated time'),
    Param('real_time_factor', 1.0, 'simulated seconds per wall second (with publish_clock)',
          float_range=(0.01, 10000.0)),
    Param('odom_rate', 20.0, 'odometry rate, Hz of sim time', float_range=(0.1, 1000.0)),
    Param('cmd_vel_timeout', 0.5, 'stop when cmd_vel is silent this long (s; 0: never, as '
          'a twist_mux timeout of 0)', writable=True, float_range=(0.0, 60.0)),
    Param('robot_radius', 0.17, 'robot disc radius (m)', float_range=(0.01, 2.0)),
    Param('metres_per_payoff', 1.0, 'markov world: forward travel per payoff unit (m)',
          float_range=(1e-6, 1e6)),
    Param('bump_repeat', 2.0, 'repeat the bump event while the robot keeps pushing forward '
          'this long (s, 0: never)', writable=True, float_range=(0.0, 600.0)),
    Param('bump_debounce', DEFAULT_DEBOUNCE, 'a contact within this long after the bumper '
          'was released is the same contact, no new bump (s, 0: every contact is a bump)',
          writable=True, float_range=(0.0, 10.0)),
    Param('lockstep', False, 'with publish_clock: one time step per cmd_vel message (see '
          'lockstep_timeout)'),
    Param('lockstep_timeout', 0.05, 'lockstep: step anyway after this long without a '
          'command (wall s)', writable=True, float_range=(0.0, 60.0)),
    Param('paused', False, "the world stands still and so does its clock (as a simulator's "
          'pause); set false to start it', writable=True),
    Param('enable_stamped_cmd_vel', False, 'subscribe cmd_vel as TwistStamped'),
    # a real base saturates its wheels; an absurd command must not stall the steps
    Param('max_linear_speed', MAX_LINEAR_SPEED, 'commands are clipped to this speed (m/s)',
          float_range=(0.01, 10.0)),
    Param('max_angular_speed', MAX_ANGULAR_SPEED, 'commands are clipped to this turn rate '
          '(rad/s)', float_range=(0.01, 100.0)),
    Param('scan_rate', 5.0, 'room world: laser scans per second of sim time (0: none)',
          float_range=(0.0, 100.0)),
    Param('scan_rays', 360, 'beams per scan', int_range=(1, 100_000)),
    Param('scan_range_min', 0.12, 'nearest range read (m)', float_range=(0.0, 100.0)),
    Param('scan_range_max', 3.5, 'farthest range read (m)', float_range=(0.01, 1000.0)),
    Param('scan_frame', 'base_scan', 'laser frame (at the robot centre, axes as base_link)'),
    Param('odom_frame', 'odom', 'odometry frame'),
    Param('base_frame', 'base_link', 'robot frame'),
    Param('drift_file', '', 'the world it switches to (room or model file; empty: none)'),
    Param('bumps_per_presentation', DEFAULT_BUMPS, 'bumps per presentation, to count '
          'drift_at_presentation', int_range=(1, 1_000_000)),
    Param('drift_at_presentation', 0, 'switch to drift_file after this many presentations '
          '(0: never)', int_range=(0, 10**9)),
    Param('drift_at_time', 0.0, "switch to drift_file at this time of the world's clock "
          '(s, 0: never)', float_range=(0.0, 1e9)),
)


@dataclass
class BaseSimSettings:
    """base_sim's parameters, by name (see :data:`PARAMETERS`)."""

    world: str
    room_file: str
    model_file: str
    seed: int
    time_step: float
    publish_clock: bool
    real_time_factor: float
    odom_rate: float
    cmd_vel_timeout: float
    robot_radius: float
    metres_per_payoff: float
    bump_repeat: float
    bump_debounce: float
    lockstep: bool
    lockstep_timeout: float
    paused: bool
    enable_stamped_cmd_vel: bool
    max_linear_speed: float
    max_angular_speed: float
    scan_rate: float
    scan_rays: int
    scan_range_min: float
    scan_range_max: float
    scan_frame: str
    odom_frame: str
    base_frame: str
    drift_file: str
    bumps_per_presentation: int
    drift_at_presentation: int
    drift_at_time: float


class BaseSim(Node):
    """The simulated robot base; see the module docstring for its interface."""

    def __init__(self, **kwargs):
        super().__init__('base_sim', **kwargs)
        self.settings = declare_settings(self, BaseSimSettings, PARAMETERS,
                                         apply={'paused': self.set_paused}.get)
        values = self.settings
        self.drift_bump = values.bumps_per_presentation * values.drift_at_presentation
        self.kind = WORLDS[self.settings.world]
        given = {'room_file': values.room_file, 'model_file': values.model_file}
        self.definition = self.kind.load(given[self.kind.file_parameter] or
                                         config_path(self.kind.default_file))
        decisions = self.kind.decisions(self.definition)
        self.turn_angles = () if decisions is None else declare_manoeuvre(
            self, decisions, apply=self.set_turn_angles)
        self.drift = None
        if self.settings.drift_file:
            self.drift = self.kind.load(self.settings.drift_file)
            # refused at start, not when it switches
            self.kind.check_drift(self.settings.drift_file, self.definition, self.drift,
                                  self.options())

        self.bumper_pub = self.create_publisher(Header, 'bumper', EVENTS_QOS)
        self.odom_pub = self.create_publisher(Odometry, 'odom', STREAM_QOS)
        self.coverage_pub = self.create_publisher(Float64, 'coverage', STREAM_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, 'markers', LATCHED_QOS)
        self.scan_pub = self.create_publisher(LaserScan, 'scan', qos_profile_sensor_data) \
            if self.kind.scans and self.settings.scan_rate > 0 else None
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', 10) \
            if self.settings.publish_clock else None
        msg_type = TwistStamped if self.settings.enable_stamped_cmd_vel else Twist
        self._promise = None  # the latest cmd_vel_horizon's Promise
        if self.settings.lockstep and self.settings.publish_clock:
            # before cmd_vel: a promise and its command ready together are taken in order
            subscribe(self, TwistStamped, 'cmd_vel_horizon', self.on_horizon, WHOLE_STREAM_QOS)
        subscribe(self, msg_type, 'cmd_vel', self.on_cmd_vel, WHOLE_STREAM_QOS)
        self.create_service(Trigger, '~/reset', self.on_reset)

        self.reset_world()
        self.truth_pub = self.create_publisher(Odometry, 'ground_truth', STREAM_QOS) \
            if hasattr(self.world, 'truth') else None
        self.sim_time = 0.0 if self.settings.publish_clock else None
        self.tf_pub = self.static_tf()
        self._last_odom = -math.inf
        self._last_coverage = (None, -math.inf)  # (area, time) last published
        self._last_markers = -math.inf
        self._last_scan = -math.inf
        self._wall_start = self._last_step = self._pace_until = time.monotonic()
        self._commanded = False  # lockstep: a command came since the last step
        self._steps = self._skipped = 0  # free-running: time steps run, and skipped
        self._raw_cmd = (0.0, 0.0)  # the last command as it came, to match a promise
        self.period = values.time_step / values.real_time_factor if values.publish_clock \
            else values.time_step
        # Stepping runs on the wall clock, whatever use_sim_time says: we *are* the clock.
        # Lock-stepped, commands step it and the timer only waits out a late one: at
        # most 1 kHz (a faster timer costs a core at a high real-time factor, bench ros).
        timer_period = max(self.period, 1e-3) if values.lockstep and self.sim_time is not None \
            else self.period
        self.create_timer(timer_period, self.step, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'{self.settings.world} world ready'
            + (f', sim time at {values.real_time_factor:g}x real time' if values.publish_clock
               else ''))

    # -- world ---------------------------------------------------------------------------
    def reset_world(self):
        """(Re)build the world from the parameters and the current seed."""
        self.world = self.kind.build(self.definition, np.random.default_rng(self.settings.seed),
                                     self.options())
        self.cmd = (0.0, 0.0)
        self.cmd_time = -math.inf
        self.path = deque([(self.world.x, self.world.y)], maxlen=5000)  # shown as a marker
        self.contacts = BumperSwitch()  # the contacts, debounced into bump events
        self.drifted = False
        self.started = None  # the world's clock at its first step, s

    def now(self):
        """Return the current time of this world (sim time, or the node clock)."""
        if self.sim_time is not None:
            return Time(seconds=self.sim_time)
        return self.get_clock().now()

    def on_cmd_vel(self, msg):
        twist = msg.twist if self.settings.enable_stamped_cmd_vel else msg
        v, w = twist.linear.x, twist.angular.z
        for field, value in (('linear.x', v), ('angular.z', w)):
            if not math.isfinite(value):
                raise InputError(f'cmd_vel.{field}', value, 'must be finite')
        self._raw_cmd = (v, w)
        v = min(max(v, -self.settings.max_linear_speed), self.settings.max_linear_speed)
        w = min(max(w, -self.settings.max_angular_speed), self.settings.max_angular_speed)
        self.cmd = (v, w)
        self.cmd_time = self.now().nanoseconds * 1e-9
        self.world.command(v, w)
        if self.settings.lockstep and self.sim_time is not None:
            self._commanded = True
            if not self.settings.paused and \
                    time.monotonic() >= max(self._pace_until, self._last_step + self.period):
                self.step()  # at once: the controller is waiting for the next tick

    def on_horizon(self, msg):
        """Keep a controller's promise: its twist holds until ``header.stamp``."""
        v, w = msg.twist.linear.x, msg.twist.angular.z
        for field, value in (('twist.linear.x', v), ('twist.angular.z', w)):
            if not math.isfinite(value):
                raise InputError(f'cmd_vel_horizon.{field}', value, 'must be finite')
        until = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        if until < 0:
            raise InputError('cmd_vel_horizon.header.stamp', msg.header.stamp.sec,
                             'must not be before time 0')
        self._promise = Promise(until, v, w)

    def _promised_until(self):
        """Return the promise's end (ns) if it holds for the command just taken."""
        promise, self._promise = self._promise, None
        scanned = self.scan_pub is not None and self.scan_pub.get_subscription_count() > 0
        return promised_until(promise, self._raw_cmd, self.now().nanoseconds,
                              self.world.in_contact, scanned)

    def destroy_node(self):
        """Report the achieved speed-up over real time, then shut down."""
        wall = time.monotonic() - self._wall_start
        if self.sim_time is not None or self._skipped:
            dt = self.settings.time_step
            world_time = (self._steps - self._skipped) * dt if self.sim_time is None \
                else self.sim_time
            text = (f'simulated {world_time:.1f} s in {wall:.1f} s wall: '
                    f'{world_time / max(wall, 1e-9):.2f}x real time, {self.contacts.bumps} bumps'
                    + (f', {self._skipped * dt:.1f} s skipped behind' if self._skipped
                       else ''))
            if self.context.ok():
                self.get_logger().info(text)
            else:  # after Ctrl-C the context is gone, and with it /rosout
                print(f'[base_sim] {text}', flush=True)
        return super().destroy_node()

    def options(self):
        """Return what the parameters say of the world, for its kind to build or check."""
        return WorldOptions(self.settings.robot_radius, tuple(self.turn_angles),
                            self.settings.metres_per_payoff)

    def set_turn_angles(self, angles):
        """Markov world: classify reactions with the new angles from now on."""
        self.turn_angles = angles
        self.world.turn_angles = list(angles)

    def on_reset(self, request, response):
        self.reset_world()
        response.success = True
        response.message = f'world reset with seed {self.settings.seed}'
        self.get_logger().info(response.message)
        return response

    def set_paused(self, paused):
        """
        Pause the world, or go on from where it stood.

        Going on, it steps at once (lock-stepped, nothing would command before the
        clock moves) and a free-running world does not make up for the pause.
        """
        if self.settings.paused and not paused:
            wall = time.monotonic()
            factor = self.settings.real_time_factor if self.sim_time is not None else 1.0
            self._wall_start = wall - self._steps * self.settings.time_step / factor
            self._pace_until = self._last_step = wall
            self._commanded = True

    def step(self):
        """Advance the world: free-running on the wall clock, or paced on sim time."""
        if self.settings.paused:
            return
        if self.sim_time is None or self.kind.free_running:
            self.free_run()
            return
        self.paced_step()

    def free_run(self):
        """
        Advance the world by every time step the wall clock says is due.

        As a robot does not wait, a late timer (a busy machine) is made up for: the
        world runs ``real_time_factor`` times the wall clock (1 on the system clock),
        whatever its controllers do. Behind by more than ``pacing.MAX_CATCH_UP`` s of the
        world's time, it skips the rest and counts it (said at exit): the factor it
        does reach.
        """
        factor = self.settings.real_time_factor if self.sim_time is not None else 1.0
        dt = self.settings.time_step
        due, skipped = steps_due(time.monotonic() - self._wall_start, factor, dt, self._steps)
        self._skipped += skipped
        self._steps += skipped
        for _ in range(due):
            self._steps += 1
            if self.sim_time is not None:
                self.sim_time += dt
                self.clock_pub.publish(ClockMsg(clock=self.now().to_msg()))
            self.tick()

    def paced_step(self):
        """
        Advance the world by one time step (or a promise's), and the clock on sim time.

        One step per timer call, or lock-stepped per command. No catching up when
        behind: a simulation that outran its controllers would drop their short
        commands between steps, so a starved machine runs slower than
        ``real_time_factor`` instead.
        """
        wall = time.monotonic()
        if wall < self._pace_until:
            return  # after a long step: at most real_time_factor times the wall clock
        if self.settings.lockstep and not self._commanded and \
                wall - self._pace_until < self.settings.lockstep_timeout:
            return  # lockstep: the controller has not answered the last tick yet
        until = self._promised_until() if self._commanded else None
        self._commanded, self._last_step = False, wall
        if until is None:
            self._pace_until = wall
            self.sim_time += self.settings.time_step
            self.clock_pub.publish(ClockMsg(clock=self.now().to_msg()))
            self.tick()
            return
        steps, fired = 0, None
        while True:  # each time step the controller would have started with this command
            steps += 1
            self.sim_time += self.settings.time_step
            t_ns = self.now().nanoseconds
            fired = self.advance(t_ns * 1e-9)
            if fired is not None or t_ns >= until:
                break
            self.cmd_time = t_ns * 1e-9  # promised: as if it had come again
        self._pace_until = wall + (steps - 1) * self.period
        now = self.now()
        self.clock_pub.publish(ClockMsg(clock=now.to_msg()))
        self.publish_outputs(now, fired, odom=True)

    def tick(self):
        """One time step at the current time: the world, then what is published."""
        now = self.now()  # one time for the whole step: its logic and its stamps
        fired = self.advance(now.nanoseconds * 1e-9)
        self.publish_outputs(now, fired)

    def advance(self, t):
        """Move the world by one time step ending at ``t`` s; return the new bump or None."""
        v, w = self.cmd
        timeout = self.settings.cmd_vel_timeout
        if timeout > 0.0 and (t - self.cmd_time > timeout or t < self.cmd_time):
            # a dead teleop never leaves the base driving; nor does a command taken
            # before an external clock jumped back (it is stamped in the future)
            v = w = 0.0
        fired = self.world.step(v, w, self.settings.time_step)
        if fired is not None:
            self.cmd = (0.0, 0.0)  # stop on contact until the next command
        event = self.contacts.step(t, fired, self.world.in_contact, v > 0.0,
                                   self.settings.bump_debounce, self.settings.bump_repeat)
        fired = event.zone if event is not None else None
        if event is not None and event.repeated:
            self.get_logger().warn(f'{fired} still pressed after '
                                   f'{self.settings.bump_repeat:g} s of forward commands: '
                                   'bump event repeated')
        self.started = t if self.started is None else self.started
        self.maybe_drift(t)
        return fired

    def publish_outputs(self, now, fired, odom=False):
        """Publish what a step ending ``now`` gives: odometry, the bump, a scan, markers."""
        t = now.nanoseconds * 1e-9
        if t < self._last_odom:  # an external clock jumped back: publish on from here
            self._last_odom = self._last_scan = -math.inf
            self._last_coverage = (None, -math.inf)
        if odom or t - self._last_odom >= 1.0 / self.settings.odom_rate or fired is not None:
            self._last_odom = t
            self.publish_odom()  # first: the pose at the contact comes before the bump
        if fired is not None:
            self.bumper_pub.publish(Header(stamp=now.to_msg(), frame_id=fired))
        if self.scan_pub is not None and t - self._last_scan >= 1.0 / self.settings.scan_rate:
            self._last_scan = t
            self.publish_scan(now)
        wall = time.monotonic()
        if wall - self._last_markers >= 1.0:
            self._last_markers = wall
            self.publish_markers()

    def maybe_drift(self, t):
        """Switch to the drift world once its presentation or time has come."""
        if self.drift is None or self.drifted:
            return
        if (self.drift_bump and self.contacts.bumps >= self.drift_bump) or \
                (self.settings.drift_at_time and t - self.started >= self.settings.drift_at_time):
            self.world.switch(self.drift)
            self.drifted = True
            self.get_logger().warn(f'the world changed to {self.settings.drift_file} after '
                                   f'{self.contacts.bumps} bumps, {t - self.started:.1f} s')

    # -- output --------------------------------------------------------------------------
    def static_tf(self):
        """
        Publish ``base_link -> base_scan`` on ``/tf_static``; return the ``/tf`` publisher.

        TF (tf2_msgs/TFMessage) lets RViz place the robot and its scan: ``odom ->
        base_link`` goes out with every odometry message. tf2_msgs comes with every ROS
        install; where it is missing (the PyPI venv) the node says so once and
        publishes no TF.
        """
        try:
            from tf2_msgs.msg import TFMessage
        except ImportError:
            self.get_logger().info('tf2_msgs is not installed: no TF published (odom and '
                                   'scan carry their frame ids)')
            return None
        from geometry_msgs.msg import TransformStamped
        self._tf_types = TFMessage, TransformStamped  # for each odometry message
        static = self.create_publisher(TFMessage, '/tf_static', LATCHED_QOS)
        if self.kind.scans:
            t = TransformStamped(child_frame_id=self.settings.scan_frame)
            t.header.stamp, t.header.frame_id = self.now().to_msg(), self.settings.base_frame
            t.transform.rotation.w = 1.0  # at the centre, axes as base_link
            static.publish(TFMessage(transforms=[t]))
        self._static_tf = static  # kept: transient local serves late joiners
        return self.create_publisher(TFMessage, '/tf', 100)

    def publish_odom(self):
        w = self.world
        msg = Odometry()
        msg.header.stamp = self.now().to_msg()
        msg.header.frame_id = self.settings.odom_frame
        msg.child_frame_id = self.settings.base_frame
        msg.pose.pose.position.x, msg.pose.pose.position.y = w.x, w.y
        set_yaw(msg.pose.pose.orientation, w.theta)
        msg.twist.twist.linear.x, msg.twist.twist.angular.z = w.v, w.w
        self.odom_pub.publish(msg)
        if self.tf_pub is not None:
            TFMessage, TransformStamped = self._tf_types
            t = TransformStamped(header=msg.header, child_frame_id=self.settings.base_frame)
            t.transform.translation.x, t.transform.translation.y = w.x, w.y
            t.transform.rotation = msg.pose.pose.orientation
            self.tf_pub.publish(TFMessage(transforms=[t]))
        if self.truth_pub is not None:
            truth = Odometry(header=msg.header, child_frame_id=self.settings.base_frame)
            truth.header.frame_id = 'world'
            truth.pose.pose.position.x, truth.pose.pose.position.y, yaw = w.truth
            set_yaw(truth.pose.pose.orientation, yaw)
            self.truth_pub.publish(truth)
        self.path.append((w.x, w.y))
        # with odometry, but only when it grew (or once per simulated second): it stands
        # still through every reaction, and each message is work for its subscribers
        t = self._last_odom
        if w.covered_area != self._last_coverage[0] or t - self._last_coverage[1] >= 1.0:
            self._last_coverage = (w.covered_area, t)
            self.coverage_pub.publish(Float64(data=w.covered_area))

    def publish_scan(self, now):
        n = self.settings.scan_rays
        lo, hi = self.settings.scan_range_min, self.settings.scan_range_max
        msg = LaserScan(angle_min=0.0, angle_max=2 * math.pi * (n - 1) / n,
                        angle_increment=2 * math.pi / n, time_increment=0.0,
                        scan_time=1.0 / self.settings.scan_rate, range_min=lo, range_max=hi)
        msg.header.stamp, msg.header.frame_id = now.to_msg(), self.settings.scan_frame
        msg.ranges = self.world.scan(n, lo, hi).tolist()
        self.scan_pub.publish(msg)

    def publish_markers(self):
        stamp = self.now().to_msg()
        out = MarkerArray()
        if len(self.world.walls):
            walls = Marker(type=Marker.LINE_LIST, ns='room', id=0, action=Marker.ADD)
            walls.header.frame_id, walls.header.stamp = self.settings.odom_frame, stamp
            walls.scale.x = 0.03
            walls.color.r = walls.color.g = walls.color.b = 0.2
            walls.color.a = 1.0
            for a, b in self.world.walls:
                walls.points += [Point(x=float(a[0]), y=float(a[1])),
                                 Point(x=float(b[0]), y=float(b[1]))]
            out.markers.append(walls)
        path = Marker(type=Marker.LINE_STRIP, ns='path', id=1, action=Marker.ADD)
        path.header.frame_id, path.header.stamp = self.settings.odom_frame, stamp
        path.scale.x = 0.02
        path.color.b, path.color.a = 1.0, 0.8
        path.points = [Point(x=float(x), y=float(y)) for x, y in self.path]
        out.markers.append(path)
        self.marker_pub.publish(out)


def main(args=None):
    """Run the base_sim node."""
    return run(BaseSim, args)


if __name__ == '__main__':
    main()
