"""
Reactions: the manoeuvre of each decision, and classifying what a robot did into one.

A decision is "back up, then turn by ``turn_angles[k]`` radians" (positive = left,
counter-clockwise, as in REP 103). The executor runs it; the recorder and the
Markov world classify an observed reaction by its net heading change between the
bump and the moment the robot drives forward again, to the nearest turn angle.
"""

from dataclasses import dataclass
import math

from bumper_mdp.mdp.angles import wrap_angle


def reaction_name(angle):
    """Name a reaction for people: ``turn_+135`` (degrees, + = left)."""
    deg = int(round(math.degrees(angle)))
    return 'turn_180' if abs(deg) == 180 else f'turn_{deg:+d}'


def describe_reactions(angles, states):
    """Show a turn per state to people: ``left_bumper -> turn_-135, right_bumper -> ...``."""
    return ', '.join(f'{s} -> {reaction_name(a)}' for s, a in zip(states, angles))


def classify_turn(angle, turn_angles):
    """0-based decision whose turn angle is nearest to the observed heading change."""
    return classify_reaction(angle, turn_angles, margin=0.0)


#: A turn is between two decisions, and no decision, when its distances to their
#: angles differ by less than this share of the angle between them.
UNCLEAR_MARGIN = 0.1


def classify_reaction(angle, turn_angles, margin=UNCLEAR_MARGIN):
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

    segments: list

    @property
    def duration(self):
        """Return the manoeuvre's total duration in seconds."""
        return sum(d for _, _, d in self.segments)

    def command_at(self, t):
        """Return ``(linear, angular)`` at ``t`` s into the manoeuvre, or None after it."""
        for v, w, d in self.segments:
            if t < d:
                return v, w
            t -= d
        return None


class ManoeuvreRun:
    """
    A manoeuvre being run on a clock: what to command now, and until when.

    Each segment lasts its whole duration from the moment its first command is
    given, not from where a fixed schedule put it. A control tick that comes late
    (a busy machine) lengthens the segment it falls in, as the base keeps doing the
    last command it got, but never shortens the next one: a late tick at the end of
    the back-up leaves the turn its full angle.
    """

    def __init__(self, manoeuvre, start):
        self.manoeuvre = manoeuvre
        self.segment = 0             # 0-based index of the running segment
        self.segment_start = start   # clock s its first command was given

    def command(self, now):
        """Return ``(linear, angular, until)`` at clock time ``now``, or None after it."""
        segments = self.manoeuvre.segments
        while self.segment < len(segments):
            v, w, d = segments[self.segment]
            if now - self.segment_start < d:
                return v, w, self.segment_start + d
            self.segment += 1
            self.segment_start = now
        return None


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
    turn_angles: tuple = (math.pi / 2, -math.pi / 2)  # rad per decision, + = left

    def of(self, decision):
        """Return the :class:`Manoeuvre` of a 0-based decision."""
        return manoeuvre(self.turn_angles[decision], self.backup_speed,
                         self.backup_duration, self.turn_rate)


DEFAULT_MANOEUVRE = ManoeuvreSettings()


def manoeuvre(turn_angle, backup_speed, backup_duration, turn_rate):
    """Back up straight for ``backup_duration`` s, then turn in place by ``turn_angle``."""
    segments = []
    if backup_duration > 0.0 and backup_speed > 0.0:
        segments.append((-abs(backup_speed), 0.0, backup_duration))
    if turn_angle != 0.0:
        segments.append((0.0, math.copysign(abs(turn_rate), turn_angle),
                         abs(turn_angle) / abs(turn_rate)))
    return Manoeuvre(segments)
