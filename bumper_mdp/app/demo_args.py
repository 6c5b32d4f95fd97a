"""
The closed-loop demo's options: one home for ``bumper-mdp demo`` and the benchmarks.

:func:`add_demo_arguments` declares them on a parser (the command line's ``demo``);
:func:`demo_args` parses a list of them into the Namespace that
:class:`bumper_mdp.app.demo.Demo` takes, so a benchmark runs the demo as the command
line does without importing the command line.

Tests: test_demo.py (the options, through the command line) and test_demo_ros.py.
"""

import argparse
from typing import List

from bumper_mdp.mdp.exploration import DEFAULT_EXPLORATION, EXPLORATION
from bumper_mdp.mdp.session import STEP_PAYOFFS
from bumper_mdp.robot.reactions import REACTION_CONTROLS
from bumper_mdp.sim.worlds import WORLDS


def add_demo_arguments(p: argparse.ArgumentParser) -> None:
    """Declare the demo's options on ``p``."""
    p.add_argument('--world', choices=list(WORLDS), default='room',
                   help='room: kinematic, lock-stepped (fast); markov: the paper\'s chain; '
                   'mujoco: physics, free-running at --rtf (default real time)')
    p.add_argument('--model', help='model file (markov world; names for all nodes)')
    p.add_argument('--room', help='room YAML (room and mujoco worlds), e.g. '
                   'config/rooms/corridor.yaml')
    p.add_argument('--reaction-control', choices=REACTION_CONTROLS,
                   default=REACTION_CONTROLS[0], help="the drivers' reactions: closed on "
                   'odometry (default) or timed')
    p.add_argument('--teach', type=int, help='at most this many presentations taught by '
                   'the operator (phase 1 ends earlier once the learner is confident)')
    p.add_argument('--confidence', type=float, default=0.95,
                   help='confidence of the learner that ends phase 1')
    p.add_argument('--run', type=int, help='presentations driven by the learned policy')
    p.add_argument('--bumps', type=int, help='bumps per presentation')
    p.add_argument('--rtf', type=float, help='simulated seconds per wall second')
    p.add_argument('--lockstep', action=argparse.BooleanOptionalAction, default=True,
                   help='base_sim steps once per command, so every manoeuvre is driven as '
                   'commanded at any --rtf (default; --no-lockstep: free-running)')
    p.add_argument('--horizon', action=argparse.BooleanOptionalAction, default=True,
                   help='lock-stepped, the drivers say how long each command holds and '
                   'base_sim integrates that in one step (default; --no-horizon: one '
                   'step per command, the fixed tick)')
    p.add_argument('--lockstep-timeout', type=float, help="wall s base_sim waits for a "
                   'late command before it steps anyway (default 0.05; longer: every '
                   'command waited for on a busy machine, slower)')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--strategies', help='what the operator demonstrates, e.g. "1,1 2,2"')
    p.add_argument('--epsilon', type=float, default=0.0, help='operator mixing')
    p.add_argument('--robots', type=int, default=1, help='a fleet: N robots in /robot1.. '
                   '/robotN feeding one learner')
    p.add_argument('--sensor', choices=['bumper', 'scan'], default='bumper',
                   help="scan: bumps from scan_bumper on the simulated lidar (room world)")
    p.add_argument('--exploration', choices=EXPLORATION, default=DEFAULT_EXPLORATION,
                   help='what the learner has the executor run (default %(default)s)')
    p.add_argument('--step-payoffs', choices=STEP_PAYOFFS, default='use',
                   help="the learner's step_payoffs: use each step's path (default), or "
                   'ignore them and learn the totals only, as the paper')
    p.add_argument('--discover', action='store_true', help='room world: the learner '
                   'discovers reactions (turns) the operator never showed, and the executor '
                   'runs them')
    p.add_argument('--max-trial-share', type=float, help="with --discover: the learner's "
                   'max_trial_share (share of bumps spent on trials)')
    p.add_argument('--drift', help='the world changes to this file (model or room) ...')
    p.add_argument('--drift-at', type=int, help='... after this many presentations')
    p.add_argument('--out', default='out/demo', help='session files and logs')
    p.add_argument('--summary', help='also write the summary as JSON here')
    p.add_argument('--timeout', type=float, help='wall seconds per phase (default 300; '
                   '3600 in the mujoco world)')


def demo_args(argv: List[str]) -> argparse.Namespace:
    """Return the demo's options parsed from ``argv`` (``['--world', 'markov', ...]``)."""
    parser = argparse.ArgumentParser(prog='bumper-mdp demo')
    add_demo_arguments(parser)
    return parser.parse_args(argv)
