"""
What ``keyboard_teleop`` shows: one fixed screen, redrawn in place (no rclpy).

The screen is a function of a :class:`TeleopView` and the terminal's size, which the
node fills from what it hears: its own keys and bumps, odometry (is the robot
connected?), the recorder's ``recording`` (the presentation in progress, as the
recorder counts it) and ``presentations`` (what was recorded, as the recorder
classified it), and the learner's belief (``best_strategy`` with its
``confidence``), what the robot will run (``strategy``) and its hint; discovering,
the turns the robot runs (``reaction_strategy``), the one it tries and the best so
far (the learner's diagnostics). It always fits
the terminal: lines are cut to its width, and the list of finished presentations
keeps the newest that fit in its height. Keeping it ROS-free makes it testable as
text.
"""

from collections import deque
from dataclasses import dataclass, field
import textwrap
from typing import Any, Deque, Dict, List, Optional, Tuple

from bumper_mdp.io.errors import printable
from bumper_mdp.io.presentations import PAYOFF_KINDS
from bumper_mdp.mdp.posterior import TOLERANCE
from bumper_mdp.robot.reactions import reaction_name

#: Driving keys, as teleop_twist_keyboard lays them out: (forward, turn) factors.
MOVES = {'i': (1, 0), ',': (-1, 0), 'j': (0, 1), 'l': (0, -1), 'u': (1, 1), 'o': (1, -1),
         'k': (0, 0), ' ': (0, 0)}
#: The arrow keys' escape sequences (xterm and VT100 forms), as the driving key they are.
ARROWS = {'\x1b[A': 'i', '\x1b[B': ',', '\x1b[C': 'l', '\x1b[D': 'j',
          '\x1bOA': 'i', '\x1bOB': ',', '\x1bOC': 'l', '\x1bOD': 'j'}
#: With ``payoff: operator_score``: the score a key gives the last reaction decided.
REACTION_SCORES = {'g': 1.0, 'b': -1.0}
CLEAR = '\x1b[H\x1b[2J'
#: Odometry older than this (wall s) means the robot is not connected.
LINK_TIMEOUT = 1.0
#: Finished presentations shown at most (fewer when the terminal is short).
SHOWN = 3
#: The recorder's ``learner_behind`` from which the screen says the learner lags.
LAGGING = 3
#: The confidence at which the screen says the learner has been taught enough.
CONFIDENT = 0.95
#: The screen's size when the terminal does not tell (columns, rows).
DEFAULT_SIZE = (80, 24)
#: With ``release_after`` 0, how long after the last key a robot handed over with
#: ``r`` is handed back to the executor (s).
HAND_BACK = 2.0


class ClockRate:
    """
    How fast a simulated clock runs against the wall: simulated s per wall s.

    The least-squares slope of ``add(wall, sim)`` samples over the last ``window``
    wall seconds; None until they span ``least`` wall seconds (or the simulated clock
    jumped back: a reset). A slope, not the two ends' ratio: a sample taken while the
    node's executor was busy holds a stale simulated time, and at one end it alone
    would make a 3x clock read 3.9x over one second.
    """

    def __init__(self, window: float = 4.0, least: float = 2.0) -> None:
        self.window, self.least = window, least
        self.samples: Deque[Tuple[float, float]] = deque()

    def add(self, wall: float, sim: float) -> None:
        """Take the two clocks' readings at one moment (seconds)."""
        if self.samples and sim < self.samples[-1][1]:
            self.samples.clear()
        self.samples.append((wall, sim))
        while wall - self.samples[0][0] > self.window:
            self.samples.popleft()

    def factor(self) -> Optional[float]:
        """Return the simulated seconds per wall second, or None while unknown."""
        if len(self.samples) < 2 or self.samples[-1][0] - self.samples[0][0] < self.least:
            return None
        n = len(self.samples)
        w_mean = sum(w for w, _ in self.samples) / n
        s_mean = sum(s for _, s in self.samples) / n
        sww = sum((w - w_mean) ** 2 for w, _ in self.samples)
        sws = sum((w - w_mean) * (s - s_mean) for w, s in self.samples)
        return float(sws / sww)


@dataclass
class TeleopView:
    """Everything the screen shows."""

    decisions: Tuple[str, ...]
    states: Tuple[str, ...]
    bumps_per_presentation: int = 0      # 0: cut by the recorder's services
    payoff_kind: str = 'useful_path'
    forward_speed: float = 0.25
    turn_rate: float = 2.0
    cruising: bool = False
    command: Tuple[float, float] = (0.0, 0.0)  # what the robot is told now (m/s, rad/s)
    connected: bool = False
    waiting: Optional[int] = None        # state of a bump waiting for its reaction
    last_bump: Optional[str] = None
    last_reaction: Optional[str] = None
    reacting: bool = False               # a manoeuvre chosen by the person runs
    bumps_now: int = 0                   # bumps of the presentation in progress
    recording: Optional[Dict[str, Any]] = None  # the recorder's ``recording``, once heard
    #: the recorder's presentations, as published
    finished: List[Dict[str, Any]] = field(default_factory=list)
    belief: Optional[str] = None         # the learner's best_strategy, shown with names
    confidence: Optional[float] = None   # the learner's confidence in ``belief``
    near_confidence: Optional[float] = None  # ... that ``belief`` is within ``tolerance``
    ties: Tuple[str, ...] = ()           # strategies tied with ``belief`` (short names)
    tolerance: float = TOLERANCE         # the learner's, a share of the best's value
    can_hand_over: bool = False          # an executor to hand the robot to (the r key)
    handed: bool = False                 # handed over: the executor drives, keys take over
    hand_back: float = HAND_BACK         # s without a key after which it is handed back
    strategy: Optional[str] = None       # what the learner has the robot run
    reactions: Optional[str] = None      # discovering: the turns the robot runs
    trial: Optional[str] = None          # discovering: the reaction being tried
    reactions_best: Optional[str] = None  # discovering: the best turns so far
    hint: Optional[str] = None
    typing: Optional[str] = None         # the score being typed
    message: str = ''                    # one line: what the last key did
    help: bool = False
    driver: Optional[str] = None         # the mux's source driving ('' : nobody)
    time_factor: Optional[float] = None  # simulated s per wall s (None: the wall clock)

    @property
    def scores(self) -> bool:
        """Whether the recorder's payoff is the operator's score (the s key works)."""
        kind = PAYOFF_KINDS.get(self.payoff_kind)
        return kind is not None and kind.scored

    @property
    def score_wanted(self) -> bool:
        """Whether the recorder waits for the score of the presentation that ended."""
        return bool(self.recording and self.recording.get('waiting_for') == 'score')


def key_map(view: TeleopView) -> List[str]:
    """Return the key map, always on screen."""
    return ['keys: i/Up forward  ,/Down back  j/Left l/Right turn  u/o forward-turn',
            '      k/space stop  c: cruise on/off  '
            + ('s: score  g/b: good/bad  ' if view.scores else '')  # 80 columns hold it
            + 'h: help  q: quit',
            '      after a bump: ' + '  '.join(f'{k + 1}: {d}' for k, d in
                                               enumerate(view.decisions))
            + ('  r: robot drives' if view.can_hand_over else '')]


def help_lines(view: TeleopView) -> List[str]:
    """Return the help text (the ``h`` key)."""
    n = view.bumps_per_presentation
    cut = (f'Every {n} bumps the recorder closes a presentation' if n else
           'The recorder closes a presentation when its end service is called')
    return ['Drive as in teleop_twist_keyboard. When a bumper fires the robot stops and',
            'waits: press the number of the reaction you choose; it backs up and turns as',
            'policy_executor would, and the recorder reads the decision off the odometry.',
            'Driving keys are ignored while a bump waits and while the reaction runs,',
            'so the reaction recorded is the one you chose. ' + cut + ';',
            'the learner learns it. "believes" is its best strategy and how sure it is;',
            '"teach next" is what it would most like to be shown.'] + ([
                'r hands the robot to what it learned (the executor, on best_strategy,',
                'swapped as the learner goes on): a driving key takes over, and letting',
                'go hands back; what you do meanwhile is recorded as yours. r again: you',
                'drive.'] if view.can_hand_over else [])


def stopped_because(view: TeleopView) -> Optional[str]:
    """Say why the robot stands still, or None while it moves or reacts."""
    if view.waiting is not None:  # stopped on contact, and held still by the teleop
        return 'robot stopped: a bump waits for your reaction'
    if view.command != (0.0, 0.0) or view.reacting:
        return None
    if view.score_wanted:
        return None
    if view.driver == '':
        return 'robot stopped: nobody drives it (c: cruise, or a driving key)'
    if not view.cruising:
        return 'robot stopped: cruise is off (c: cruise, or a driving key)'
    return None


def belief_confidence(view: TeleopView) -> str:
    """
    Return how sure the learner is of its belief, and its ties, as the screen says it.

    Within the tolerance of the best where the learner says so (``near_confidence``):
    near-ties are as good as each other, and of being *the* best it can stay unsure
    for ever; ``enough taught`` at ``CONFIDENT``. Else of being the best.
    """
    if view.near_confidence is not None:
        sure = view.near_confidence
        text = f'  {sure:.0%} sure it is within {view.tolerance:.0%} of the best'
    elif view.confidence is not None:
        sure = view.confidence
        text = f'  {sure:.0%} sure it is the best'
    else:
        return ''
    text += ' (enough taught)' if sure >= CONFIDENT else ''
    return text + ('; tied with ' + ', '.join(view.ties) if view.ties else '')


def progress(view: TeleopView) -> List[str]:
    """Return the presentation-in-progress lines, from the recorder once it was heard."""
    n = view.bumps_per_presentation
    rec = view.recording
    if rec is not None:
        n = rec.get('bumps_per_presentation', n)
        done = rec.get('decisions', 0)
        if view.waiting is not None:  # the bump on screen counts: it waits for a reaction
            done += 1
        text = (f'presentation {rec.get("index", 0) + 1} in progress: '
                + (f'{min(done, n)} of {n} bumps' if n else f'{done} bumps (cut by service)')
                + (f', {rec["scored"]} reactions scored' if rec.get('scored') else ''))
        waits = [f'the learner waits for the score of presentation {score_for(view) + 1}'] \
            if view.score_wanted else []
        unseen = [s for s in view.states if s not in rec.get('seen', [])]
        behind = rec.get('learner_behind')
        lag = [f'the learner has not taken the last {behind} presentations yet (behind)'] \
            if isinstance(behind, int) and behind >= LAGGING else []
        unseen_line = ['not bumped yet: ' + ', '.join(unseen)
                       + ' (steer towards it to show it)'] if unseen else []
        return [text] + waits + unseen_line + lag
    return [f'presentation in progress: {view.bumps_now} bumps'
            + (f' of {n}' if n else ' (cut by service)')]


def score_for(view: TeleopView) -> int:
    """Return the 0-based index of the presentation that waits for its score."""
    rec = view.recording or {}
    index = rec.get('score_for')
    if not isinstance(index, int):
        index = rec.get('index', 0)
    return index if isinstance(index, int) else 0


def presentation_lines(view: TeleopView, p: Dict[str, Any], width: int) -> List[str]:
    """Return a finished presentation's lines, wrapped at word boundaries."""
    steps = len(p['decisions'])
    name = p.get('payoff_kind')
    kind = PAYOFF_KINDS.get(name) if isinstance(name, str) else None
    scored = sum(v is not None for v in p.get('step_payoffs') or ()) \
        if kind is not None and kind.scored else 0
    text = (f'presentation {p["index"] + 1}: {steps} bumps, payoff {p["payoff"]:.2f} '
            f'({p["payoff"] / steps:.2f} per bump'
            + (f'; {scored} reactions scored)' if scored else ')')
            + (f', ended by {p["ended_by"]}' if p.get('ended_by', 'bumps') != 'bumps'
               else '') + '; recorded ' + shown_decisions(p))
    return textwrap.wrap(text, width, initial_indent='  ', subsequent_indent='      ',
                         break_long_words=True, break_on_hyphens=False)


def render(view: TeleopView, size: Tuple[int, int] = DEFAULT_SIZE) -> List[str]:
    """Return the screen's lines for a terminal of ``size`` (columns, rows)."""
    width, height = max(size[0], 20), max(size[1], 8)
    clock = '' if view.time_factor is None else \
        f'; simulated time at {view.time_factor:.1f}x real time'
    top = ['bumper_mdp keyboard teleop ' + (f'(robot connected{clock})' if view.connected
                                            else '(NO ODOMETRY: robot not connected)')]
    top += key_map(view)
    v, w = view.command
    top.append(f'speed {view.forward_speed:.2f} m/s, turn {view.turn_rate:.2f} rad/s, '
               f'cruise {"on" if view.cruising else "off"}; now {v:+.2f} m/s {w:+.2f} rad/s')
    if view.driver is not None:
        top.append(f'driving the robot: {view.driver or "nobody"} (cmd_vel_mux)')
    if view.handed:
        top.append('handed over: the robot drives what it learned; a driving key takes')
        top.append(f'  over, {view.hand_back:g} s without one hands back; r: you drive again')
    if view.waiting is not None:
        top.append(f'>>> BUMP {view.states[view.waiting]}: react with '
                   + ', '.join(f'{k + 1}={d}' for k, d in enumerate(view.decisions)))
    elif view.score_wanted:
        top.append(f'>>> SCORE presentation {score_for(view) + 1}: '
                   'press s, type its score, Enter')
    else:
        top.append(f'last bump: {view.last_bump or "none"}; reaction: '
                   f'{view.last_reaction or "none"}')
    why = stopped_because(view)
    if why:
        top.append(why)
    top += progress(view)
    bottom = ['', 'learner believes: ' + (view.belief or 'nothing yet')]
    sure = belief_confidence(view) if view.belief else ''
    if sure:
        bottom.append(sure)
    if view.strategy is not None and view.strategy != view.belief:
        bottom.append(f'robot tries next: {view.strategy} (exploring)')
    if view.reactions is not None:
        bottom.append(f'robot runs: {view.reactions}'
                      + (f' (trying {view.trial})' if view.trial else ''))
    if view.reactions_best is not None:
        bottom.append(f'best reactions so far: {view.reactions_best}')
    bottom.append(f'teach next: {view.hint or "-"}')
    if view.typing is not None:
        bottom.append(f'score: {view.typing}_   (Enter sends, Backspace, Esc cancels)')
    bottom.append(view.message)
    middle = []
    room = height - len(top) - len(bottom)
    if view.help:
        middle = help_lines(view)[:max(room, 0)]
    else:
        for p in reversed(view.finished[-SHOWN:]):  # the newest that fit
            lines = presentation_lines(view, p, width)
            if len(middle) + len(lines) > room:
                break
            middle = lines + middle
    lines = top + middle + bottom
    return [fit(line, width) for line in lines[:height]]


def fit(line: str, width: int) -> str:
    """
    Cut a line to the terminal's width (the last character says it was cut).

    Its control characters are escaped first: names heard on the network (a mux's
    source, a presentation's ``ended_by``) must never drive the terminal.
    """
    line = printable(line)
    return line if len(line) <= width else line[:width - 1] + '>'


def shown_decisions(p: Dict[str, Any]) -> str:
    """Return a recorded presentation's decisions (its turns, if any), counted per state."""
    counts: Dict[Tuple[str, str], int] = {}
    reactions = p['decisions']
    if p.get('turns'):  # what was driven, not only its nearest decision
        reactions = [reaction_name(t) for t in p['turns']]
    for state, decision in zip(p['states'], reactions):
        counts[(state, decision)] = counts.get((state, decision), 0) + 1
    return ', '.join(f'{s}->{d} x{n}' for (s, d), n in sorted(counts.items()))


def screen(view: TeleopView, size: Tuple[int, int] = DEFAULT_SIZE) -> str:
    """Return the whole screen as one string that redraws the terminal in place."""
    return CLEAR + '\r\n'.join(render(view, size))
