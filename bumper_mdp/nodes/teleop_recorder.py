"""
``teleop_recorder``: turns the operator's driving into presentations.

Subscribes:
  ``bumper`` (std_msgs/Header), ``cmd_vel`` (geometry_msgs/Twist, or TwistStamped with
  ``enable_stamped_cmd_vel``), ``odom`` (nav_msgs/Odometry), ``coverage``
  (std_msgs/Float64), ``operator_score`` (std_msgs/Float64: the operator's score
  for the presentation that just ended, with ``payoff: operator_score``),
  ``reaction_score`` (std_msgs/Float64: the score of the last reaction decided, the
  payoff of its step, with ``payoff: operator_score``).
Publishes:
  ``presentations`` (std_msgs/String, reliable, transient local): one JSON object
  per finished presentation, the same as a line of the presentations file, plus
  ``session`` (default ``session_<date>_<time>``, with the namespace appended when
  there is one, so robots of a fleet never share one), ``run`` (unique to this run of
  the recorder), ``index`` (0-based, going on after a restart), ``t_start``,
  ``t_end``, ``payoff_kind``, and, once a
  ``cmd_vel_source`` was heard, ``decided_by``: per decision the name of the source
  that drove its reaction (``executor``, ``teleop``; null: none had yet); with
  ``ended_by: unclear reaction``, ``unclear_turn`` (rad): the turn that was no decision;
  with ``discover``, ``turns`` (rad): the turn each reaction drove.
  ``recording`` (std_msgs/String, latched): JSON of the presentation being recorded,
  published when it changes: ``session``, ``index`` (0-based, the presentation's
  number once finished), ``bumps`` (bumps in it so far), ``decisions`` (decided so
  far), ``scored`` (reactions scored in it so far), ``bumps_per_presentation``,
  ``payoff_kind``, ``waiting_for`` (null,
  ``score``: the presentation ended and waits for ``operator_score``), ``score_for``
  (the index of the presentation that waits for its score, or null), ``seen``
  (the states bumped in this session so far), ``learner_behind`` (presentations this
  run published that the learner's ``learned_presentations`` does not count yet; null
  until it was heard), ``not_written`` (presentations published that a full or
  read-only disk has not yet taken; written, in order, when it does). A teleop shows
  its progress from it, also after the teleop restarted.
Subscribes also ``learned_presentations`` (std_msgs/String, latched): the learner's
acknowledgement; half the topic's depth behind, it warns.
Services:
  ``~/start_presentation``, ``~/end_presentation`` (std_srvs/Trigger) when
  ``bumps_per_presentation`` is 0.
Files (``session_dir``): ``<session>.jsonl`` (each presentation fsynced when it is
finished; a restart appends, after publishing again the presentations the file holds,
so that a learner that was down while the recorder ran gets them) and the rosbag2
``<session>/`` (MCAP) with every message received (a restart writes ``<session>_2/``,
...).
Reactions are classified from odometry, so any teleop that publishes ``cmd_vel``
works (teleop_twist_keyboard, a joystick, keyboard_teleop, scripted_operator).
"""

import datetime
import json
import math
import os
import sys
import uuid

from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64, Header, String
from std_srvs.srv import Trigger

from bumper_mdp.io.errors import InputError, loggable
from bumper_mdp.io.journal import Journal
from bumper_mdp.io.presentations import (
    load_obj, presentation_to_obj, session_lines)
from bumper_mdp.nodes.common import (
    BUMPER_QOS, BUMPS, declare_manoeuvre, declare_names, declare_params, EVENTS_QOS,
    LATCHED_QOS, Param, PAYOFF, PRESENTATIONS_QOS, run, STREAM_QOS, subscribe,
    WHOLE_STREAM_QOS)
from bumper_mdp.nodes.messages import stamp_s, yaw_of
from bumper_mdp.robot.recording import DEFAULT_DEBOUNCE, PresentationCutter


#: A bump stamped further ahead of this node's clock is refused (s): the recorder
#: would wait for odometry up to it for ever.
MAX_STAMP_AHEAD = 300.0
#: The longest frame id taken (characters).
MAX_FRAME = 100
#: Odometry beyond these is refused: it would turn the useful path into infinity.
MAX_POSITION = 1e6
MAX_SPEED = 1e3
MAX_AREA = 1e12

#: Its parameters (and ``model_file``, ``states``, ``decisions``, ``turn_angles``:
#: ``declare_names``, ``declare_manoeuvre``).
PARAMETERS = (
    BUMPS, PAYOFF,
    Param('session_dir', 'sessions', 'folder for the JSONL and the rosbag2 (empty: write '
          'no files)'),
    Param('session_name', '', 'session name (empty: session_<date>_<time>)'),
    Param('enable_stamped_cmd_vel', False, 'subscribe cmd_vel as TwistStamped'),
    Param('bump_debounce', DEFAULT_DEBOUNCE, 'the same bumper again within this long, '
          'without motion, is the same contact (s)', writable=True, float_range=(0.0, 10.0)),
    Param('discover', False, 'reaction discovery: record the turn of every reaction '
          '(turns), and take a turn between two decisions as the nearest one'),
)


#: The QoS each recorded topic is published with by the package's nodes: what the bag
#: offers on replay (any other topic: a stream's).
REPLAY_QOS = {'presentations': PRESENTATIONS_QOS, 'bumper': EVENTS_QOS,
              'cmd_vel_source': LATCHED_QOS}


def replay_qos(topic):
    """Return the bag's record of the QoS ``topic`` is offered with on replay."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    from bumper_mdp.io.bag import TopicQos
    profile = REPLAY_QOS.get(topic, STREAM_QOS)
    return TopicQos(profile.reliability == ReliabilityPolicy.RELIABLE,
                    profile.durability == DurabilityPolicy.TRANSIENT_LOCAL, profile.depth)


class TeleopRecorder(Node):
    """Watches bumps, cmd_vel and odometry; publishes and records presentations."""

    def __init__(self, **kwargs):
        super().__init__('teleop_recorder', **kwargs)
        context, self.decisions = declare_names(self)
        self.states = context.names
        angles = declare_manoeuvre(self, self.decisions, apply=self.set_turn_angles)
        values = declare_params(self, PARAMETERS, apply={'bump_debounce': self.set_debounce}.get)
        default_name = datetime.datetime.now().strftime('session_%Y%m%d_%H%M%S')
        if self.get_namespace() != '/':  # a fleet's robots record apart by default
            default_name += '_' + self.get_namespace().strip('/').replace('/', '_')
        self.session = values['session_name'] or default_name
        session_dir, stamped = values['session_dir'], values['enable_stamped_cmd_vel']
        #: Unique to this run of the recorder: with ``session`` and ``index`` it names a
        #: presentation, so a restarted recorder is never taken for its own backlog.
        self.run_id = uuid.uuid4().hex[:12]
        self.cutter = PresentationCutter(
            context.zones, self.decisions, angles, values['bumps_per_presentation'],
            values['payoff'], values['bump_debounce'], values['discover'], context.kind.name)
        self.seen_states = set()  # named in the session's presentations before this run
        self.status = None  # the last ``recording`` published
        self.repeated_logged = 0
        self.jsonl = self.bag = None
        self.session_dir = ''
        self.bag_lost = ''    # the bag part the disk refused, until a new one opens
        self.published = 0       # presentations this run published
        self.acknowledged = None  # of those, how many the learner says it took
        self.behind_warned = False
        self.topics = {}  # relative name -> (resolved name, replay QoS), for the bag
        self.pub = self.create_publisher(String, 'presentations', PRESENTATIONS_QOS)
        if session_dir:
            self.open_files(session_dir)
            # what a full disk refused is written as soon as it takes it again
            self.create_timer(1.0, self.retry_disk,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.status_pub = self.create_publisher(String, 'recording', LATCHED_QOS)
        cmd_type = TwistStamped if stamped else Twist
        subscribe(self, Header, 'bumper', self.on_bump, BUMPER_QOS)
        # reliable, every sample; a robot's best-effort odometry needs the standard
        # override, qos_overrides./odom.subscription.reliability: best_effort
        subscribe(self, Odometry, 'odom', self.on_odom, WHOLE_STREAM_QOS,
                  qos_overriding_options=QoSOverridingOptions.with_default_policies())
        subscribe(self, cmd_type, 'cmd_vel', self.on_cmd_vel, WHOLE_STREAM_QOS)
        subscribe(self, Float64, 'coverage', self.on_coverage, STREAM_QOS)
        subscribe(self, Float64, 'operator_score', self.on_score, STREAM_QOS)
        subscribe(self, Float64, 'reaction_score', self.on_reaction_score, STREAM_QOS)
        subscribe(self, String, 'learned_presentations', self.on_learned, LATCHED_QOS)
        subscribe(self, String, 'cmd_vel_source', self.on_source, LATCHED_QOS)
        self.cmd_type = 'geometry_msgs/msg/' + cmd_type.__name__
        self.create_service(Trigger, '~/start_presentation', self.on_start)
        self.create_service(Trigger, '~/end_presentation', self.on_end)
        self.publish_status()
        self.get_logger().info(
            f'recording session {self.session!r}: '
            f'{self.cutter.per_presentation or "service-cut"} bumps per '
            f'presentation, payoff {self.cutter.payoff_kind}'
            + (f', files in {session_dir}/' if session_dir else ', no files'))

    def open_files(self, session_dir):
        """
        Open ``<session>.jsonl`` for appending and a new rosbag2 for this run.

        A recorder restarted on the same session goes on where it stopped: its
        indices continue after the last presentation in the JSONL, and its messages
        go into the next bag part (``<session>``, then ``<session>_2``, ...), since a
        closed bag cannot be reopened.
        """
        os.makedirs(session_dir, exist_ok=True)
        path = os.path.join(session_dir, self.session + '.jsonl')
        lines = session_lines(path, self.session)  # read once, for both
        self.cutter.count = max((index for index, _ in lines), default=-1) + 1
        for _, line in lines:  # a session that goes on has bumped these already
            states = load_obj(line).get('states')
            if isinstance(states, list):
                self.seen_states.update(s for s in states if s in self.states)
        self.publish_again([line for _, line in lines], path)
        self.jsonl = Journal(path)  # appended and fsynced line by line
        self.session_dir = session_dir
        bag, part = self.open_bag()
        if self.cutter.count or part > 1:
            self.get_logger().info(f'session {self.session!r} goes on at presentation '
                                   f'{self.cutter.count + 1}, bag part {bag}')

    def open_bag(self):
        """Open the session's next bag part (``<session>``, ``<session>_2``, ...)."""
        from bumper_mdp.io.bag import BagWriter
        bag, part = os.path.join(self.session_dir, self.session), 1
        while os.path.exists(bag):
            part += 1
            bag = os.path.join(self.session_dir, f'{self.session}_{part}')
        self.bag = BagWriter(bag)
        self.topics = {}  # a new part declares its topics again
        return bag, part

    def bag_refused(self, error):
        """
        End the bag part the disk refused; record nothing until it takes writes.

        A part-written MCAP chunk cannot be taken back, so the part ends here (what
        its flushed chunks hold stays readable); the next presentation written to the
        JSONL opens a new part.
        """
        path = self.bag.path
        try:
            self.bag.close()
        except (OSError, ValueError):
            pass  # its summary cannot be written either: readers recover the chunks
        self.bag, self.bag_lost = None, path
        self.get_logger().error(loggable(
            f'cannot write the bag {path}: {error.strerror or error}; it ends here, and '
            'the messages until the disk takes writes again are not recorded (the '
            'presentations are kept, and written to the JSONL when it can)'))

    def write_line(self, line):
        """
        Write a presentation's line to the JSONL, after any the disk refused before.

        A full or read-only disk loses nothing: the lines wait in memory, in order,
        and are written with the next one or by the retry timer; it is said once when
        it starts and once when they are all on disk.
        """
        was = self.jsonl.refused
        error = self.jsonl.write(line) if line is not None else self.jsonl.write_pending()
        waiting = len(self.jsonl.pending)
        if error is not None and not was:
            self.get_logger().error(loggable(
                f'cannot write {self.jsonl.path}: {error.strerror or error}; presentations '
                'are still published, and kept in memory until the disk takes them'))
        elif error is None and was:
            self.get_logger().warn(f'{self.jsonl.path} is written again: the presentations '
                                   'kept meanwhile are on disk, in order')
        if error is None and self.bag is None and self.bag_lost:
            try:
                bag, _ = self.open_bag()
                self.get_logger().warn(f'recording again, in a new bag part {bag}')
                self.bag_lost = ''
            except OSError:
                self.bag = None
        return waiting

    def retry_disk(self):
        """Write what the disk refused before (a timer: no presentation may come soon)."""
        if self.jsonl is not None and (self.jsonl.pending or self.bag_lost):
            self.write_line(None)
            self.publish_status()

    def publish_again(self, lines, path):
        """
        Publish again the session's presentations its file holds (the newest, up to depth).

        What a recorder wrote durably reaches a learner that was down while it ran:
        the learner names each by (session#run, index), so it learns what it missed
        (filling its gaps) and drops what it has as repeats.
        """
        lines = lines[-PRESENTATIONS_QOS.depth:]
        for line in lines:
            self.pub.publish(String(data=line))
        if lines:
            self.get_logger().info(f'published again the {len(lines)} presentations of '
                                   f'session {self.session!r} in {path}: a learner that '
                                   'missed them learns them, one that has them drops them')

    def set_debounce(self, seconds):
        """Apply ``bump_debounce`` set at run time."""
        self.cutter.debounce = seconds

    def set_turn_angles(self, angles):
        """Classify reactions with the new angles from the next one on."""
        self.cutter.turn_angles = list(angles)

    def record(self, topic, msgtype, msg):
        """
        Write a received message to the bag under its resolved topic name.

        With the QoS its nodes publish it with (:data:`REPLAY_QOS`), so that ``ros2 bag
        play`` offers the same: ``presentations`` transient local, as the learner wants.
        """
        if self.bag is not None:
            known = self.topics.get(topic)
            if known is None:  # once per topic, not per message
                known = self.topics[topic] = (self.resolve_topic_name(topic),
                                              replay_qos(topic))
            name, qos = known
            try:
                self.bag.write(name, msgtype, serialize_message(msg),
                               self.get_clock().now().nanoseconds, qos)
            except OSError as e:
                self.bag_refused(e)

    # -- inputs --------------------------------------------------------------------------
    # Each handler validates first and records only what it took: a refused message
    # neither grows the bag nor changes anything (guarded callbacks count it).
    def on_bump(self, msg):
        t = stamp_s(msg.stamp)
        self.cutter.check_bump(msg.frame_id, t)
        now = self.get_clock().now().nanoseconds * 1e-9
        if t > now + MAX_STAMP_AHEAD:
            raise InputError('bumper.header.stamp', t, f'{t - now:.0f} s ahead of this '
                             f"node's clock ({now:.1f} s; at most {MAX_STAMP_AHEAD:g})")
        self.record('bumper', 'std_msgs/msg/Header', msg)
        try:
            self.cutter.bump(msg.frame_id, t)
        finally:
            self.flush()

    def on_odom(self, msg):
        p, tw = msg.pose.pose, msg.twist.twist
        q = p.orientation
        values = (p.position.x, p.position.y, tw.linear.x, tw.angular.z, q.x, q.y, q.z, q.w)
        if not all(math.isfinite(v) for v in values):
            raise InputError('odom', values, 'pose and twist must be finite')
        if max(abs(v) for v in values[:2]) > MAX_POSITION or \
                max(abs(v) for v in values[2:4]) > MAX_SPEED:
            raise InputError('odom', values[:4], f'beyond any small robot (|x|, |y| <= '
                             f'{MAX_POSITION:g} m, |v|, |w| <= {MAX_SPEED:g})')
        if q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12:
            raise InputError('odom.pose.orientation', values[4:], 'must be a rotation')
        check_frames('odom', msg.header.frame_id, msg.child_frame_id)
        self.record('odom', 'nav_msgs/msg/Odometry', msg)
        self.cutter.odom(stamp_s(msg.header.stamp), p.position.x, p.position.y,
                         yaw_of(p.orientation), tw.linear.x, tw.angular.z)
        self.flush()

    def on_cmd_vel(self, msg):
        twist = msg.twist if self.cmd_type.endswith('TwistStamped') else msg
        values = (twist.linear.x, twist.linear.y, twist.linear.z,
                  twist.angular.x, twist.angular.y, twist.angular.z)
        if not all(math.isfinite(v) and abs(v) <= MAX_SPEED for v in values):
            raise InputError('cmd_vel', values, f'must be finite, |v| <= {MAX_SPEED:g}')
        if twist is not msg:
            check_frames('cmd_vel', msg.header.frame_id)
        self.record('cmd_vel', self.cmd_type, msg)

    def on_source(self, msg):
        self.cutter.set_source(msg.data)
        self.record('cmd_vel_source', 'std_msgs/msg/String', msg)

    def on_coverage(self, msg):
        if not (math.isfinite(msg.data) and 0.0 <= msg.data <= MAX_AREA):
            raise InputError('coverage.data', msg.data, f'must be an area in 0..{MAX_AREA:g} '
                             'm^2')
        self.record('coverage', 'std_msgs/msg/Float64', msg)
        self.cutter.coverage(msg.data)

    def on_learned(self, msg):
        """Take the learner's acknowledgement: how many of this run's it has taken."""
        if len(msg.data) > 50_000_000:
            raise InputError('learned_presentations.data', f'{len(msg.data)} characters',
                             'too long')
        acks = load_obj(msg.data)
        if not isinstance(acks, dict):
            raise InputError('learned_presentations', type(acks).__name__,
                             'must be a JSON object')
        mine = acks.get(f'{self.session}#{self.run_id}')
        if mine is None:
            return
        taken = mine.get('taken') if isinstance(mine, dict) else None
        if isinstance(taken, bool) or not isinstance(taken, int) or taken < 0:
            raise InputError('learned_presentations.taken', taken, 'must be a count')
        self.acknowledged = taken
        self.check_backlog()
        self.publish_status()

    @property
    def learner_behind(self):
        """Presentations this run published that the learner has not said it took."""
        if self.acknowledged is None:
            return None
        return max(0, self.published - self.acknowledged)

    def check_backlog(self):
        """Warn once the learner falls half the topic's depth behind (and once back)."""
        behind = self.learner_behind or 0
        if behind > PRESENTATIONS_QOS.depth // 2 and not self.behind_warned:
            self.behind_warned = True
            self.get_logger().warn(
                f'the learner is {behind} presentations behind: beyond '
                f'{PRESENTATIONS_QOS.depth} DDS drops the oldest (they stay in the JSONL, '
                'and a restart of this recorder publishes them again)')
        elif behind == 0 and self.behind_warned:
            self.behind_warned = False
            self.get_logger().info('the learner has caught up')

    def on_score(self, msg):
        self.take_score(self.cutter.score, 'operator_score', msg)

    def on_reaction_score(self, msg):
        self.take_score(self.cutter.score_reaction, 'reaction_score', msg)

    def take_score(self, take, topic, msg):
        """Give the cutter a score, record it if taken, publish what it finished."""
        try:
            take(msg.data)
            self.record(topic, 'std_msgs/msg/Float64', msg)
        finally:
            self.flush()

    def on_start(self, request, response):
        return self.trigger(self.cutter.start, 'presentation starts at the next bump',
                            response)

    def on_end(self, request, response):
        return self.trigger(self.cutter.end, 'presentation ended', response,
                            later='presentation ends at the next bump (the outcome of '
                            'its last decision)')

    def trigger(self, action, done, response, later=None):
        """
        Run a service's action; a refusal becomes ``success: false`` with the reason.

        An action that returns False was taken to be done later (``later`` says when).
        """
        try:
            now = action() is not False
            response.success, response.message = True, done if now else later
        except InputError as e:
            response.success, response.message = False, str(e)
        self.flush()
        return response

    # -- output --------------------------------------------------------------------------
    def publish_status(self):
        """Publish ``recording`` when it changed."""
        c = self.cutter
        cur = c.current
        waiting = 'score' if c.waiting_for_score else None
        status = {'session': self.session, 'index': c.count + len(c.closing),
                  'bumps': len(cur.states) if cur is not None else 0,
                  'decisions': len(cur.decisions) if cur is not None else 0,
                  'scored': len(cur.scores) if cur is not None else 0,
                  'bumps_per_presentation': c.per_presentation,
                  'payoff_kind': c.payoff_kind, 'waiting_for': waiting,
                  'score_for': c.count if waiting else None,
                  'seen': sorted(self.seen_states | {self.states[i] for i in c.seen},
                                 key=self.states.index),
                  'learner_behind': self.learner_behind,
                  'not_written': len(self.jsonl.pending) if self.jsonl is not None else 0}
        if status != self.status:
            self.status = status
            self.status_pub.publish(String(data=json.dumps(status, separators=(',', ':'))))

    def flush(self):
        """Publish and write every presentation the cutter finished; say what changed."""
        self._flush()
        self.publish_status()
        c = self.cutter
        if c.repeated_bumps > self.repeated_logged:
            self.repeated_logged = c.repeated_bumps
            self.get_logger().info(f'{c.repeated_bumps} bumps taken for the contact before '
                                   f'them (no motion within {c.debounce:g} s)')

    def _flush(self):
        while self.cutter.finished:
            done = self.cutter.finished.pop(0)
            p = done.presentation
            obj = presentation_to_obj(p, self.states, self.decisions)
            obj.update(session=self.session, run=self.run_id, index=done.index,
                       t_start=done.t_start, t_end=done.t_end, ended_by=done.ended_by,
                       payoff_kind=self.cutter.payoff_kind)
            if done.decided_by is not None:
                obj['decided_by'] = list(done.decided_by)
            if done.unclear_turn is not None:
                obj['unclear_turn'] = done.unclear_turn
            line = json.dumps(obj, separators=(',', ':'))
            msg = String(data=line)
            if self.jsonl is not None:
                self.write_line(line)
            self.pub.publish(msg)
            self.published += 1
            self.check_backlog()
            self.record('presentations', 'std_msgs/msg/String', msg)
            if self.bag is not None:
                try:
                    self.bag.flush()
                except OSError as e:
                    self.bag_refused(e)
            self.get_logger().info(
                f'presentation {done.index + 1}: {len(p.decisions)} decisions, payoff '
                f'{p.payoff:.2f} ({p.payoff / len(p.decisions):.2f} per bump)')

    def say_at_stop(self, level, text):
        """
        Log while stopping: through the logger while the context runs, else on stderr.

        After rclpy has shut the context down, a log call still prints but also
        fails to reach /rosout, which rcl reports in a line of its own.
        """
        if self.context.ok():
            getattr(self.get_logger(), level)(text)
        else:
            print(f'[{self.get_name()}] {level}: {text}', file=sys.stderr, flush=True)

    def destroy_node(self):
        """
        Keep the presentation in progress (``ended_by: quit``), then close the files.

        What was taught before a stop is kept as what it is: its decisions whose
        outcome is known, written to the JSONL (published too while the middleware
        still runs). The bag gets its summary and metadata.yaml.
        """
        try:
            if self.cutter.stop('quit'):
                self._flush()
            unscored = self.cutter.unscored
            if unscored:
                # never silently: a presentation is kept with its score, or with every
                # reaction scored; these had neither when the recording stopped
                self.say_at_stop(
                    'warn', f'{len(unscored)} presentation(s) not kept: stopped while waiting for '
                    f'the score (decisions: {", ".join(str(len(c.decisions)) for c in unscored)}'
                    '); score every reaction (g/b) or the presentation (s) before quitting')
        except InputError as e:
            self.say_at_stop('warn', loggable(f'the presentation in progress is lost: {e}'))
        except Exception as e:  # noqa: B902 - rclpy refuses to publish once shut down
            self.say_at_stop('info', f'the presentation in progress was written, not '
                             f'published ({type(e).__name__})')
        if self.bag is not None:
            try:
                self.bag.close()
            except OSError as e:
                self.say_at_stop('error', f'bag {self.bag.path} not closed: {e.strerror or e}')
            self.bag = None
        if self.jsonl is not None:
            if self.jsonl.pending and self.write_line(None):
                self.say_at_stop(
                    'error', f'{len(self.jsonl.pending)} presentations were published but never '
                    f'written to {self.jsonl.path} ({self.jsonl.refused}): they are lost '
                    'from the file (the learner has them if it heard them)')
            self.jsonl.close()
            self.jsonl = None
        return super().destroy_node()


def check_frames(topic, *frames):
    """Refuse a frame id that no tf tree would hold (over 100 characters)."""
    for frame in frames:
        if len(frame) > MAX_FRAME:
            raise InputError(f'{topic}.frame_id', frame, f'longer than {MAX_FRAME} characters')


def main(args=None):
    """Run the teleop_recorder node."""
    return run(TeleopRecorder, args)


if __name__ == '__main__':
    main()
