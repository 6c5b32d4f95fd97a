"""
``bumper-mdp report DIR``: the demo's figure, ``DIR/report.png``, from its session folder.

Reads what the demo left in ``DIR``: ``summary.json`` (world, model, room, when phase
2 began, its sessions), each session's JSONL (``demo.jsonl``, or one per robot of a
fleet: the presentations) and the first session's rosbag2 (odometry). It
learns the presentations again as the learner did (same defaults, same posterior
seeds), so the confidence drawn is the one the learner published.

Tests: test_cli.py (``bumper-mdp report``) and test_demo_ros.py (the demo's figure).
"""

import json
from pathlib import Path

import numpy as np

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import (
    finite_number, iter_lines, load_obj, presentation_from_obj)
from bumper_mdp.mdp.context import ContextStates, DEFAULT_CONTEXT
from bumper_mdp.mdp.model import ControlledMarkovChain, format_strategy, load_model


def path_of(bag_dir):
    """``(t, x, y)`` of every odometry message in a recording (sim time, s)."""
    from rosbags.rosbag2 import Reader
    from bumper_mdp.io.bag import TYPESTORE
    out = []
    with Reader(bag_dir) as reader:
        conns = [c for c in reader.connections if c.topic.endswith('odom')]
        for conn, _, raw in reader.messages(connections=conns):
            msg = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
            p, s = msg.pose.pose.position, msg.header.stamp
            out.append((s.sec + s.nanosec * 1e-9, p.x, p.y))
    return np.array(out).reshape(-1, 3)


def names_model(model: ControlledMarkovChain, context: str) -> ControlledMarkovChain:
    """
    Return a model of ``model``'s zones under ``context``, for its names only.

    A room world has no chain of its own: the demo reads only the state and decision
    names of its model, so the arrays are placeholders (uniform, no payoff).
    """
    names = ContextStates.of(model.zones, context).names
    m, K = len(names), model.K
    return ControlledMarkovChain(names, model.decisions, np.full((K, m, m), 1.0 / m),
                                 np.zeros((K, m, m)), context=context)


def per_bump(objs):
    """Payoff per bump of each presentation."""
    return [o['payoff'] / len(o['decisions']) for o in objs]


def learn_again(model, objs, seed=0):
    """Beliefs after each presentation, and the posterior samples after the last."""
    from bumper_mdp.mdp.posterior import sample, SAMPLES
    from bumper_mdp.mdp.teaching import SimulatedLearner
    learner = SimulatedLearner(model.m, model.K, seed)
    learner.take([presentation_from_obj(o, model.states, model.decisions) for o in objs])
    return learner.beliefs, sample(learner.est, SAMPLES, np.random.default_rng(seed))


def read_summary(out):
    """Read a demo folder's ``summary.json``; InputError naming what does not fit."""
    try:
        summary = json.loads((out / 'summary.json').read_text())
    except (OSError, ValueError, RecursionError) as e:
        raise InputError('DIR', str(out), f'no readable demo summary.json: '
                         f'{str(e)[:200]}') from None
    if not isinstance(summary, dict):
        raise InputError('summary.json', type(summary).__name__, 'must be a JSON object')
    for key, kinds in (('model_file', str), ('switch_time', (int, float, dict))):
        if not isinstance(summary.get(key), kinds) or isinstance(summary.get(key), bool):
            raise InputError(f'summary.json: {key}', summary.get(key), 'missing or not a '
                             'demo summary')
    sessions = summary.get('sessions', ['demo'])
    if not (isinstance(sessions, list) and sessions and
            all(isinstance(x, str) and x and '/' not in x for x in sessions)):
        raise InputError('summary.json: sessions', sessions, 'must be session names')
    return summary


def read_session_lines(out, sessions):
    """Yield each session file's presentation objects; InputError names a bad line."""
    for session in sessions:
        path = out / f'{session}.jsonl'
        for lineno, line in iter_lines(path):
            if not isinstance(line, str):  # not UTF-8
                raise InputError(f'{path}:{lineno}: {line.field}', line.value, line.reason)
            obj = load_obj(line)
            if not isinstance(obj, dict):
                raise InputError(f'{path}:{lineno}', type(obj).__name__, 'must be a JSON '
                                 'object')
            for key in ('t_start', 't_end'):
                finite_number(f'{path}:{lineno}: {key}', obj.get(key))
            yield obj


def draw_reactions(ax, objs, states):
    """Draw the turn of every reaction per presentation, and the count of distinct ones."""
    import math
    markers = ('o', 's', '^', 'v', 'D', 'x')
    seen, sizes = set(), []
    for q, o in enumerate(objs, 1):
        for s, t in zip(o['states'], o.get('turns') or []):
            seen.add((s, int(round(math.degrees(t) / 15.0))))
        sizes.append(len(seen))
    for n, state in enumerate(states):
        pts = [(q, math.degrees(t)) for q, o in enumerate(objs, 1)
               for s, t in zip(o['states'], o.get('turns') or []) if s == state]
        if pts:
            ax.plot(*zip(*pts), markers[n % len(markers)], ms=4, alpha=0.6, label=state)
    ax.set_xlabel('presentation')
    ax.set_ylabel('turn driven (degrees, + = left)')
    ax.set_title('the reactions run: the set grows as the learner tries turns')
    twin = ax.twinx()
    twin.step(range(1, len(sizes) + 1), sizes, where='post', color='k', lw=1)
    twin.set_ylabel('distinct (bumper, turn) reactions so far (15 degree bins)')
    ax.legend(fontsize=8, loc='upper left')


def draw(out_dir, path=None):
    """Draw ``report.png`` (or ``path``) from a demo's output folder; returns its path."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from bumper_mdp.mdp.direct import all_strategies, brute_force
    from bumper_mdp.mdp.posterior import gains, LEVEL
    out = Path(out_dir)
    summary = read_summary(out)
    model = load_model(summary['model_file'])
    if summary.get('context', DEFAULT_CONTEXT) != DEFAULT_CONTEXT:
        model = names_model(model, summary['context'])
    sessions = summary.get('sessions', ['demo'])  # a fleet: one per robot
    objs = sorted(read_session_lines(out, sessions), key=lambda o: o['t_end'])
    switch = summary['switch_time']  # a fleet: per session, each robot's own clock

    def switch_of(o):
        return switch.get(o.get('session'), 0.0) if isinstance(switch, dict) else switch
    phase1 = [o for o in objs if o['t_end'] <= switch_of(o)]
    phase2 = [o for o in objs if o['t_start'] > switch_of(o)]
    discover = bool(summary.get('discover'))
    # discovering, phase 2's decisions are only the nearest named ones: the named
    # strategies are judged on what the operator showed
    beliefs, (P, r) = learn_again(model, phase1 if discover and phase1 else objs)
    strategies = [tuple(f) for f in all_strategies(model.m, model.K)]

    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    ax = axes[0, 0]
    for objs_, color, label in ((phase1, 'tab:gray', 'phase 1: the operator teaches'),
                                (phase2, 'tab:blue', 'phase 2: the learned policy')):
        q = [objs.index(o) + 1 for o in objs_]
        ax.plot(q, per_bump(objs_), 'o-', color=color, label=label)
        if objs_:
            ax.axhline(np.mean(per_bump(objs_)), color=color, ls='--', lw=1)
    unit = 'm' if summary['world'] == 'room' else 'payoff'
    if discover and beliefs:
        lo, hi = beliefs[-1].interval
        ax.axhspan(lo, hi, color='tab:orange', alpha=0.2,
                   label=f'best shown strategy {format_strategy(beliefs[-1].strategy)}, '
                   f'{LEVEL:.0%} interval')
    ax.set_xlabel('presentation')
    ax.set_ylabel(f'payoff per bump ({unit}); dashed: mean')
    ax.set_title('what each presentation earned')
    ax.legend(fontsize=8)

    ax = axes[0, 1]
    ax.plot(range(1, len(beliefs) + 1), [b.confidence for b in beliefs], 'o-',
            color='tab:purple')
    ax.axhline(summary['confidence_threshold'], color='k', ls=':', lw=1,
               label=f'threshold {summary["confidence_threshold"]}')
    ax.axvline(len(phase1) + 0.5, color='tab:blue', ls='--', lw=1, label='phase 2 begins')
    ax.set_ylim(0, 1.05)
    ax.set_xlabel('presentation')
    ax.set_ylabel('P(learned strategy is the optimum)')
    ax.set_title("the learner's confidence")
    ax.legend(fontsize=8, loc='lower right')

    ax = axes[1, 0]
    learned = beliefs[-1].strategy
    if discover:
        draw_reactions(ax, objs, model.states)
    else:
        lo_q, hi_q = (1 - LEVEL) / 2, (1 + LEVEL) / 2
        for n, f in enumerate(strategies):
            v = gains(P, r, f)
            lo, mid, hi = np.quantile(v, [lo_q, 0.5, hi_q])
            color = 'tab:green' if f == learned else 'tab:gray'
            ax.errorbar(n, mid, yerr=[[mid - lo], [hi - mid]], fmt='o', color=color,
                        capsize=4)
        if summary['world'] == 'markov':
            truth = brute_force(model.P, model.r)
            ax.plot(range(len(strategies)), [v for _, v in truth.table], 'x', color='k',
                    label='true V')
            ax.legend(fontsize=8)
        ax.set_xticks(range(len(strategies)), [format_strategy(f) for f in strategies])
        ax.set_xlabel('strategy (green: learned)')
        ax.set_ylabel(f'V, mean payoff per step ({LEVEL:.0%} credible interval)')
        ax.set_title('what every strategy is worth, at the end')

    ax = axes[1, 1]
    if summary['world'] == 'room':
        from bumper_mdp.sim.room import load_room
        room = load_room(summary['room_file'])
        for a, b in room.segments:
            ax.plot([a[0], b[0]], [a[1], b[1]], color='k', lw=2)
        track = path_of(out / sessions[0])
        first = switch_of({'session': sessions[0]})
        for sel, color, label in ((track[:, 0] < first, 'tab:gray', 'phase 1'),
                                  (track[:, 0] >= first, 'tab:blue', 'phase 2')):
            ax.plot(track[sel, 1], track[sel, 2], '.', ms=1.5, color=color, label=label)
        ax.set_aspect('equal')
        ax.set_xlabel('x (m, odom)')
        ax.set_ylabel('y (m)')
        ax.set_title(f'the robot\'s path in {Path(summary["room_file"]).stem}'
                     + (' (robot 1)' if len(sessions) > 1 else ''))
        ax.legend(fontsize=8, markerscale=8)
    else:
        ax.axis('off')
        ax.text(0.02, 0.6, 'Markov world: no room to draw.\n\n'
                f'learned {format_strategy(learned)}, true optimum '
                f'{format_strategy(brute_force(model.P, model.r).strategy)}',
                fontsize=11, transform=ax.transAxes)

    def shown(v):
        return 'n/a' if v is None else f'{v:.2f}'
    fig.suptitle(f'bumper_mdp demo, {summary["world"]} world: operator '
                 f'{shown(summary["operator_mean_payoff"])} per bump, policy '
                 f'{shown(summary["policy_mean_payoff"])} per bump', fontsize=13)
    fig.tight_layout()
    target = Path(path) if path else out / 'report.png'
    fig.savefig(target, dpi=110)
    plt.close(fig)
    return target
