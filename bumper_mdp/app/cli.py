"""
``bumper-mdp``: the offline command line (solve, simulate, learn, reproduce-paper, ...).

Errors are one line on stderr; bad input exits with code 2.
"""

import argparse
import json
import os
import sys

import numpy as np

from bumper_mdp.app.demo_args import add_demo_arguments
from bumper_mdp.app.progress import Progress
from bumper_mdp.app.teach import FIRST_SESSION_BUMPS, teach_worlds
from bumper_mdp.io.errors import InputError, MultichainError
from bumper_mdp.io.presentations import PAYOFFS, write_jsonl
from bumper_mdp.mdp.direct import METHODS, solve
from bumper_mdp.mdp.exploration import DEFAULT_EXPLORATION, EXPLORATION, THOMPSON_SCALE
from bumper_mdp.mdp.inverse import (
    DEFAULT_GATE, DEFAULT_REGRESSOR, REGRESSORS)
from bumper_mdp.mdp.model import describe_strategy, format_strategy, load_model
from bumper_mdp.mdp.operator import parse_strategies
from bumper_mdp.mdp.posterior import belief, belief_rng, LEVEL
from bumper_mdp.mdp.session import LearningSession, STEP_PAYOFFS
from bumper_mdp.mdp.teaching import teach, TEACHING


#: Warnings printed for skipped lines before the rest are only counted.
MAX_WARNINGS = 10


def solution_json(model, sol):
    """Build the JSON object of ``solve``: names, 1-based numbers, mean payoff."""
    out = {'strategy': model.strategy_names(sol.strategy),
           'strategy_index': [int(k) + 1 for k in sol.strategy],
           'mean_payoff': sol.mean_payoff, 'method': sol.method,
           'states': list(model.states)}
    if sol.table:
        out['strategies'] = [{'strategy_index': [k + 1 for k in f], 'mean_payoff': v}
                             for f, v in sol.table]
    if sol.multichain:
        out['multichain'] = [str(e) for e in sol.multichain]
    return out


def cmd_solve(args):
    model = load_model(args.model)
    sol = solve(model.P, model.r, args.method)
    if args.json:
        print(json.dumps(solution_json(model, sol), indent=2))
        return 0
    if sol.table:
        print('strategy   mean payoff V')
        for f, v in sol.table:
            shown = 'not unique (several closed classes)' if v is None else f'{v:.4f}'
            print(f'{format_strategy(f):<10} {shown}')
        for e in sol.multichain:
            print(f'note: {e}')
    print(f'optimal strategy {describe_strategy(sol.strategy, model.states, model.decisions)}')
    print(f'mean payoff per step V = {sol.mean_payoff:.4f} ({sol.method})')
    return 0


def model_and_drift(args):
    """Return the model, the drift model (or None) and the 0-based presentation of the drift."""
    model = load_model(args.model)
    drift = load_model(args.drift_model) if args.drift_model else None
    if drift is not None and args.drift_at is None:
        raise InputError('--drift-at', None, 'is required with --drift-model')
    return model, drift, None if args.drift_at is None else args.drift_at - 1


def cmd_simulate(args):
    model, drift, drift_at = model_and_drift(args)
    strategies = parse_strategies(args.strategies, model.m, model.K) if args.strategies \
        else None
    rng = np.random.default_rng(args.seed)
    ps, _ = teach(model, args.presentations, args.steps, rng, args.teach, args.seed,
                  strategies=strategies, epsilon=args.epsilon, drift_model=drift,
                  drift_at=drift_at, step_noise=args.step_noise,
                  with_step_payoffs=not args.no_step_payoffs)
    write_jsonl(args.out, ps, model.states, model.decisions)
    print(f'wrote {len(ps)} presentations of {args.steps} steps to {args.out}')
    return 0


def belief_json(b):
    """Return the posterior's part of ``learn``'s JSON, strategies 1-based."""
    return {'confidence': b.confidence, 'near_confidence': b.near_confidence,
            'tolerance': b.tolerance, 'ties': [[k + 1 for k in f] for f in b.ties],
            'mean_payoff_interval': list(b.interval),
            'next_demonstration': [k + 1 for k in b.next_demonstration]}


def learning_json(model, est, sol):
    """Build the JSON object of ``learn``."""
    return {'presentations': est.presentations,
            'strategy': model.strategy_names(sol.strategy),
            'strategy_index': [int(k) + 1 for k in sol.strategy],
            'mean_payoff_estimate': sol.mean_payoff,
            'payoff_estimates': est.r_hat.tolist(),
            'transition_estimates': est.P_hat.tolist(),
            'unvisited': [[model.states[i], model.decisions[k]] for i, k in est.unvisited()],
            'identifiable': est.identifiable(),
            'held_back': len(est.held), 'outliers': est.outliers, 'changes': est.changes,
            'regressor': est.regressor, 'forgetting': est.forgetting,
            'learned_steps': est.step_observations, 'learned_totals': est.total_observations,
            'states': list(model.states), 'decisions': list(model.decisions)}


def cmd_learn(args):
    from bumper_mdp.io.bag import read_presentations
    model = load_model(args.model)
    session = LearningSession(model.m, model.K, args.step_payoffs, regressor=args.regressor,
                              forgetting=args.forgetting, prior=args.prior,
                              gate=args.outlier_gate)
    est = session.est
    errors, trace, b = [], [], None
    for path in args.files:
        if not os.path.exists(path):
            raise InputError('FILE', path, 'no such file or directory')
        ps, errs = read_presentations(path, model.states, model.decisions)
        errors += errs
        with Progress(len(ps), f'learning {path}') as bar:
            for n, p in enumerate(ps, 1):
                out = session.offer(p)  # as the learner node: a named one is learned once
                if out.kind == 'refused':
                    errors.append(f'{path}: presentation {n}: {out.why}')
                elif out.kind != 'repeat' and args.trace:
                    b = belief(est, belief_rng(args.seed, est))
                    trace.append(dict(strategy_index=[k + 1 for k in b.strategy],
                                      **belief_json(b)))
                bar.step()
    repeats, held = session.counts['repeats'], session.counts['held']
    for e in errors[:MAX_WARNINGS]:
        print(f'warning: skipped {e}', file=sys.stderr)
    if len(errors) > MAX_WARNINGS:
        print(f'warning: and {len(errors) - MAX_WARNINGS} more lines skipped',
              file=sys.stderr)
    if est.presentations == 0:
        raise InputError('FILE', args.files, 'no valid presentation found')
    sol = est.solve()
    if b is None:  # with --trace the last one is the belief after everything learned
        b = belief(est, belief_rng(args.seed, est))
    if args.json:
        out = dict(learning_json(model, est, sol), **belief_json(b), repeats=repeats)
        if args.trace:
            out['trace'] = trace
        print(json.dumps(out, indent=2, allow_nan=False))
        return 0
    print(f'presentations: {est.presentations} ({len(errors)} malformed or refused skipped, '
          f'{repeats} repeats dropped, {held} held back as implausible, {est.outliers} '
          f'dropped as outliers, {est.changes} changes of the world detected)')
    print('payoff estimates r_hat[k, i] (expected one-step payoff):')
    for k, d in enumerate(model.decisions):
        print(f'  decision {k + 1} {d}: ' + ', '.join(
            f'state {i + 1} {s} = {est.r_hat[k, i]:.3f}' for i, s in enumerate(model.states)))
    for i, k in est.unvisited():
        print(f'  unvisited: state {i + 1} {model.states[i]}, decision {k + 1} '
              f'{model.decisions[k]}')
    print(f'learned strategy '
          f'{describe_strategy(sol.strategy, model.states, model.decisions)}')
    print(f'estimated mean payoff per step: {sol.mean_payoff:.4f}, '
          f'{LEVEL:.0%} credible interval {b.interval[0]:.4f} to {b.interval[1]:.4f}')
    print(f'confidence that it is the optimum: {b.confidence:.3f}')
    print(f'confidence that it is within {b.tolerance:.0%} of the optimum: '
          f'{b.near_confidence:.3f}'
          + (f'; tied with {", ".join(format_strategy(f) for f in b.ties)}' if b.ties else ''))
    print('teach next: ' + describe_strategy(b.next_demonstration, model.states,
                                             model.decisions))
    for q, t in enumerate(trace, 1):
        print(f'  after {q}: strategy {format_strategy([k - 1 for k in t["strategy_index"]])}'
              f', confidence {t["confidence"]:.3f}, teach next '
              f'{format_strategy([k - 1 for k in t["next_demonstration"]])}')
    return 0


def cmd_closed_loop(args):
    from bumper_mdp.sim.closed_loop import closed_loop
    if args.discover:
        return closed_loop_discovering(args)
    model, drift, drift_at = model_and_drift(args)
    res = closed_loop(model, args.presentations, args.steps, args.teach, args.exploration,
                      np.random.default_rng(args.seed), args.epsilon, args.forgetting,
                      drift, drift_at, thompson_scale=args.thompson_scale,
                      gate=args.outlier_gate, method=args.method,
                      step_noise=args.step_noise, step_payoffs=args.step_payoffs)
    out = {'regret': res.regret, 'strategies': [[k + 1 for k in f] for f in res.strategies],
           'optimal': res.optimal,
           'true_optimum': [[k + 1 for k in f] for f in res.true_optimum]}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f'{args.presentations} presentations, {args.teach} taught at random, then '
          f'exploration {args.exploration}'
          + (f' (scale {args.thompson_scale:g})' if args.exploration == 'thompson' else '')
          + f': regret {res.regret:.1f}')
    print(f'the true optimum ran in {np.mean(res.optimal):.0%} of the presentations; '
          f'last run {format_strategy(res.strategies[-1])}, true optimum '
          f'{format_strategy(res.true_optimum[-1])}')
    return 0


def closed_loop_discovering(args):
    """``closed-loop --discover``: the learner proposes reactions it was never shown."""
    import math
    from bumper_mdp.robot.discovery import ReactionSpace
    from bumper_mdp.robot.reactions import reaction_name
    from bumper_mdp.sim.closed_loop import discovery_loop
    model = load_model(args.model)
    lo, hi, step = (math.radians(v) for v in args.reaction_space)
    space = ReactionSpace.from_range(lo, hi, step)
    try:
        shown = tuple(int(v) - 1 for v in args.shown.split(','))
    except ValueError:
        raise InputError('--shown', args.shown, 'must be 1-based decision numbers, e.g. '
                         '1,2') from None
    res = discovery_loop(model, args.presentations, args.steps, args.teach,
                         np.random.default_rng(args.seed), space, shown,
                         args.max_trial_share, args.step_noise)

    def names(angles):
        return [reaction_name(a) for a in angles]
    late = res.values[-10:]
    out = {'regret': res.regret, 'oracle': names(res.oracle),
           'oracle_mean_payoff': res.oracle_value, 'shown_mean_payoff': res.shown_value,
           'last_ten_mean_payoff': float(np.mean(late)), 'trial_share': res.trial_share,
           'reactions': [names(f) for f in res.angles], 'mean_payoffs': res.values}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f'{args.presentations} presentations of {args.steps} steps, {args.teach} shown '
          f'with decisions {", ".join(str(k + 1) for k in shown)}, then discovery over '
          f'{len(space)} turns: regret {res.regret:.1f}, trials {res.trial_share:.0%} of '
          'the steps')
    print(f'the last ten presentations made {np.mean(late):.4g} per step: '
          f'{np.mean(late) / res.oracle_value:.0%} of the best turns '
          f'({", ".join(names(res.oracle))}: {res.oracle_value:.4g}), '
          f'{np.mean(late) / res.shown_value:.2f}x the best shown strategy '
          f'({res.shown_value:.4g}); last run {", ".join(names(res.angles[-1]))}')
    return 0


def cmd_reproduce(args):
    from bumper_mdp.app.paper import reproduce
    return reproduce(args.out, args.seed, args.model)


def cmd_teach(args):
    from bumper_mdp.app.teach import run_teach, TeachSettings
    return run_teach(TeachSettings(args.world, args.room, args.bumps, args.payoff,
                                   args.session_dir,
                                   args.session, args.speed, args.seed))


def cmd_demo(args):
    import signal
    from rclpy.executors import ExternalShutdownException
    from bumper_mdp.app.demo import DemoError, run_demo, TERMINATED

    # SIGTERM (as timeout sends it) stops it as Ctrl-C does. The handler only notes it:
    # raised at once it could land inside rclpy's C code; the demo's loops raise it.
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: TERMINATED.set())
    try:
        return run_demo(args)
    except DemoError as e:
        print(f'bumper-mdp demo: {e}', file=sys.stderr)
        return 1
    except Exception as e:  # noqa: B902 - rclpy raises what it likes once shut down
        if not (isinstance(e, ExternalShutdownException) or TERMINATED.is_set()):
            raise
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, previous)
    print('bumper-mdp demo: stopped; its nodes are stopped too', file=sys.stderr)
    return 130


def cmd_report(args):
    from bumper_mdp.app.report import draw
    print(f'wrote {draw(args.dir)}')
    return 0


def cmd_bench(args):
    from bumper_mdp.bench import run_bench
    return run_bench(args.name, args.quick)


def build_parser():
    parser = argparse.ArgumentParser(prog='bumper-mdp', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True)

    p = sub.add_parser('solve', help='optimal strategy of a model (direct problem)')
    p.add_argument('model')
    p.add_argument('--method', choices=METHODS, default='brute')
    p.add_argument('--json', action='store_true')
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser('simulate', help='presentations by a simulated operator')
    p.add_argument('model')
    p.add_argument('--presentations', type=int, default=100)
    p.add_argument('--steps', type=int, default=30)
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--out', required=True)
    p.add_argument('--strategies', help='1-based pure strategies, e.g. "1,1 2,2"')
    p.add_argument('--epsilon', type=float, default=0.0,
                   help='probability per step of a random other decision')
    p.add_argument('--drift-model', help='the true model from presentation --drift-at on')
    p.add_argument('--drift-at', type=int, help='1-based presentation number')
    p.add_argument('--teach', choices=TEACHING, default='random',
                   help="hints: demonstrate the learner's suggestion each time")
    p.add_argument('--step-noise', type=float, default=0.0, metavar='SD',
                   help="sd of a normal noise on each step's payoff")
    p.add_argument('--no-step-payoffs', action='store_true',
                   help="write each presentation's total only, as in the paper")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser('learn', help='inverse problem over presentation files')
    p.add_argument('--model', required=True, help='model file (only its names are used)')
    p.add_argument('files', nargs='+', help='presentations JSONL or rosbag2 (MCAP)')
    p.add_argument('--forgetting', type=float, default=1.0)
    p.add_argument('--regressor', choices=REGRESSORS, default=DEFAULT_REGRESSOR)
    p.add_argument('--prior', type=float, default=1.0)
    p.add_argument('--outlier-gate', type=float, default=DEFAULT_GATE,
                   help='hold back payoffs this many standard deviations off (0: never)')
    p.add_argument('--trace', action='store_true',
                   help='the strategy, confidence and hint after every presentation')
    p.add_argument('--seed', type=int, default=0, help='seed of the posterior samples')
    p.add_argument('--step-payoffs', choices=STEP_PAYOFFS, default='use',
                   help="learn each step's payoff where a presentation has one, or the "
                   'totals only (as the learner parameter step_payoffs)')
    p.add_argument('--json', action='store_true')
    p.set_defaults(func=cmd_learn)

    p = sub.add_parser('closed-loop', help="the learner's choice runs each presentation")
    p.add_argument('model')
    p.add_argument('--presentations', type=int, default=200)
    p.add_argument('--steps', type=int, default=30)
    p.add_argument('--teach', type=int, default=4, help='presentations taught at random')
    p.add_argument('--exploration', choices=EXPLORATION, default=DEFAULT_EXPLORATION)
    p.add_argument('--epsilon', type=float, default=0.1)
    p.add_argument('--thompson-scale', type=float, default=THOMPSON_SCALE,
                   help="spread of Thompson's posterior sample, a share of the posterior's")
    p.add_argument('--forgetting', type=float, default=1.0)
    p.add_argument('--outlier-gate', type=float, default=DEFAULT_GATE,
                   help='hold back payoffs this many standard deviations off, and take '
                        'a run of them as a change of the world (0: never, as the paper)')
    p.add_argument('--drift-model', help='the true model from presentation --drift-at on')
    p.add_argument('--drift-at', type=int, help='1-based presentation number')
    p.add_argument('--method', choices=METHODS, default='policy-iteration',
                   help="the learner's direct solver (the truth is enumerated where K**m "
                   'allows, else solved by policy iteration)')
    p.add_argument('--step-noise', type=float, default=0.0, metavar='SD',
                   help="sd of a normal noise on each step's payoff")
    p.add_argument('--step-payoffs', choices=STEP_PAYOFFS, default='ignore',
                   help="use: the learner is given each step's payoff; ignore: the totals")
    p.add_argument('--discover', action='store_true',
                   help='reaction discovery: the model gives each decision its turn '
                   '(turn_angles); the operator shows --shown, the learner proposes turns '
                   'from --reaction-space and learns every step')
    p.add_argument('--shown', default='1,2', help='with --discover: the decisions the '
                   'operator shows (1-based)')
    p.add_argument('--reaction-space', type=float, nargs=3, default=(45.0, 180.0, 15.0),
                   metavar=('SMALLEST', 'LARGEST', 'STEP'),
                   help='with --discover: turns of SMALLEST..LARGEST degrees either way, '
                   'every STEP')
    p.add_argument('--max-trial-share', type=float, default=0.2,
                   help='with --discover: share of steps that may be trials')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--json', action='store_true')
    p.set_defaults(func=cmd_closed_loop)

    p = sub.add_parser('reproduce-paper', help="the paper's model example and figures")
    p.add_argument('--out', required=True)
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--model', default=None, help='default: the shipped Table 1')
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser('demo', help='the closed loop: teach, learn, hot-swap, run')
    add_demo_arguments(p)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser('teach', help='teach by hand: the simulated robot, recorder and '
                       'learner, and you at the keyboard teleop, in this terminal')
    p.add_argument('--world', choices=teach_worlds(), default='room',
                   help='room: kinematic (default); mujoco: physics')
    p.add_argument('--room', default='', help='room YAML (default: the square room)')
    p.add_argument('--bumps', type=int, default=FIRST_SESSION_BUMPS,
                   help='bumps per presentation (default %(default)s: a first session of '
                   '6-10 presentations takes about ten minutes)')
    p.add_argument('--payoff', choices=PAYOFFS, default='useful_path')
    p.add_argument('--session-dir', default='sessions')
    p.add_argument('--session', default='', help='session name (default teach_<time>)')
    p.add_argument('--speed', type=float, default=1.0,
                   help='simulated seconds per wall second (default: real time)')
    p.add_argument('--seed', type=int, default=0, help="the start pose's jitter")
    p.set_defaults(func=cmd_teach)

    p = sub.add_parser('report', help="draw a demo's report.png again from its folder")
    p.add_argument('dir', help='the demo output folder (--out of bumper-mdp demo)')
    p.set_defaults(func=cmd_report)

    p = sub.add_parser('bench', help='benchmarks that print figures')
    p.add_argument('name', choices=['learning', 'teaching', 'ties', 'steps', 'discovery',
                                    'adaptive', 'fleet', 'solvers', 'rooms', 'ros',
                                    'durability', 'horizon', 'reactions', 'all'])
    p.add_argument('--quick', action='store_true', help='smaller sizes, for a smoke run')
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv=None):
    """Entry point of ``bumper-mdp``."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (InputError, MultichainError) as e:
        print(f'bumper-mdp {args.command}: error: {e}', file=sys.stderr)
        return 2
    except OSError as e:  # a file it was told to write or read: say which, and why
        print(f'bumper-mdp {args.command}: error: {e.filename or ""}: '
              f'{e.strerror or e}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
