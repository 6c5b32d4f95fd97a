"""
The closed-loop demo with command horizons against the fixed tick, in one run.

Each run is ``bumper-mdp demo`` (every node in its own process over DDS, base_sim
lock-stepped) with the same seed twice: the drivers promising how long each command
holds, so base_sim integrates a whole segment in one step (the default), and
``--no-horizon``, one step per command. Printed per run: the wall time of the two
phases (node start-up excluded) and the whole run, the learned strategy, the
operator's and the policy's mean payoff per bump with their 90% intervals, and
how the reactions were driven: the turn each reaction made (from the recorded
odometry, degrees; the manoeuvre commands 90 degrees, which whole time steps of
0.05 s make 91.7). The room world runs the README's command (L room, seeds 1-6;
``--quick``: 1-2); the markov world the paper experiment (Table 1).
"""

import contextlib
import io
import math
import os
from pathlib import Path
import tempfile
import time

import numpy as np


def one_demo(world, seed, horizon):
    """Run one demo quietly; return its summary with the whole run's wall time."""
    from bumper_mdp.cli import build_parser
    from bumper_mdp.demo import Demo
    with tempfile.TemporaryDirectory() as out:
        argv = ['demo', '--world', world, '--seed', str(seed), '--out', out]
        args = build_parser().parse_args(argv + ([] if horizon else ['--no-horizon']))
        t0 = time.monotonic()
        with contextlib.redirect_stdout(io.StringIO()):
            summary = Demo(args).main()
        summary['total_wall_seconds'] = time.monotonic() - t0
        summary['turns'] = turns_driven(Path(out) / 'demo')
    return summary


def turns_driven(bag):
    """Return the turn of every reaction in a recording (degrees, absolute)."""
    from rosbags.highlevel import AnyReader
    odom, bumps = [], []
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic.strip('/') in ('odom', 'bumper')]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            header = msg if conn.topic.strip('/') == 'bumper' else msg.header
            t = header.stamp.sec + header.stamp.nanosec * 1e-9
            if conn.topic.strip('/') == 'bumper':
                bumps.append(t)
            else:
                q = msg.pose.pose.orientation
                odom.append((t, 2 * math.atan2(q.z, q.w), msg.twist.twist.linear.x))
    out = []
    for start, end in zip(bumps, bumps[1:]):
        leg = [o for o in odom if start <= o[0] <= end]
        cruise = [o for o in leg if o[2] > 0.0]
        if leg and cruise:  # the heading at the bump, and once it drives on
            turn = (cruise[0][1] - leg[0][1] + math.pi) % (2 * math.pi) - math.pi
            out.append(abs(math.degrees(turn)))
    return out


def turn_figures(turns):
    """Format the turns driven: mean, sd, min and max in degrees."""
    if not turns:
        return 'no turns recorded'
    t = np.array(turns)
    return (f'turns {t.mean():.1f} deg (sd {t.std():.1f}, {t.min():.1f} to {t.max():.1f}, '
            f'{len(t)} reactions)')


def interval(s, name):
    """Format a mean payoff per bump and its 90% interval."""
    v, ci = s[name], s[name + '_interval']
    if v is None:
        return 'n/a'
    return f'{v:.2f}' + (f' [{ci[0]:.2f}, {ci[1]:.2f}]' if ci else '')


def overlap(a, b, name):
    """Tell whether the 90% intervals of ``name`` of two runs meet; None if one has none."""
    ca, cb = a[name + '_interval'], b[name + '_interval']
    if not ca or not cb:
        return None
    return ca[0] <= cb[1] and cb[0] <= ca[1]


def main(quick=False):
    """Print the demo's wall time and figures with horizons and with the fixed tick."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    runs = [('room', s) for s in ((1, 2) if quick else range(1, 7))] + [('markov', 0)]
    print('== horizon: bumper-mdp demo, the drivers promising how long each command '
          'holds (one base_sim step per segment) against the fixed tick (one step per '
          'command); wall s of both phases, start-up excluded (whole run in brackets)')
    ratios = []
    for world, seed in runs:
        fast, fixed = one_demo(world, seed, True), one_demo(world, seed, False)
        ratios.append(fast['wall_seconds'] / fixed['wall_seconds'])
        same = fast['strategy_index'] == fixed['strategy_index']
        print(f'  {world} seed {seed}: horizon {fast["wall_seconds"]:.1f} s '
              f'({fast["total_wall_seconds"]:.1f}), {fast["speed_up"]:.0f}x real time; '
              f'fixed tick {fixed["wall_seconds"]:.1f} s ({fixed["total_wall_seconds"]:.1f}), '
              f'{fixed["speed_up"]:.0f}x; ratio {ratios[-1]:.2f}')
        for label, s in (('horizon', fast), ('fixed tick', fixed)):
            print(f'    {label:10s}: {s["presentations"]} taught, learned '
                  f'{s["strategy_index"]}, operator {interval(s, "operator_mean_payoff")}, '
                  f'policy {interval(s, "policy_mean_payoff")} per bump; '
                  + (turn_figures(s['turns']) if world == 'room' else ''))
        print(f'    same strategy: {same}; 90% intervals overlap: operator '
              f'{overlap(fast, fixed, "operator_mean_payoff")}, policy '
              f'{overlap(fast, fixed, "policy_mean_payoff")}')
    print(f'  wall time ratio horizon / fixed tick: median '
          f'{sorted(ratios)[len(ratios) // 2]:.2f}, worst {max(ratios):.2f}')
    return ratios
