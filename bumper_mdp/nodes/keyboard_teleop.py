"""
``keyboard_teleop``: drive the robot from a terminal and teach it how to react.

In the manner of teleop_twist_keyboard: you drive with the keys on screen; after a
bump the robot holds still until you pick the reaction with its number, and then runs
its manoeuvre (the one the executor would run), so the recorder sees a clean decision.
One screen, redrawn in place (bumper_mdp.robot.teleop_screen), shows the keys, the speeds,
whether odometry arrives, the bump waiting, why the robot stands still, the
presentation in progress as the recorder counts it, the last presentations as the
recorder recorded them, and what the learner believes.

Publishes ``cmd_vel`` (geometry_msgs/Twist or TwistStamped), ``operator_score``
(std_msgs/Float64, with the ``s`` key, when the recorder's payoff is
``operator_score``) and ``reaction_score`` (std_msgs/Float64: ``g`` +1, ``b`` -1 for
the last reaction, then). Subscribes ``bumper`` (std_msgs/Header), ``odom``
(nav_msgs/Odometry), the recorder's ``presentations`` and latched ``recording``
(std_msgs/String), the learner's latched ``best_strategy`` (its belief),
``strategy`` (what the robot will run, explored), ``next_demonstration``
(std_msgs/Int32MultiArray), ``confidence`` and ``near_confidence`` (std_msgs/Float64),
``near_optimal`` (std_msgs/Int32MultiArray: the belief's ties),
``cmd_vel_source`` (std_msgs/String: who drives, shown), and for reaction
discovery ``reaction_strategy`` (std_msgs/Float64MultiArray: the turns the robot
runs) and ``/diagnostics`` (diagnostic_msgs/DiagnosticArray: the learner's trial and
best reactions).
A reaction key counts only for a bump the screen has shown for ``REACTION_GRACE``
s: a digit typed as the bump arrived was meant for nothing on screen.
Run it on the simulation's clock (``-p use_sim_time:=true``) so
its manoeuvres last what they should when the simulation runs slower than real time.
It needs a terminal: under a launcher without one it says so and exits.

Taking over from the executor (behind ``cmd_vel_mux``, this node's ``cmd_vel``
remapped to ``teleop_cmd_vel``): with ``release_after`` > 0 it publishes only while
you drive: from a key until ``release_after`` seconds without one, as long as no
cruise, manoeuvre or bump waits for you. Then the mux's timeout hands the robot back
to the executor; a bump while you are not driving is the executor's.

Handing over with ``r`` (``executor`` names the executor node, as ``bumper-mdp teach``
sets it): the teleop enables the executor (its ``enabled`` parameter, through its
``set_parameters`` service) and lets go; a driving key takes the robot back and
disables the executor, and ``release_after`` (``HAND_BACK`` s where it is 0) without
a key hands it back. ``r`` again: the person drives, the executor disabled.
"""

from collections import deque
from dataclasses import dataclass, replace
import math
import os
import select
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import SetParameters
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from std_msgs.msg import Float64, Float64MultiArray, Int32MultiArray, String
from std_srvs.srv import Trigger

from bumper_mdp.io.errors import InputError, printable
from bumper_mdp.io.presentations import (
    finite_number, load_obj, PAYOFFS, presentation_from_obj, presentation_id)
from bumper_mdp.nodes.cmd_vel_mux import TELEOP_SOURCE
from bumper_mdp.nodes.common import (
    BUMPS, declare_settings, LATCHED_QOS, Param, PAYOFF, PRESENTATIONS_QOS, run, STREAM_QOS,
    subscribe)
from bumper_mdp.nodes.driver import ReactiveDriver
from bumper_mdp.mdp.model import format_strategy
from bumper_mdp.nodes.messages import (
    reactions_from_msg, stamp_s, strategies_from_msg, strategy_from_msg)
from bumper_mdp.robot.reactions import describe_reactions
from bumper_mdp.robot.teleop_screen import (
    ARROWS, ClockRate, DEFAULT_SIZE, HAND_BACK, LINK_TIMEOUT, MOVES, REACTION_SCORES,
    score_for, screen, SHOWN, TeleopView)

#: A reaction key read sooner than this after the bump was drawn was typed before it
#: (faster than anyone reacts to what they see, s).
REACTION_GRACE = 0.15
#: The mux's name of this teleop's source (config/bumper_mdp.yaml): its bumps are ours.
OWN_SOURCE = TELEOP_SOURCE


#: Its parameters besides a driver's: the recorder's two it shows, and when it lets go.
PARAMETERS = (
    replace(BUMPS, doc="the recorder's bumps per presentation, for the progress shown (0: "
            'cut by service)'),
    replace(PAYOFF, doc="the recorder's payoff (the score key works with operator_score)"),
    Param('release_after', 0.0, 'seconds without a key after which it stops publishing and '
          'hands the robot back (0: it always drives)', writable=True,
          float_range=(0.0, 3600.0)),
    Param('executor', '', "the executor node the r key hands the robot to, setting its "
          "'enabled' (relative names in this node's namespace; empty: no r key)"),
    Param('recorder', 'teleop_recorder', 'the recorder node whose end_presentation the e '
          'key calls with operator_score, to score a presentation before it is full'),
)


@dataclass
class TeleopSettings:
    """The keyboard teleop's own parameters, by name (:data:`PARAMETERS`)."""

    bumps_per_presentation: int
    payoff: str
    release_after: float
    executor: str
    recorder: str


class KeyboardTeleop(ReactiveDriver):
    """Reads keys from the terminal (already in cbreak mode); shows one fixed screen."""

    PROMISES = False  # a person may change the command at any key
    STILL_WITHOUT_ODOMETRY = False  # the person's keys drive; only reactions need it

    def __init__(self, stream=None, out=None, **kwargs):
        super().__init__('keyboard_teleop', **kwargs)
        self.stream = stream or sys.stdin
        self.out = out or sys.stdout
        self.teleop = values = declare_settings(self, TeleopSettings, PARAMETERS)
        per, payoff = values.bumps_per_presentation, values.payoff
        self.last_key = -math.inf   # steady clock
        self.view = TeleopView(self.decisions, self.states, per, payoff,
                               self.settings.forward_speed, self.settings.turn_rate)
        self.score_pub = self.create_publisher(Float64, 'operator_score', STREAM_QOS)
        self.reaction_score_pub = self.create_publisher(Float64, 'reaction_score',
                                                        STREAM_QOS)
        self.held = (0.0, 0.0)
        self.bump_stamps = deque(maxlen=10_000)
        self.last_odom = -math.inf
        self.dirty = True
        self.bump_shown_at = None  # steady s when the waiting bump was first drawn
        self.pending_keys = ''     # the start of an escape sequence, read in two parts
        self.size = None           # the terminal's (columns, rows) last drawn for
        # on simulated time, the screen shows how fast it runs: a speed asked of a
        # simulator that it cannot reach is seen as the factor it does reach
        self.clock_rate = ClockRate()
        self.quit_armed = ''  # what q said it would lose: q once more quits all the same
        # the r key: the executor's parameter service, and whether it was told to drive
        # (None: not told yet; it is told not to as soon as it answers)
        executor = values.executor
        self.executor_client = self.create_client(SetParameters, f'{executor}/set_parameters') \
            if executor else None
        self.executor_enabled = None
        self.view.can_hand_over = self.executor_client is not None
        self.end_client = self.create_client(Trigger, f'{values.recorder}/end_presentation')
        subscribe(self, String, 'presentations', self.on_presentation, PRESENTATIONS_QOS)
        subscribe(self, String, 'recording', self.on_recording, LATCHED_QOS)
        subscribe(self, Int32MultiArray, 'best_strategy', self.on_belief, LATCHED_QOS)
        # what an executor runs (none does in teach: nothing is said of one)
        subscribe(self, Int32MultiArray, 'active_strategy', self.on_strategy, LATCHED_QOS)
        subscribe(self, Float64, 'confidence', self.on_confidence, LATCHED_QOS)
        subscribe(self, Float64, 'near_confidence', self.on_near_confidence, LATCHED_QOS)
        subscribe(self, Int32MultiArray, 'near_optimal', self.on_near_optimal, LATCHED_QOS)
        subscribe(self, Int32MultiArray, 'next_demonstration', self.on_hint, LATCHED_QOS)
        subscribe(self, Float64MultiArray, 'reaction_strategy', self.on_reactions, LATCHED_QOS)
        subscribe(self, DiagnosticArray, '/diagnostics', self.on_diagnostics, STREAM_QOS)
        subscribe(self, String, 'cmd_vel_source', self.on_source, LATCHED_QOS)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.02, self.read_keys, clock=steady)
        self.create_timer(0.1, self.redraw, clock=steady)

    # -- what it hears ---------------------------------------------------------------
    def on_bump(self, msg):
        """Count the bump for the progress shown, then react as a driver does."""
        super().on_bump(msg)
        self.bump_stamps.append(stamp_s(msg.stamp))
        self.view.last_bump = msg.frame_id
        self.update_progress()

    def on_odom(self, msg):
        """Note that odometry arrives (shown), and keep it for the reactions."""
        self.last_odom = time.monotonic()
        super().on_odom(msg)

    def on_presentation(self, msg):
        """Show what the recorder recorded, as it classified it."""
        if len(msg.data) > 1_000_000:
            raise InputError('presentations.data', len(msg.data), 'too long to show')
        obj = load_obj(msg.data)
        presentation_from_obj(obj, self.states, self.decisions)  # refuse what does not fit
        session = (self.view.recording or {}).get('session')
        if session and obj.get('session') != session:
            return  # a fleet's presentations topic: another robot's recorder
        obj['t_end'] = finite_number('t_end', obj.get('t_end'))
        obj['index'] = presentation_id(obj)[1]
        self.view.finished = (self.view.finished + [obj])[-SHOWN:]
        kind = obj.get('payoff_kind')
        if kind in PAYOFFS:
            self.view.payoff_kind = kind
        self.update_progress()

    def on_recording(self, msg):
        """Take the recorder's count of the presentation in progress."""
        if len(msg.data) > 100_000:
            raise InputError('recording.data', len(msg.data), 'too long to show')
        obj = load_obj(msg.data)
        if not isinstance(obj, dict):
            raise InputError('recording.data', msg.data[:40], 'must be a JSON object')
        for key in ('index', 'bumps', 'decisions', 'bumps_per_presentation'):
            value = obj.get(key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise InputError(f'recording.{key}', value, 'must be a count')
        seen = obj.get('seen', [])
        if not isinstance(seen, list) or not all(isinstance(x, str) for x in seen):
            raise InputError('recording.seen', seen, 'must be a list of state names')
        self.view.recording = obj
        kind = obj.get('payoff_kind')
        if kind in PAYOFFS:
            self.view.payoff_kind = kind
        self.dirty = True

    def on_belief(self, msg):
        self.view.belief = self.show(strategy_from_msg(msg, self.states, self.decisions))
        self.dirty = True

    def destroy_node(self):
        """End the screen's last line, so what is printed after it starts on its own."""
        try:
            self.out.write('\r\n')
            self.out.flush()
        except (OSError, ValueError):
            pass  # the terminal is gone
        return super().destroy_node()

    def on_strategy(self, msg):
        self.view.strategy = self.show(strategy_from_msg(msg, self.states, self.decisions))
        self.dirty = True

    def on_reactions(self, msg):
        """Show the turns the discovering learner has the robot run."""
        turns = reactions_from_msg(msg, self.states)
        self.view.reactions = describe_reactions(turns, self.states)
        self.dirty = True

    def on_diagnostics(self, msg):
        """Take the learner's tolerance; show what a discovering one tries and believes best."""
        for status in msg.status:
            if status.name.endswith(': inverse problem'):
                values = {kv.key: kv.value for kv in status.values}
                if 'tolerance' in values:
                    tolerance = share('/diagnostics tolerance', values['tolerance'])
                    if tolerance != self.view.tolerance:
                        self.view.tolerance, self.dirty = tolerance, True
                if 'reaction_steps' in values:
                    trial = values.get('reaction_trial', 'none')
                    self.view.trial = None if trial == 'none' else trial[:200]
                    best = values.get('reactions_best')
                    mean = values.get('reactions_best_mean_payoff')
                    self.view.reactions_best = None if best is None else \
                        best[:200] + (f' ({mean[:20]} per bump)' if mean else '')
                    self.dirty = True

    def on_confidence(self, msg):
        self.view.confidence = share('confidence.data', msg.data)
        self.dirty = True

    def on_near_confidence(self, msg):
        """Take how sure the learner is that its belief is within its tolerance."""
        self.view.near_confidence = share('near_confidence.data', msg.data)
        self.dirty = True

    def on_near_optimal(self, msg):
        """Take the belief's ties: ``near_optimal``'s rows after the first."""
        rows = strategies_from_msg(msg, self.states, self.decisions)
        if len(rows) > 64:
            raise InputError('layout.dim[0].size', len(rows), 'more strategies than shown')
        self.view.ties = tuple(format_strategy(f) for f in rows[1:])
        self.dirty = True

    def on_source(self, msg):
        """Show who drives the robot behind the mux."""
        if len(msg.data) > 100:
            raise InputError('cmd_vel_source.data', msg.data[:20], 'longer than a name')
        self.view.driver = msg.data
        self.dirty = True

    def on_hint(self, msg):
        self.view.hint = self.show(strategy_from_msg(msg, self.states, self.decisions))
        self.dirty = True

    def update_progress(self):
        """Bumps since the recorder's last presentation ended (its closing bump on)."""
        since = self.view.finished[-1]['t_end'] if self.view.finished else -math.inf
        self.view.bumps_now = sum(1 for t in self.bump_stamps if t >= since)
        self.dirty = True

    # -- driving ---------------------------------------------------------------------
    def in_control(self):
        """
        Whether the person drives now.

        Always with ``release_after`` 0, until the robot is handed to the executor
        (``r``); then, as with ``release_after`` > 0, from a driving key until that
        long without one (``HAND_BACK`` s where it is 0), while nothing waits for them.
        """
        after = self.hand_back() if self.view.handed else self.teleop.release_after
        if after <= 0.0:
            return True
        return (self.view.waiting is not None or self.view.cruising or self.active is not None
                or time.monotonic() - self.last_key < after)

    def hand_back(self):
        """Return how long after the last key the robot goes back to the executor (s)."""
        return self.teleop.release_after if self.teleop.release_after > 0.0 else HAND_BACK

    def on_hand_over_key(self):
        """``r``: hand the robot to the executor, or take it back for good."""
        view = self.view
        if self.executor_client is None:
            view.message = 'no executor to hand over to (the executor parameter is empty)'
            return
        if view.waiting is not None or self.active is not None:
            view.message = 'react first: the bump is yours'
            return
        if not view.handed and not self.executor_client.service_is_ready():
            view.message = f'no executor answers at {self.executor_client.srv_name}'
            return
        view.handed = not view.handed
        if view.handed:
            view.cruising, self.held, self.last_key = False, (0.0, 0.0), -math.inf
            view.message = 'the robot drives what it learned'
        else:
            view.message = 'you drive (r: hand over again)'
        self.sync_executor()

    def sync_executor(self):
        """Enable the executor while the robot is handed over and the person lets go."""
        if self.executor_client is None:
            return
        want = self.view.handed and not self.in_control()
        if want == self.executor_enabled or not self.executor_client.service_is_ready():
            return
        self.executor_enabled = want
        request = SetParameters.Request(parameters=[
            Parameter('enabled', value=want).to_parameter_msg()])
        future = self.executor_client.call_async(request)
        future.add_done_callback(lambda f, want=want: self.executor_answered(f, want))

    def executor_answered(self, future, want):
        """Say when the executor refused or did not answer; the person drives then."""
        try:
            ok = all(r.successful for r in future.result().results)
        except Exception as e:  # the service went away mid-call
            ok = False
            self.get_logger().warn(f'executor did not answer: {e}')
        if not ok and want:
            self.view.handed, self.executor_enabled = False, False
            self.view.message = 'the executor did not take the robot: you drive'
            self.dirty = True

    def choose(self, state):
        """
        Wait for the person: hold still; a score being typed gives way to the bump.

        A bump while the person lets go is theirs too unless another source (the
        executor) drives the robot behind the mux: nobody else would react to it.
        """
        driver = self.view.driver
        if not self.in_control() and driver and driver != OWN_SOURCE:
            return None  # the executor drives: its bump
        self.view.waiting = state
        self.held = (0.0, 0.0)
        self.view.message = ''  # what the last key did is old news under a new bump
        if self.view.typing is not None:  # a score is typed in a mode no bump ends
            self.view.message = ('a bump waits: finish the score (Enter) or cancel it '
                                 '(Esc), then react')
        self.bump_shown_at = None
        self.dirty = True
        self.redraw()  # at once: the person reacts to what the screen shows
        return None

    def start_manoeuvre(self, i, k):
        """Run a reaction, and show that the robot is reacting."""
        super().start_manoeuvre(i, k)
        self.view.reacting = self.active is not None

    def manoeuvre_done(self):
        """Show on the screen that the reaction ended."""
        self.view.reacting = False
        self.dirty = True

    def idle_command(self):
        """Cruise if asked to, else hold the last driving key's twist (None: let go)."""
        if not self.in_control():
            self.held = (0.0, 0.0)
            return None
        if self.view.waiting is not None:
            return (0.0, 0.0)
        return (self.settings.forward_speed, 0.0) if self.view.cruising else self.held

    def publish(self, v, w, until=None):
        """Publish, and show what the robot is told."""
        super().publish(v, w, until)
        if (v, w) != self.view.command:
            self.view.command = (float(v), float(w))
            self.dirty = True

    # -- keys ------------------------------------------------------------------------
    def read_keys(self):
        """Handle every key waiting on the terminal (unbuffered, never blocking)."""
        fd = self.stream.fileno()
        data = self.pending_keys
        while select.select([fd], [], [], 0.0)[0]:
            chunk = os.read(fd, 64)
            if not chunk:
                break
            data += chunk.decode(errors='replace')
        self.pending_keys = ''
        n = 0
        while n < len(data):
            if data[n] != '\x1b':
                self.on_key(data[n])
                n += 1
                continue
            seq = data[n:n + 3]
            if seq in ARROWS:
                self.on_key(ARROWS[seq])
                n += 3
            elif seq in ('\x1b[', '\x1bO'):
                self.pending_keys = seq  # the rest comes with the next read
                n += len(seq)
            elif seq[1:2] in ('[', 'O'):  # another escape sequence: F-keys, Home, ...
                end = n + 2
                while end < len(data) and not data[end].isalpha() and data[end] != '~':
                    end += 1
                self.view.message = 'that key does nothing here (h: help)'
                self.dirty = True
                n = end + 1
            else:
                self.on_key('\x1b')  # Esc alone
                n += 1

    def end_presentation(self):
        """``e``: have the recorder end the presentation now, so it can be scored."""
        if not self.end_client.service_is_ready():
            self.view.message = f'no recorder answers at {self.end_client.srv_name}'
            return
        self.view.message = 'ending the presentation...'
        future = self.end_client.call_async(Trigger.Request())
        future.add_done_callback(self.presentation_ended)

    def presentation_ended(self, future):
        """Say what the recorder did with ``e``."""
        try:
            response = future.result()
            self.view.message = printable(response.message)[:100]
        except Exception as e:  # the recorder went away mid-call
            self.view.message = f'the recorder did not answer ({type(e).__name__})'
        self.dirty = True

    def unkept_on_quit(self):
        """
        Say what quitting now would not keep, or ''.

        With ``operator_score`` a presentation is kept with its score, or with every
        reaction scored: one that waits for its score, or is still running, is lost.
        """
        view = self.view
        if not view.scores or view.recording is None:
            return ''
        if view.score_wanted:
            return f'presentation {score_for(view) + 1} waits for its score (s)'
        decisions = view.recording.get('decisions', 0)
        if decisions > 0 and view.recording.get('scored', 0) < decisions:
            return (f'presentation {view.recording.get("index", 0) + 1} is unfinished: e ends it '
                    'to score it')
        return ''

    def on_key(self, key):
        """Handle one key press; every key says on screen what it did."""
        view = self.view
        self.dirty = True
        if key != 'q':
            self.quit_armed = ''
        if view.typing is None and (key in MOVES or key == 'c' or key.isdigit()):
            self.last_key = time.monotonic()  # a driving key takes the robot
        if view.typing is not None:
            self.on_score_key(key)
            return
        if key.isdigit() and 1 <= int(key) <= len(self.decisions):
            k = int(key) - 1
            if view.waiting is None:
                view.message = f'no bump to react to ({self.decisions[k]} not run)'
                return
            if self.bump_shown_at is None or \
                    time.monotonic() - self.bump_shown_at < REACTION_GRACE:
                view.message = (f'{key} came with the bump, before it was on screen: '
                                'press your reaction again')
                return
            state, view.waiting = view.waiting, None
            self.start_manoeuvre(state, k)
            if self.active is None:  # no odometry to close the reaction on
                view.waiting = state
                view.message = (f'no odometry: {self.decisions[k]} cannot run; the bump '
                                'waits')
                return
            view.last_reaction = f'{self.states[state]} -> {self.decisions[k]}'
            view.message = f'reacting: {view.last_reaction}'
        elif key in MOVES or key == 'c':
            if view.waiting is not None:
                view.message = ('a bump waits: react first with 1..'
                                f'{len(self.decisions)} (key ignored)')
            elif key in MOVES and self.active is not None:
                # steering now would turn the reaction into another one than chosen
                view.message = (f'reacting: {view.last_reaction}; driving keys are '
                                'ignored until it ends')
            elif key == 'c':
                view.cruising = not view.cruising
                self.held = (0.0, 0.0)
                view.message = f'cruise {"on" if view.cruising else "off"}'
            else:
                lin, ang = MOVES[key]
                view.cruising = False
                self.held = (lin * self.settings.forward_speed, ang * self.settings.turn_rate)
                view.message = ''
        elif key == 'r':
            self.on_hand_over_key()
        elif key == 'e' and view.scores:
            self.end_presentation()
        elif key == 's' and view.scores:
            view.typing = ''
            view.message = ''
        elif key in REACTION_SCORES and view.scores:
            value = REACTION_SCORES[key]
            self.reaction_score_pub.publish(Float64(data=value))
            view.message = (f'last reaction ({view.last_reaction or "none yet"}) scored '
                            f'{value:+g}')
        elif key == 'h':
            view.help = not view.help
        elif key == '\x1b':
            view.message = ''
        elif key in '\r\n':
            view.message = ('Enter does nothing here' + (' (s: score)' if view.scores
                                                         else '') + '; h: help')
        elif key == 'q':
            unkept = self.unkept_on_quit()
            if unkept and unkept != self.quit_armed:  # asked again once it is another
                self.quit_armed = unkept
                view.message = unkept + '; q again quits without it (lost)'
                return
            view.message = 'quitting'
            self.context.try_shutdown()
        else:
            view.message = f'unknown key {key!r} (h: help)'

    def on_score_key(self, key):
        """Edit the score being typed: digits, Backspace, Esc, Enter."""
        view = self.view
        if key in '\r\n':
            text, view.typing = view.typing, None
            self.send_score(text)
        elif key == '\x1b':
            view.typing, view.message = None, 'score cancelled'
        elif key in '\x7f\x08':
            view.typing = view.typing[:-1]
        elif key in '0123456789.-':
            view.typing += key
        else:
            view.message = f'{key!r} is not part of a number (Esc cancels)'

    def send_score(self, text):
        try:
            value = float(text)
        except ValueError:
            self.view.message = f'not a number: {text!r}'
            return
        if not math.isfinite(value):
            self.view.message = f'not a finite number: {text!r}'
            return
        self.score_pub.publish(Float64(data=value))
        self.view.message = f'score {value:g} sent'

    def terminal_size(self):
        """Return the terminal's (columns, rows); the default where it does not say."""
        try:
            cols, rows = os.get_terminal_size(self.out.fileno())
        except (OSError, ValueError, AttributeError):
            return DEFAULT_SIZE
        return (cols, rows) if cols > 0 and rows > 0 else DEFAULT_SIZE

    def redraw(self):
        """Redraw the screen in place when something changed (or the terminal's size)."""
        self.sync_executor()  # handed over: the person let go long enough, or took over
        view = self.view
        if self.hand_back() != view.hand_back:  # release_after is writable
            view.hand_back, self.dirty = self.hand_back(), True
        connected = time.monotonic() - self.last_odom < LINK_TIMEOUT
        view.forward_speed, view.turn_rate = self.settings.forward_speed, self.settings.turn_rate
        if connected != view.connected:
            view.connected, self.dirty = connected, True
        factor = None
        if self.get_parameter('use_sim_time').value:
            self.clock_rate.add(time.monotonic(), self.now())
            factor = self.clock_rate.factor()
        old = view.time_factor
        if (factor is None) != (old is None) or (
                factor is not None and abs(factor - old) >= 0.15):  # no flicker
            view.time_factor, self.dirty = factor, True
        size = self.terminal_size()
        if size != self.size:
            self.size, self.dirty = size, True
        if self.dirty:
            self.dirty = False
            self.out.write(screen(view, size))
            self.out.flush()
            if view.waiting is not None and self.bump_shown_at is None:
                self.bump_shown_at = time.monotonic()


def share(field, value):
    """Return ``value`` (a number, or a diagnostics string) as a float in [0, 1]."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        out = math.nan
    if not 0.0 <= out <= 1.0:  # NaN is not either
        raise InputError(field, str(value)[:20], 'must be a share (a probability) in [0, 1]')
    return out


def main(args=None):
    """Run keyboard_teleop in a terminal; without one, say so and exit with 1."""
    if not sys.stdin.isatty():
        sys.stderr.write('keyboard_teleop: needs a terminal, but stdin is not one (started '
                         'by a launcher?). Run it in a terminal: ros2 run bumper_mdp '
                         'keyboard_teleop\n')
        return 1
    import termios
    import tty
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd)
        return run(KeyboardTeleop, args)  # 2: it could not start (it said why)
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)


if __name__ == '__main__':
    sys.exit(main())
