"""
Cut a stream of bumps and odometry into presentations (no ROS).

What the teleop recorder does, as plain code: each reaction is classified into a
decision by its heading change from the bump until the robot drives forward again;
every ``bumps_per_presentation`` bumps (or between ``start()`` and ``end()``) the
steps so far become one presentation, whose payoff is, by ``payoff``:

* ``useful_path``: forward travel in metres, back-up manoeuvres excluded;
* ``coverage``: newly covered area in m^2;
* ``operator_score``: the score the operator gives at the end of the presentation.

With a path or an area each step has its payoff too (``step_payoffs``): what it
travelled or covered from its bump to the next; they add up to the total. With a
score the operator may also score single reactions (``score_reaction``): those are
the payoffs of their steps, a reaction left unscored is a step without one, and the
presentation's score is its total, the scored reactions' included. A presentation
whose every reaction was scored needs no score of its own: it is their sum.

Odometry and bumps arrive on different topics, so they are matched by their stamps,
not by arrival order: a presentation ending at a bump stamped ``t`` is finished
when odometry stamped at or after ``t`` has arrived, and a bump that comes while the
reaction to the one before is still open waits for that odometry too, so that what
the robot did in between is known before it is judged.

Nothing is guessed. A bump nobody reacted to (the robot did not move from it to
the next bump) is no decision: the presentation ends there (``ended_by: bump
without reaction``); the same bumper again within ``bump_debounce`` s with no motion
is the same contact, not a new bump (counted in ``repeated_bumps``). A reaction
whose turn lies between two decisions' angles (``classify_reaction``) is no
decision either: the presentation ends at its bump (``ended_by: unclear
reaction``, with the turn in ``unclear_turn``). With ``discover`` (reaction
discovery) every turn is a reaction: each presentation records the turn driven in
``turns`` and the nearest named decision in ``decisions``, and no turn is unclear.
With a ``context`` (:mod:`bumper_mdp.mdp.context`), a bump names its zone and its
state is the zone under the context observed: the leg is the useful path since the
bump before, on the odometry up to the bump.
"""

from collections import deque
from dataclasses import dataclass, field
import math
from typing import Deque, Dict, List, Optional, Sequence, Set, Tuple

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import PAYOFF_KINDS, Presentation
from bumper_mdp.mdp.angles import wrap_angle
from bumper_mdp.mdp.context import ContextStates, DEFAULT_CONTEXT, forward_path, Observation
from bumper_mdp.robot.reactions import classify_reaction, UNCLEAR_MARGIN

#: The same bumper again within this long, with no motion, is the same contact (s);
#: base_sim debounces its contacts by the same time.
DEFAULT_DEBOUNCE = 0.25
#: Bumps per presentation, the recorder's and every node's that counts them.
DEFAULT_BUMPS = 30
#: Bumps kept waiting for odometry; one more means odometry is lost.
MAX_WAITING = 64


@dataclass
class Reaction:
    """The reaction to a bump, from the bump until the robot drives forward again."""

    t: float              # the bump's stamp, s
    state: int            # 0-based state bumped
    started: bool = False  # backed up or turned since
    decided_by: Optional[str] = None  # the velocity source driving when it started


@dataclass
class OpenPresentation:
    """A presentation being recorded, or closed and waiting for its payoff."""

    t_start: float
    coverage_start: float
    states: List[int] = field(default_factory=list)  # 0-based, one more than decisions
    times: List[float] = field(default_factory=list)  # stamp of each state's bump
    decisions: List[int] = field(default_factory=list)  # 0-based
    decided_by: List[Optional[str]] = field(default_factory=list)  # source per decision
    turns: List[float] = field(default_factory=list)    # rad, the turn of each decision
    useful: List[float] = field(default_factory=list)   # useful path at each bump, once known
    covered: List[float] = field(default_factory=list)  # covered area at each bump
    #: decision number -> the operator's score
    scores: Dict[int, float] = field(default_factory=dict)
    t_end: Optional[float] = None
    payoff: Optional[float] = None
    ended_by: str = 'bumps'  # or 'service', 'bump without reaction', 'odometry lost',
    #                          'unclear reaction'
    unclear_turn: Optional[float] = None  # rad, the turn that was no decision
    end_pending: bool = False  # ended by service before its last decision's outcome


@dataclass(frozen=True)
class Finished:
    """A presentation with its payoff, numbered in the order finished (0-based)."""

    presentation: Presentation
    t_start: float
    t_end: float
    index: int
    ended_by: str = 'bumps'
    decided_by: Optional[Tuple[Optional[str], ...]] = None  # per decision; None: never told
    unclear_turn: Optional[float] = None  # rad, with ended_by 'unclear reaction'


class PresentationCutter:
    """Feed ``bump``, ``odom``, ``coverage`` and ``score``; collect ``finished``."""

    def __init__(self, states: Sequence[str], decisions: Sequence[str],
                 turn_angles: Sequence[float], bumps_per_presentation: int = DEFAULT_BUMPS,
                 payoff: str = 'useful_path', debounce: float = DEFAULT_DEBOUNCE,
                 discover: bool = False, context: str = DEFAULT_CONTEXT) -> None:
        if payoff not in PAYOFF_KINDS:
            raise InputError('payoff', payoff, f'must be one of {list(PAYOFF_KINDS)}')
        if bumps_per_presentation < 0:
            raise InputError('bumps_per_presentation', bumps_per_presentation,
                             'must be >= 1, or 0 for start/end by service')
        #: the states: the bumper zones (``states``) times the context's labels; a bump
        #: names its zone, and its state is the zone's under the context observed
        self.context = ContextStates.of(tuple(states), context)
        self.states, self.decisions = self.context.names, tuple(decisions)
        self.turn_angles = list(turn_angles)
        self.per_presentation = int(bumps_per_presentation)
        #: Reaction discovery: every turn is a reaction, recorded in ``turns``; its
        #: decision is the nearest named one, and no turn is unclear.
        self.discover = bool(discover)
        self.payoff_kind = payoff
        self.kind = PAYOFF_KINDS[payoff]  # what it measures, and how it is had
        self.recording = self.per_presentation > 0  # manual mode waits for start()
        self.finished: List[Finished] = []   # in order
        #: (t, useful path so far, yaw)
        self._odom: Deque[Tuple[float, float, float]] = deque(maxlen=4096)
        self._useful = 0.0
        #: the states bumped so far (0-based)
        self.seen: Set[int] = set()
        #: the zone of the last bump taken, and the useful path at it: the leg's start
        self._previous: Optional[Tuple[int, Optional[float]]] = None
        self._last_pose: Optional[Tuple[float, float, float]] = None
        self._coverage = 0.0
        self._reaction: Optional[Reaction] = None  # to the last bump, until it is decided
        self._current: Optional[OpenPresentation] = None   # being recorded
        self._closing: List[OpenPresentation] = []  # waiting for odometry or a score
        self.count = 0
        self.debounce = float(debounce)
        #: (state, t) of bumps waiting for odometry up to t
        self._waiting: Deque[Tuple[str, float]] = deque()
        #: Bumps taken for the contact before them (no motion, within the debounce).
        self.repeated_bumps = 0
        #: The velocity source driving now (``cmd_vel_mux``'s ``cmd_vel_source``):
        #: each decision is marked with the one driving when its reaction started.
        self.source: Optional[str] = None
        self._sources_heard = False

    # -- inputs --------------------------------------------------------------------------
    def odom(self, t: float, x: float, y: float, yaw: float, v: float, w: float) -> None:
        """Take one odometry sample (stamp s, pose, twist)."""
        if self._last_pose is not None:
            self._useful += forward_path(self._last_pose, (x, y, yaw))
        self._last_pose = (x, y, yaw)
        self._odom.append((t, self._useful, yaw))
        self._resolve(self._current)
        while self._waiting and self._waiting[0][1] <= t:
            self._take_bump(*self._waiting.popleft())
        r = self._reaction
        if r is not None and t > r.t:
            if v < 0.0 or w != 0.0:
                if not r.started:
                    r.decided_by = self.source
                r.started = True
            elif r.started and v > 0.0:
                self._decide(yaw)
        self._try_close()

    def set_source(self, name: Optional[str]) -> None:
        """
        Take the name of the velocity source driving now ('' or None: nobody).

        While nobody drives the robot stops, so no reaction starts then; a source
        that falls silent for a moment (a busy machine at a high real-time factor)
        leaves the last one that drove as the one that decides.
        """
        if name is not None and (not isinstance(name, str) or len(name) > 100):
            raise InputError('cmd_vel_source', name, 'must be a name of at most 100 '
                             'characters')
        self.source = name or self.source
        self._sources_heard = True

    def coverage(self, area: float) -> None:
        """Take the covered area so far (m^2)."""
        self._coverage = float(area)

    def score(self, value: float) -> None:
        """Take the operator's score for the presentation waiting for one."""
        if not math.isfinite(value):
            raise InputError('operator_score', value, 'must be a finite number')
        for c in self._closing:
            if c.payoff is None and self.kind.scored:
                c.payoff = float(value)
                break
        else:
            raise InputError('operator_score', value, 'no presentation is waiting for a '
                             'score')
        self._try_close()

    def score_reaction(self, value: float) -> int:
        """
        Take the operator's score of the last reaction decided; returns its 0-based step.

        The last one of the presentation being recorded, or, while none is decided in it
        yet, of the last one that ended and waits for its score. Scoring it again
        replaces the score.
        """
        if not math.isfinite(value):
            raise InputError('reaction_score', value, 'must be a finite number')
        if not self.kind.scored:
            raise InputError('reaction_score', value, f'the payoff is {self.payoff_kind}, '
                             'not operator_score')
        for c in [self._current] + self._closing[::-1]:
            if c is not None and c.decisions and (c is self._current or c.payoff is None):
                n = len(c.decisions) - 1
                c.scores[n] = float(value)
                if c is not self._current:
                    self._try_close()
                return n
        raise InputError('reaction_score', value, 'no reaction to score yet')

    def check_bump(self, state: str, t: float) -> None:
        """Refuse a bump that cannot be taken (InputError naming the field); changes nothing."""
        if state not in self.context.zones:
            raise InputError('bumper.frame_id', state, f'unknown state, expected one of '
                             f'{list(self.context.zones)}')
        if not math.isfinite(t):
            raise InputError('bumper.header.stamp', t, 'must be finite')

    def bump(self, state: str, t: float) -> None:
        """
        Take a bump in ``state`` (a name) stamped ``t``.

        While the reaction to the last bump is open, it waits for the odometry up to
        ``t`` (:meth:`odom` takes it then); more than ``MAX_WAITING`` waiting mean
        odometry is lost.
        """
        self.check_bump(state, t)
        if self._waiting or (self._reaction is not None and
                             (not self._odom or self._odom[-1][0] < t)):
            self._waiting.append((state, t))
            if len(self._waiting) > MAX_WAITING:
                self._cut('odometry lost')
                while len(self._waiting) > 1:  # from the newest on: a new presentation
                    self._waiting.popleft()
                self._take_bump(*self._waiting.popleft())
            return
        self._take_bump(state, t)

    def _take_bump(self, state: str, t: float) -> None:
        """Take a bump once the odometry up to it is in (or cannot come)."""
        zone = self.context.zones.index(state)
        r = self._reaction
        if r is not None and self._lost_since(r, t):
            self._cut('odometry lost')  # what the robot did is unknown: not guessed
        elif r is not None and self._still_since(r, t):
            if self.context.zone(r.state) == zone and t - r.t < self.debounce:
                self.repeated_bumps += 1  # the same contact, reported twice
                return
            self._cut('bump without reaction')  # odometry up to it: no motion at all
        elif r is not None:  # bumped again before driving on: decide now
            self._decide(self._yaw_at(t))
        i = self._observe(zone, t)
        if self._current is not None:
            self._current.states.append(i)
            self._current.times.append(t)
            self._current.covered.append(self._coverage)
            if self._current.end_pending:
                self._current.ended_by = 'service'
                self._close(t)
            elif self.per_presentation and \
                    len(self._current.decisions) >= self.per_presentation:
                self._close(t)
        if self._current is None and self.recording:
            self._current = OpenPresentation(t, self._coverage, [i], [t],
                                             covered=[self._coverage])
        if self._current is not None:
            self._reaction = Reaction(t, i)

    def _observe(self, zone: int, t: float) -> int:
        """
        Return the state of a bump in ``zone`` at ``t``: the zone under its context.

        The leg is read on the odometry up to ``t``, or on the newest if that has not
        come yet (a sample short at most: the bump overtook it).
        """
        useful = self._useful_at(t)
        if useful is None and self._odom:
            useful = self._useful
        before, self._previous = self._previous, (zone, useful)
        leg = None if before is None or before[1] is None or useful is None \
            else useful - before[1]
        i = self.context.state(Observation(zone, leg, None if before is None else before[0]))
        self.seen.add(i)
        return i

    # -- what is being recorded ---------------------------------------------------------
    @property
    def current(self) -> Optional[OpenPresentation]:
        """Return the :class:`OpenPresentation` being recorded, or None."""
        return self._current

    @property
    def closing(self) -> Tuple[OpenPresentation, ...]:
        """Return the presentations that ended and wait for their payoff."""
        return tuple(self._closing)

    @property
    def unscored(self) -> Tuple[OpenPresentation, ...]:
        """Return the presentations that ended and wait for the operator's score."""
        return tuple(c for c in self._closing if c.payoff is None) if self.kind.scored \
            else ()

    @property
    def waiting_for_score(self) -> bool:
        """Whether a presentation ended and waits for the operator's score."""
        return bool(self.unscored)

    # -- service mode --------------------------------------------------------------------
    def start(self) -> None:
        """Begin a presentation at the next bump (service mode)."""
        if self._current is not None:
            raise InputError('start_presentation', len(self._current.decisions),
                             'a presentation is already running')
        self.recording = True

    def end(self) -> bool:
        """
        End the running presentation at its last decided bump (service mode).

        Returns whether it ended now. Called while the robot drives on from its last
        decision, whose outcome (the state of the next bump) is not known yet, it ends
        at that next bump instead, which is its last state; a reaction still running is
        no decision.
        """
        cur = self._current
        if cur is None or not cur.decisions:
            raise InputError('end_presentation', None if cur is None else 0,
                             'no presentation with at least one decision is running')
        self.recording = self.per_presentation > 0
        n = len(cur.decisions)
        if len(cur.times) <= n:  # its last decision's next bump has not come yet
            cur.end_pending = True
            return False
        self._waiting.clear()  # bumps after its end belong to no presentation
        del cur.states[n + 1:]
        self._reaction = None
        cur.ended_by = 'service'
        self._close(cur.times[n])
        return True

    def stop(self, reason: str = 'quit') -> bool:
        """
        End the running presentation as the recording stops; returns whether it kept one.

        It ends at its last bump whose decision's outcome is known (``ended_by``:
        ``reason``): a reaction still running, or the robot driving on from its last
        decision, is no transition yet. With no decision it is dropped.
        """
        cur = self._current
        if cur is None:
            return False
        n = min(len(cur.decisions), len(cur.states) - 1)
        if n == 0:
            self._current = None
            return False
        for values in (cur.decisions, cur.turns, cur.decided_by):
            del values[n:]
        cur.scores = {k: v for k, v in cur.scores.items() if k < n}
        del cur.states[n + 1:]
        self._reaction = None
        self._waiting.clear()
        cur.ended_by = reason
        self._close(cur.times[n])
        return True

    # -- internals -----------------------------------------------------------------------
    def _sample_at(self, t: float) -> Optional[Tuple[float, float, float]]:
        """Return the last odometry sample stamped at or before ``t`` (None if none is)."""
        for sample in reversed(self._odom):  # newest first: t is nearly always recent
            if sample[0] <= t:
                return sample
        return None

    def _yaw_at(self, t: float) -> float:
        sample = self._sample_at(t)
        if sample is not None:
            return sample[2]
        return self._odom[-1][2] if self._odom else 0.0

    def _useful_at(self, t: float) -> Optional[float]:
        """Return the useful path at ``t``, or None until odometry up to ``t`` arrived."""
        if not self._odom or self._odom[-1][0] < t:
            return None
        sample = self._sample_at(t)
        return (sample if sample is not None else self._odom[0])[1]

    def _resolve(self, cur: Optional[OpenPresentation]) -> None:
        """
        Read the useful path at each of a presentation's bumps as soon as odometry has it.

        Done early, while those samples are still in the (bounded) odometry history: a
        presentation can last far longer than the history does.
        """
        while cur is not None and len(cur.useful) < len(cur.times):
            value = self._useful_at(cur.times[len(cur.useful)])
            if value is None:
                return
            cur.useful.append(value)

    def _decide(self, yaw: float) -> None:
        r, self._reaction = self._reaction, None
        if self._current is None or r is None:
            return
        turn = wrap_angle(yaw - self._yaw_at(r.t))
        k = classify_reaction(turn, self.turn_angles,
                              margin=0.0 if self.discover else UNCLEAR_MARGIN)
        if k is None:  # between two decisions: refuse to guess
            self._reaction = r
            self._cut('unclear reaction', turn)
            return
        if len(self._current.decisions) < len(self._current.states):
            self._current.decisions.append(k)
            self._current.turns.append(turn)
            self._current.decided_by.append(r.decided_by if r.started else self.source)

    def _still_since(self, r: Reaction, t: float) -> bool:
        """
        Whether the robot neither reacted nor moved from the bump ``r`` to ``t``.

        Odometry up to ``t`` must be in. A reaction can leave no twist in sampled
        odometry (its commands all fell between two steps of a busy simulator), but
        the robot then drove on: useful path or heading changed.
        """
        if r.started or not self._odom or self._odom[-1][0] < t:
            return False
        now, then = self._useful_at(t), self._useful_at(r.t)
        moved = 0.0 if now is None or then is None else now - then  # both in: t >= r.t
        turned = abs(wrap_angle(self._yaw_at(t) - self._yaw_at(r.t)))
        return moved < 1e-3 and turned < 1e-3

    def _lost_since(self, r: Reaction, t: float) -> bool:
        """
        Whether odometry from the bump ``r`` up to ``t`` was lost, though later came.

        A recorder that fell behind and had its queue overwritten; the heading then
        read at ``t`` would be one from before the reaction, a wrong decision.
        """
        if not self._odom or self._odom[-1][0] < t:
            return False  # (a reaction 'started' by samples after t tells nothing of t)
        sample = self._sample_at(t)  # the newest up to t: none after the bump means lost
        return sample is None or sample[0] <= r.t

    def _cut(self, reason: str, turn: Optional[float] = None) -> None:
        """
        End the presentation at the last bump (``reason``: ``ended_by``).

        The teleop restarted (no reaction), or its odometry was lost: the
        presentation ends at that bump, which is its last state, so every
        transition it records happened; with no decision at all it is dropped. The
        new bump starts the next one.
        """
        cur, self._reaction = self._current, None
        if cur is None:
            return
        if not cur.decisions:
            self._current = None
            return
        del cur.states[len(cur.decisions) + 1:]
        cur.ended_by, cur.unclear_turn = reason, turn
        self._close(cur.times[len(cur.decisions)])

    def _close(self, t_end: float) -> None:
        cur, self._current = self._current, None
        assert cur is not None  # only the presentation being recorded is closed
        cur.t_end = t_end
        cur.payoff = (self._coverage - cur.coverage_start
                      if self.kind.measured == 'area' else None)
        self._closing.append(cur)
        self._try_close()

    def _try_close(self) -> None:
        while self._closing:
            c = self._closing[0]
            n = len(c.decisions)
            at_bumps: Optional[List[float]] = None  # the value at each bump, then at the end
            if self.kind.measured == 'path':
                self._resolve(c)
                if len(c.useful) <= n:
                    return
                c.payoff = c.useful[n] - c.useful[0]
                at_bumps = c.useful[:n + 1]
            elif self.kind.measured == 'area' and c.payoff is not None:
                at_bumps = c.covered[:n] + [c.coverage_start + c.payoff]
            elif c.payoff is None and n and len(c.scores) == n:  # all scored: their sum
                c.payoff = math.fsum(c.scores.values())
            if c.payoff is None:
                return
            self._closing.pop(0)
            steps: Optional[Tuple[Optional[float], ...]] = None
            if self.kind.scored and c.scores:
                steps = tuple(c.scores.get(k) for k in range(n))
            elif at_bumps is not None:  # from the value at each bump to the steps' payoffs
                diffs = [b - a for a, b in zip(at_bumps, at_bumps[1:])]
                # an area that shrank (a world reset): the total only; else what rounding
                # made a hair below 0 is 0
                steps = None if min(diffs) < -1e-9 else tuple(max(v, 0.0) for v in diffs)
            p = Presentation(tuple(c.states), tuple(c.decisions), c.payoff,
                             self.kind.nonnegative, step_payoffs=steps,
                             turns=tuple(c.turns) if self.discover else None)
            try:
                p.check(len(self.states), len(self.decisions))
            except InputError as e:  # dropped, so the ones after it are not held up
                raise InputError('presentation', c.t_start, f'dropped: {e}') from None
            by = tuple(c.decided_by) if self._sources_heard else None
            assert c.t_end is not None  # it was closed
            self.finished.append(Finished(p, c.t_start, c.t_end, self.count, c.ended_by, by,
                                          c.unclear_turn))
            self.count += 1
