"""
``keyboard_teleop``: drive the robot from a terminal and teach it how to react.

In the manner of teleop_twist_keyboard: you drive with the keys below; after a bump
you pick the reaction with its number and the manoeuvre runs (the same one the
executor would run), so the recorder sees a clean decision. ``s`` lets you type a
score for the presentation that just ended (``payoff: operator_score``).

Publishes ``cmd_vel`` (geometry_msgs/Twist or TwistStamped) and ``operator_score``
(std_msgs/Float64); subscribes ``bumper`` (std_msgs/Header) and the learner's
``confidence`` (std_msgs/Float64) and ``next_demonstration`` (std_msgs/Int32MultiArray),
both latched, which it shows as they change. It needs a terminal: under a launcher
without one it says so and exits.
"""

import math
import os
import select
import sys

from rclpy.clock import Clock, ClockType
from std_msgs.msg import Float64, Int32MultiArray

from bumper_mdp.core.errors import InputError
from bumper_mdp.nodes.common import (
    LATCHED_QOS, run, strategy_from_msg, STREAM_QOS, subscribe)
from bumper_mdp.nodes.driver import ReactiveDriver

MOVES = {'i': (1, 0), ',': (-1, 0), 'j': (0, 1), 'l': (0, -1), 'u': (1, 1), 'o': (1, -1),
         'k': (0, 0), ' ': (0, 0)}


class KeyboardTeleop(ReactiveDriver):
    """Reads keys from the terminal (already in cbreak mode) on a steady timer."""

    def __init__(self, stream=None, **kwargs):
        super().__init__('keyboard_teleop', enabled=True, **kwargs)
        self.stream = stream or sys.stdin
        self.out = sys.stdout
        self.score_pub = self.create_publisher(Float64, 'operator_score', STREAM_QOS)
        self.held = (0.0, 0.0)
        self.cruising = False
        self.waiting = None   # state index of a bump awaiting the person's decision
        self.typing = None    # characters of a score being typed
        self.confidence = self.hint = None
        subscribe(self, Float64, 'confidence', self.on_confidence, LATCHED_QOS)
        subscribe(self, Int32MultiArray, 'next_demonstration', self.on_hint, LATCHED_QOS)
        self.create_timer(0.02, self.read_keys, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.say(self.key_map())

    def on_confidence(self, msg):
        """Show the learner's confidence when it changes by a percent or more."""
        if not math.isfinite(msg.data) or not 0.0 <= msg.data <= 1.0:
            raise InputError('confidence.data', msg.data, 'must be a probability')
        if self.confidence is None or abs(msg.data - self.confidence) >= 0.01:
            self.say(f'learner: {msg.data:.0%} sure of its strategy')
        self.confidence = msg.data

    def on_hint(self, msg):
        """Show what the learner would like to be shown next, when it changes."""
        hint = strategy_from_msg(msg, self.states, self.decisions)
        if hint != self.hint:
            self.say(f'learner: teach next {self.show(hint)}')
        self.hint = hint

    def key_map(self):
        lines = ['bumper_mdp keyboard teleop', '---------------------------',
                 'drive:   u i o      i/, forward/back, j/l turn, u/o forward turning',
                 '         j k l      k or space: stop',
                 '           ,        c: cruise forward on/off (as the executor does)',
                 'after a bump, react with:']
        lines += [f'   {k + 1}: {d}' for k, d in enumerate(self.decisions)]
        lines += ['s: type a score for the last presentation, then Enter',
                  'Ctrl-C: quit (the terminal is restored)']
        return '\n'.join(lines)

    def say(self, text):
        self.out.write(text.replace('\n', '\r\n') + '\r\n')
        self.out.flush()

    def choose(self, state):
        """Wait for the person: prompt, and hold still."""
        self.waiting = state
        self.held = (0.0, 0.0)
        self.say(f'bump: {self.states[state]}. React with '
                 + ', '.join(f'{k + 1}={d}' for k, d in enumerate(self.decisions)))
        return None

    def idle_command(self):
        """Cruise if asked to, else hold the last driving key's twist."""
        if self.waiting is not None:
            return (0.0, 0.0)
        return (self.forward_speed, 0.0) if self.cruising else self.held

    def read_keys(self):
        """Handle every key waiting on the terminal (unbuffered, never blocking)."""
        fd = self.stream.fileno()
        while select.select([fd], [], [], 0.0)[0]:
            data = os.read(fd, 64)
            if not data:
                return
            for key in data.decode(errors='replace'):
                self.on_key(key)

    def on_key(self, key):
        """Handle one key press."""
        if self.typing is not None:
            if key in '\r\n':
                self.send_score(''.join(self.typing))
                self.typing = None
            elif key in '0123456789.-':
                self.typing.append(key)
                self.out.write(key)
                self.out.flush()
            return
        if key.isdigit() and 1 <= int(key) <= len(self.decisions):
            k = int(key) - 1
            if self.waiting is None:
                self.say(f'no bump to react to ({self.decisions[k]} ignored)')
                return
            state, self.waiting = self.waiting, None
            self.say(f'  {self.states[state]} -> {self.decisions[k]}')
            self.start_manoeuvre(state, k)
        elif key in MOVES:
            lin, ang = MOVES[key]
            self.cruising = False
            self.held = (lin * self.forward_speed, ang * self.turn_rate)
        elif key == 'c':
            self.cruising = not self.cruising
            self.say(f'cruise {"on" if self.cruising else "off"}')
        elif key == 's':
            self.typing = []
            self.out.write('score: ')
            self.out.flush()

    def send_score(self, text):
        try:
            value = float(text)
        except ValueError:
            self.say(f'\nnot a number: {text!r}')
            return
        self.score_pub.publish(Float64(data=value))
        self.say(f'\nscore {value:g} sent')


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
        run(KeyboardTeleop, args)
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
    return 0


if __name__ == '__main__':
    sys.exit(main())
