"""
What ``keyboard_teleop`` shows: one fixed screen, redrawn in place (no rclpy).

The screen is a function of a :class:`TeleopView`, which the node fills from what it
hears: its own keys and bumps, odometry (is the robot connected?), the recorder's
presentations (what was recorded, as the recorder classified it) and the learner's
strategy, confidence and hint. Keeping it ROS-free makes it testable as text.
"""

from dataclasses import dataclass, field
from typing import Optional

#: Driving keys, as teleop_twist_keyboard lays them out: (forward, turn) factors.
MOVES = {'i': (1, 0), ',': (-1, 0), 'j': (0, 1), 'l': (0, -1), 'u': (1, 1), 'o': (1, -1),
         'k': (0, 0), ' ': (0, 0)}
CLEAR = '\x1b[H\x1b[2J'
#: Odometry older than this (wall s) means the robot is not connected.
LINK_TIMEOUT = 1.0
#: Finished presentations shown.
SHOWN = 4


@dataclass
class TeleopView:
    """Everything the screen shows."""

    decisions: tuple
    states: tuple
    bumps_per_presentation: int = 0      # 0: cut by the recorder's services
    payoff_kind: str = 'useful_path'
    forward_speed: float = 0.25
    turn_rate: float = 2.0
    cruising: bool = False
    command: tuple = (0.0, 0.0)          # what the robot is told now (m/s, rad/s)
    connected: bool = False
    waiting: Optional[int] = None        # state of a bump waiting for its reaction
    last_bump: Optional[str] = None
    last_reaction: Optional[str] = None
    bumps_now: int = 0                   # bumps of the presentation in progress
    finished: list = field(default_factory=list)  # the recorder's presentations (dicts)
    strategy: Optional[str] = None       # the learner's, shown with names
    confidence: Optional[float] = None
    hint: Optional[str] = None
    typing: Optional[str] = None         # the score being typed
    message: str = ''                    # one line: what the last key did
    help: bool = False
    driver: Optional[str] = None         # the mux's source driving ('' : nobody)

    @property
    def scores(self):
        """Whether the recorder's payoff is the operator's score (the s key works)."""
        return self.payoff_kind == 'operator_score'


def key_map(view):
    """Return the key map, always on screen."""
    lines = ['keys:  u i o   drive: i forward, , back, j/l turn, u/o forward turning',
             '       j k l   k or space: stop      c: cruise forward on/off',
             '         ,     ' + '  '.join(f'{k + 1}: {d}' for k, d in
                                           enumerate(view.decisions)) + '  (after a bump)',
             '       ' + ('s: score the last presentation   ' if view.scores else '')
             + 'h: help   q: quit']
    return lines


HELP = ['Drive with the keys as in teleop_twist_keyboard. When a bumper fires the robot',
        'stops and waits: press the number of the reaction you choose; the robot backs',
        'up and turns by that reaction, as policy_executor would, and the recorder',
        'learns the decision from the odometry. Driving keys are ignored while a bump',
        'waits. Every N bumps the recorder closes a presentation and the learner learns',
        'it; "teach next" is the strategy the learner would most like to be shown.']


def render(view):
    """Return the screen's lines."""
    lines = ['bumper_mdp keyboard teleop ' + ('(robot connected)' if view.connected else
                                              '(NO ODOMETRY: robot not connected)'), '']
    lines += key_map(view)
    v, w = view.command
    lines += ['', f'speed {view.forward_speed:.2f} m/s, turn {view.turn_rate:.2f} rad/s, '
              f'cruise {"on" if view.cruising else "off"}; now {v:+.2f} m/s {w:+.2f} rad/s']
    if view.driver is not None:
        lines.append(f'driving the robot: {view.driver or "nobody"} (cmd_vel_mux)')
    if view.waiting is not None:
        lines.append(f'>>> BUMP {view.states[view.waiting]}: react with '
                     + ', '.join(f'{k + 1}={d}' for k, d in enumerate(view.decisions)))
    else:
        lines.append(f'last bump: {view.last_bump or "none"}; reaction: '
                     f'{view.last_reaction or "none"}')
    n = view.bumps_per_presentation
    lines.append(f'presentation in progress: {view.bumps_now} bumps'
                 + (f' of {n}' if n else ' (cut by service)'))
    for p in view.finished[-SHOWN:]:
        steps = len(p['decisions'])
        lines.append(f'  presentation {p["index"] + 1}: {steps} bumps, payoff '
                     f'{p["payoff"]:.2f} ({p["payoff"] / steps:.2f} per bump)'
                     + (f', ended by {p["ended_by"]}' if p.get('ended_by', 'bumps') != 'bumps'
                        else '') + ' as recorded: ' + shown_decisions(view, p))
    conf = '' if view.confidence is None else f', {view.confidence:.0%} sure'
    lines += ['', f'learner: {view.strategy or "no strategy yet"}{conf}',
              f'teach next: {view.hint or "-"}']
    if view.typing is not None:
        lines.append(f'score: {view.typing}_   (Enter sends, Backspace, Esc cancels)')
    lines.append(view.message)
    if view.help:
        lines += [''] + HELP
    return lines


def shown_decisions(view, p):
    """Return the decisions of a recorded presentation, counted per state."""
    counts = {}
    for state, decision in zip(p['states'], p['decisions']):
        counts[(state, decision)] = counts.get((state, decision), 0) + 1
    return ', '.join(f'{s}->{d} x{n}' for (s, d), n in sorted(counts.items()))


def screen(view):
    """Return the whole screen as one string that redraws the terminal in place."""
    return CLEAR + '\r\n'.join(render(view)) + '\r\n'
