"""
Reactions: the manoeuvre of each decision, and classifying what a robot did into one.

A decision is "back up, then turn by ``turn_angles[k]`` radians" (positive = left,
counter-clockwise, as in REP 103). The executor runs it; the recorder and the
Markov world classify an observed reaction by its net heading change between the
bump and the moment the robot drives forward again, to the nearest turn angle.

A manoeuvre is run in one of two ways. :class:`ClosedLoopRun` (the default, as a
real base's own actions such as the Create 3's ``drive_distance`` and
``rotate_angle``) ends each phase on what the odometry says the robot did: the
back-up once it has moved ``backup_speed * backup_duration`` metres, the turn once
the heading has changed by the angle since the bump. :class:`ManoeuvreRun` times
each phase on the clock, which is exact only where the base does exactly what it is
told when it is told (a lock-stepped simulator).
"""

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple

from bumper_mdp.mdp.angles import wrap_angle

#: A manoeuvre's segment: linear m/s, angular rad/s, duration s (or until, s).
Segment = Tuple[float, float, float]


def reaction_name(angle: float) -> str:
    """Name a reaction for people: ``turn_+135`` (degrees, + = left)."""
    deg = int(round(math.degrees(angle)))
    return 'turn_180' if abs(deg) == 180 else f'turn_{deg:+d}'


def describe_reactions(angles: Sequence[float], states: Sequence[str]) -> str:
    """Show a turn per state to people: ``left_bumper -> turn_-135, right_bumper -> ...``."""
    return ', '.join(f'{s} -> {reaction_name(a)}' for s, a in zip(states, angles))


def classify_turn(angle: float, turn_angles: Sequence[float]) -> int:
    """0-based decision whose turn angle is nearest to the observed heading change."""
    k = classify_reaction(angle, turn_angles, margin=0.0)
    assert k is not None  # with no margin one decision is always nearest
    return k


#: A turn is between two decisions, and no decision, when its distances to their
#: angles differ by less than this share of the angle between them.
UNCLEAR_MARGIN = 0.1


def classify_reaction(angle: float, turn_angles: Sequence[float],
                      margin: float = UNCLEAR_MARGIN) -> Optional[int]:
    """
    Return the 0-based decision of an observed heading change, or None if unclear.

    The nearest turn angle, unless the second nearest is nearly as near: a turn of
    0 between +90 and -90 degrees is as far from both, and no decision was made
    (with the default margin a turn counts from 9 degrees off the middle, for
    +-90 degree decisions). One decision is always clear.
    """
    if len(turn_angles) < 2:
        return 0
    dist = sorted((abs(wrap_angle(angle - a)), k) for k, a in enumerate(turn_angles))
    (d1, k1), (d2, k2) = dist[0], dist[1]
    gap = abs(wrap_angle(turn_angles[k1] - turn_angles[k2]))
    return None if d2 - d1 < margin * gap else k1


@dataclass
class Manoeuvre:
    """Timed segments ``(linear m/s, angular rad/s, duration s)`` of one reaction."""

    segments: List[Segment]

    @property
    def duration(self) -> float:
        """Return the manoeuvre's total duration in seconds."""
        return sum(d for _, _, d in self.segments)

    def command_at(self, t: float) -> Optional[Tuple[float, float]]:
        """Return ``(linear, angular)`` at ``t`` s into the manoeuvre, or None after it."""
        for v, w, d in self.segments:
            if t < d:
                return v, w
            t -= d
        return None


#: How reactions are run: closed on odometry, or timed (a lock-stepped base only).
REACTION_CONTROLS = ('odometry', 'timed')
#: How a run ends: what ``ReactionResult.ended`` says.
DONE, TIMEOUT, ODOMETRY_LOST, CUT = 'done', 'timeout', 'odometry lost', 'cut'
#: ``ReactionResult.ended`` as the number ``reaction_result`` carries (0-based).
ENDINGS = (DONE, TIMEOUT, ODOMETRY_LOST, CUT)


@dataclass(frozen=True)
class OdomSample:
    """One odometry message: its stamp on the driver's clock (s), pose and twist."""

    t: float
    x: float
    y: float
    theta: float     # rad
    v: float = 0.0   # m/s, forward
    w: float = 0.0   # rad/s, + = left


@dataclass(frozen=True)
class ClosedLoop:
    """How a manoeuvre closed on odometry ends its phases: the one home of the defaults."""

    turn_tolerance: float = math.radians(0.5)  # rad: a turn this near its goal is done
    distance_tolerance: float = 0.005         # m: likewise the back-up
    slow_gain: float = 4.0         # 1/s: near the goal turn at slow_gain * what is left
    min_turn_rate: float = 0.2     # rad/s: but never slower
    timeout_factor: float = 3.0    # a phase ends after this many times its nominal time
    timeout_margin: float = 1.0    # s, plus this
    odom_timeout: float = 0.5      # s: odometry older than this is lost
    settle: float = 0.25           # s after the end that the measured turn keeps counting


@dataclass(frozen=True)
class ReactionResult:
    """What one manoeuvre did, measured on the odometry: for ``reaction_result``."""

    commanded_turn: float   # rad
    measured_turn: float    # rad: the heading change from the bump to ``settle`` after the end
    backed_up: float        # m: the distance moved in the back-up
    duration: float         # s, from the bump to the end
    ended: str              # one of ENDINGS

    @property
    def turn_error(self) -> float:
        """Return measured minus commanded turn (rad)."""
        return self.measured_turn - self.commanded_turn


def turn_errors_deg(results: Sequence['ReactionResult']) -> List[float]:
    """
    Return |measured - commanded| turn (degrees) of each ``ReactionResult``.

    Only of the reactions that ended as planned or timed out: one that a new bump or
    a hand-over cut short, or that lost its odometry, never meant to finish its turn.
    """
    return [abs(math.degrees(r.turn_error)) for r in results if r.ended in (DONE, TIMEOUT)]


class MeasuredRun:
    """
    A manoeuvre being run, and what the odometry says it did (``observe``).

    The turn is accumulated from the bump on (a 180 degree turn is not wrapped) and
    keeps counting for ``settle`` s after the end, as the robot comes to rest.
    """

    def __init__(self, manoeuvre: Manoeuvre, start: float, odom: Optional[OdomSample],
                 settle: float) -> None:
        self.manoeuvre, self.start, self.settle = manoeuvre, start, settle
        self.last = odom                  # the latest odometry (None: none yet)
        self.turned = 0.0                 # rad, accumulated since the bump
        self.origin: Tuple[float, float] = (0.0, 0.0) if odom is None else (odom.x, odom.y)
        self.backed_up = 0.0              # m, moved in the back-up
        self.segment = 0                  # 0-based index of the running segment
        self.segment_start = start        # clock s it began
        self.ended: Optional[str] = None
        self.end_time: Optional[float] = None

    @property
    def commanded_turn(self) -> float:
        """Return the manoeuvre's whole turn (rad)."""
        return sum(w * d for _, w, d in self.manoeuvre.segments)

    @property
    def measured(self) -> bool:
        """Whether it has odometry to measure with."""
        return self.last is not None

    def observe(self, odom: OdomSample) -> None:
        """Take an odometry sample (one older than the last is ignored)."""
        if self.last is None:
            self.last, self.origin = odom, (odom.x, odom.y)
            return
        if odom.t < self.last.t:
            return
        self.turned += wrap_angle(odom.theta - self.last.theta)
        if self.ended is None and self.backing_up():
            self.backed_up = math.hypot(odom.x - self.origin[0], odom.y - self.origin[1])
        self.last = odom

    def backing_up(self) -> bool:
        """Whether the running segment is the back-up."""
        segments = self.manoeuvre.segments
        return self.segment < len(segments) and segments[self.segment][1] == 0.0

    def _finish(self, now: float, how: str) -> None:
        self.ended, self.end_time = how, now

    def cut(self, now: float) -> None:
        """End it now (a new bump, a hand-over), as ``cut``."""
        if self.ended is None:
            self._finish(now, CUT)

    def settled(self, now: float) -> bool:
        """Whether ``settle`` s have passed since the end (the measured turn is final)."""
        return self.end_time is not None and now - self.end_time >= self.settle

    def result(self, now: float) -> ReactionResult:
        """Return what the manoeuvre did, measured on the odometry."""
        end = self.end_time if self.end_time is not None else now
        return ReactionResult(self.commanded_turn, self.turned, self.backed_up,
                              end - self.start, self.ended or CUT)


class ManoeuvreRun(MeasuredRun):
    """
    A manoeuvre timed on a clock: what to command now, and until when.

    Each segment lasts its whole duration from the moment its first command is
    given, not from where a fixed schedule put it. A control tick that comes late
    (a busy machine) lengthens the segment it falls in, as the base keeps doing the
    last command it got, but never shortens the next one: a late tick at the end of
    the back-up leaves the turn its full angle. With odometry it measures what the
    robot did, as :class:`ClosedLoopRun` does, but does not act on it.
    """

    def __init__(self, manoeuvre: Manoeuvre, start: float, odom: Optional[OdomSample] = None,
                 settle: float = ClosedLoop.settle) -> None:
        super().__init__(manoeuvre, start, odom, settle)

    def command(self, now: float) -> Optional[Segment]:
        """Return ``(linear, angular, until)`` at clock time ``now``, or None after it."""
        segments = self.manoeuvre.segments
        while self.segment < len(segments):
            v, w, d = segments[self.segment]
            if now - self.segment_start < d:
                return v, w, self.segment_start + d
            self.segment += 1
            self.segment_start = now
        if self.ended is None:
            self._finish(now, DONE)
        return None


class ClosedLoopRun(MeasuredRun):
    """
    A manoeuvre run on odometry: each phase ends on what the robot did.

    The back-up (a segment with v < 0) ends once the robot moved ``|v| * d`` m
    backwards from where the phase began, along its heading there: a robot still
    coasting forward after the bump (a late base, a late odometry) has not backed up
    by that; each turn once the heading, accumulated from the bump
    (so a 180 degree turn is not wrapped), is within ``turn_tolerance`` of the sum
    of the turns so far (one that went past it turns back). Near the goal the turn
    slows down, so that a late odometry message or command costs little overshoot.
    Between odometry messages the pose is extrapolated along the last message's
    twist, for at most ``odom_timeout``. A phase that runs ``timeout_factor`` times
    its nominal time (plus ``timeout_margin``) ends; odometry older than ``odom_timeout`` for three
    calls in a row ends the manoeuvre (the caller stops the robot). Each command
    comes with ``until``: when the goal is reached if the robot does as commanded
    (a lock-stepped simulator integrates that far in one step), at most
    ``odom_timeout`` ahead.
    """

    def __init__(self, manoeuvre: Manoeuvre, start: float, odom: OdomSample,
                 settings: ClosedLoop = ClosedLoop()) -> None:
        super().__init__(manoeuvre, start, odom, settings.settle)
        self.settings = settings
        self.stale_calls = 0
        self.goal_turn = 0.0               # rad: the turns of the segments up to this one
        self.timed_out = False             # a phase ended on its timeout
        self._enter(0)

    @property
    def odom(self) -> OdomSample:
        """Return the latest odometry (a closed run always has some)."""
        assert self.last is not None
        return self.last

    def observe(self, odom: OdomSample) -> None:
        """Take an odometry sample: what the robot did so far."""
        if odom.t >= self.odom.t:
            self.stale_calls = 0
        super().observe(odom)

    def _enter(self, n: int) -> None:
        self.segment = n
        self.origin = (self.odom.x, self.odom.y)
        self.origin_heading = self.odom.theta
        if n < len(self.manoeuvre.segments):
            _, w, d = self.manoeuvre.segments[n]
            self.goal_turn += w * d

    def _estimate(self, now: float) -> Tuple[float, float]:
        """Return (turned rad, moved m forward in this segment) at ``now``, extrapolated."""
        age = min(max(now - self.odom.t, 0.0), self.settings.odom_timeout)
        turned = self.turned + self.odom.w * age
        x = self.odom.x + self.odom.v * age * math.cos(self.odom.theta)
        y = self.odom.y + self.odom.v * age * math.sin(self.odom.theta)
        h = self.origin_heading
        return turned, (x - self.origin[0]) * math.cos(h) + (y - self.origin[1]) * math.sin(h)

    def _finish(self, now: float, how: str) -> None:
        super()._finish(now, how)
        self.segment = len(self.manoeuvre.segments)

    def command(self, now: float) -> Optional[Tuple[float, float, float]]:
        """Return ``(linear, angular, until)`` at ``now``, or None once it ended."""
        s = self.settings
        segments = self.manoeuvre.segments
        if self.ended is not None:
            return None
        if now - self.odom.t > s.odom_timeout:
            self.stale_calls += 1
            if self.stale_calls >= 3:
                self._finish(now, ODOMETRY_LOST)
                return None
            return 0.0, 0.0, now  # wait for the odometry a clock jump outran
        while self.segment < len(segments):
            v, w, d = segments[self.segment]
            turned, moved = self._estimate(now)
            cmd = self._phase_command(now, v, w, d, turned, moved)
            if cmd is not None:
                if now - self.segment_start <= s.timeout_factor * d + s.timeout_margin:
                    return cmd
                self.timed_out = True
            self.segment_start = now
            self._enter(self.segment + 1)
        self._finish(now, TIMEOUT if self.timed_out else DONE)
        return None

    def _phase_command(self, now: float, v: float, w: float, d: float, turned: float,
                       moved: float) -> Optional[Segment]:
        """Return the segment's command, or None when its goal is reached."""
        s = self.settings
        if w == 0.0:
            goal = abs(v) * d
            moved *= math.copysign(1.0, v)  # the way it goes: the other way is no progress
            if goal == 0.0 or moved >= goal - s.distance_tolerance:
                return None
            return v, 0.0, min(now + (goal - moved) / abs(v), now + s.odom_timeout)
        left = self.goal_turn - turned  # past the goal: turn back
        if abs(left) <= s.turn_tolerance:
            return None
        rate = min(abs(w), max(s.min_turn_rate, s.slow_gain * abs(left)))
        return 0.0, math.copysign(rate, left), min(now + abs(left) / rate,
                                                   now + s.odom_timeout)


#: The default names: the bumper zones (states) and the reactions (decisions).
DEFAULT_STATES = ('left_bumper', 'right_bumper')
DEFAULT_DECISIONS = ('back_turn_left', 'back_turn_right')


@dataclass(frozen=True)
class ManoeuvreSettings:
    """How the robot cruises and reacts: the one home of the defaults."""

    forward_speed: float = 0.25        # m/s, between manoeuvres
    backup_speed: float = 0.2          # m/s
    backup_duration: float = 0.5       # s
    turn_rate: float = 2.0             # rad/s, turning in place
    turn_angles: Tuple[float, ...] = (math.pi / 2, -math.pi / 2)  # rad per decision, + = left

    def of(self, decision: int) -> Manoeuvre:
        """Return the :class:`Manoeuvre` of a 0-based decision."""
        return manoeuvre(self.turn_angles[decision], self.backup_speed,
                         self.backup_duration, self.turn_rate)


DEFAULT_MANOEUVRE = ManoeuvreSettings()


def manoeuvre(turn_angle: float, backup_speed: float, backup_duration: float,
              turn_rate: float) -> Manoeuvre:
    """Back up straight for ``backup_duration`` s, then turn in place by ``turn_angle``."""
    segments: List[Segment] = []
    if backup_duration > 0.0 and backup_speed > 0.0:
        segments.append((-abs(backup_speed), 0.0, backup_duration))
    if turn_angle != 0.0:
        segments.append((0.0, math.copysign(abs(turn_rate), turn_angle),
                         abs(turn_angle) / abs(turn_rate)))
    return Manoeuvre(segments)
