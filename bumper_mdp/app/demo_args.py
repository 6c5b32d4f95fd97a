"""
The closed-loop demo's options: one home for ``bumper-mdp demo`` and the benchmarks.

:class:`DemoOptions` is what :class:`bumper_mdp.app.demo.Demo` takes, typed, with the
defaults; :func:`add_demo_arguments` declares the same options on a parser (the command
line's ``demo``) and :func:`demo_options` makes its Namespace into them. A benchmark
builds a ``DemoOptions(world='markov', seed=3)`` and runs the demo as the command line
does, without a command line.

Tests: test_demo.py (the options, through the command line) and test_demo_ros.py.
"""

import argparse
from dataclasses import dataclass, fields
from typing import Optional

from bumper_mdp.app.run_spec import SENSORS
from bumper_mdp.mdp.context import CONTEXT_KINDS, DEFAULT_CONTEXT
from bumper_mdp.mdp.exploration import DEFAULT_EXPLORATION, EXPLORATION
from bumper_mdp.mdp.session import STEP_PAYOFFS
from bumper_mdp.robot.reactions import REACTION_CONTROLS
from bumper_mdp.sim.worlds import WORLDS


@dataclass(frozen=True)
class DemoOptions:
    """
    What a demo runs; ``None``: the world's default (``demo_defaults``) or the node's.

    The fields are the command line's options (``--drift-at`` is ``drift_at``).
    """

    world: str = 'room'
    model: Optional[str] = None
    room: Optional[str] = None
    reaction_control: str = REACTION_CONTROLS[0]
    teach: Optional[int] = None
    confidence: float = 0.95
    run: Optional[int] = None
    bumps: Optional[int] = None
    rtf: Optional[float] = None
    lockstep: bool = True
    horizon: bool = True
    lockstep_timeout: Optional[float] = None
    seed: int = 0
    strategies: Optional[str] = None
    epsilon: float = 0.0
    robots: int = 1
    sensor: str = 'bumper'
    exploration: str = DEFAULT_EXPLORATION
    step_payoffs: str = 'use'
    discover: bool = False
    context: str = DEFAULT_CONTEXT
    max_trial_share: Optional[float] = None
    drift: Optional[str] = None
    drift_at: Optional[int] = None
    out: str = 'out/demo'
    summary: Optional[str] = None
    timeout: Optional[float] = None


def demo_options(args: argparse.Namespace) -> DemoOptions:
    """Return the options of a parsed ``bumper-mdp demo`` line."""
    return DemoOptions(**{f.name: getattr(args, f.name) for f in fields(DemoOptions)})


_D = DemoOptions()


def add_demo_arguments(p: argparse.ArgumentParser) -> None:
    """Declare the demo's options on ``p``."""
    p.add_argument('--world', choices=list(WORLDS), default=_D.world,
                   help='room: kinematic, lock-stepped (fast); markov: the paper\'s chain; '
                   'mujoco: physics, free-running at --rtf (default real time)')
    p.add_argument('--model', help='model file (markov world; names for all nodes)')
    p.add_argument('--room', help='room YAML (room and mujoco worlds), e.g. '
                   'config/rooms/corridor.yaml')
    p.add_argument('--reaction-control', choices=REACTION_CONTROLS,
                   default=_D.reaction_control, help="the drivers' reactions: closed on "
                   'odometry (default) or timed')
    p.add_argument('--teach', type=int, help='at most this many presentations taught by '
                   'the operator (phase 1 ends earlier once the learner is confident)')
    p.add_argument('--confidence', type=float, default=_D.confidence,
                   help='confidence of the learner that ends phase 1')
    p.add_argument('--run', type=int, help='presentations driven by the learned policy')
    p.add_argument('--bumps', type=int, help='bumps per presentation')
    p.add_argument('--rtf', type=float, help='simulated seconds per wall second')
    p.add_argument('--lockstep', action=argparse.BooleanOptionalAction, default=_D.lockstep,
                   help='base_sim steps once per command, so every manoeuvre is driven as '
                   'commanded at any --rtf (default; --no-lockstep: free-running)')
    p.add_argument('--horizon', action=argparse.BooleanOptionalAction, default=_D.horizon,
                   help='lock-stepped, the drivers say how long each command holds and '
                   'base_sim integrates that in one step (default; --no-horizon: one '
                   'step per command, the fixed tick)')
    p.add_argument('--lockstep-timeout', type=float, help="wall s base_sim waits for a "
                   'late command before it steps anyway (default 0.05; longer: every '
                   'command waited for on a busy machine, slower)')
    p.add_argument('--seed', type=int, default=_D.seed)
    p.add_argument('--strategies', help='what the operator demonstrates, e.g. "1,1 2,2"')
    p.add_argument('--epsilon', type=float, default=_D.epsilon, help='operator mixing')
    p.add_argument('--robots', type=int, default=_D.robots, help='a fleet: N robots in /robot1.. '
                   '/robotN feeding one learner')
    p.add_argument('--sensor', choices=list(SENSORS), default=_D.sensor,
                   help="scan: bumps from scan_bumper on the simulated lidar (room world)")
    p.add_argument('--exploration', choices=EXPLORATION, default=_D.exploration,
                   help='what the learner has the executor run (default %(default)s)')
    p.add_argument('--step-payoffs', choices=STEP_PAYOFFS, default=_D.step_payoffs,
                   help="the learner's step_payoffs: use each step's path (default), or "
                   'ignore them and learn the totals only, as the paper')
    p.add_argument('--discover', action='store_true', help='room world: the learner '
                   'discovers reactions (turns) the operator never showed, and the executor '
                   'runs them')
    p.add_argument('--context', choices=list(CONTEXT_KINDS), default=_D.context,
                   help='what a state adds to its bumper zone, observed at the bump '
                   '(e.g. short_leg: whether the leg before it was short); the states are '
                   'then left_bumper|short ... (default %(default)s)')
    p.add_argument('--max-trial-share', type=float, help="with --discover: the learner's "
                   'max_trial_share (share of bumps spent on trials)')
    p.add_argument('--drift', help='the world changes to this file (model or room) ...')
    p.add_argument('--drift-at', type=int, help='... after this many presentations')
    p.add_argument('--out', default=_D.out, help='session files and logs')
    p.add_argument('--summary', help='also write the summary as JSON here')
    p.add_argument('--timeout', type=float, help='wall seconds per phase (default 300; '
                   '3600 in the mujoco world)')
