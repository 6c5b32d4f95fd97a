"""
The closed-loop demo with command horizons against the fixed tick, in one run.

Each run is ``bumper-mdp demo`` (every node in its own process over DDS, base_sim
lock-stepped) with the same seed three times: the drivers promising how long each
command holds, so base_sim integrates a whole segment in one step (the default);
``--no-horizon``, one step per command (the fixed tick); and the fixed tick with
``--lockstep-timeout 0.5``, so that base_sim waits for every late command instead of
stepping on after 0.05 s (the fixed tick driven as commanded on a busy machine, and
slower). Printed per run: the wall time of the two
phases (node start-up excluded) and the whole run, the learned strategy, the
operator's and the policy's mean payoff per bump with their 90% intervals, and
how the reactions were driven: the turn each reaction made (from the recorded
odometry, degrees; the manoeuvre commands 90 degrees, which whole time steps of
0.05 s make 91.7). The room world runs the README's command (L room, seeds 1-6;
``--quick``: 1-2); the markov world the paper experiment (Table 1).

No test of its own: it times the demos that test_demo_ros.py and test_base_sim_ros.py
test; ``bumper-mdp bench horizon --quick`` runs it.
"""

import contextlib
import io
import math
import os
from pathlib import Path
import tempfile
import time
from typing import Any, Dict, Tuple

import numpy as np


#: The modes compared: label and the demo's options that make it.
MODES: Tuple[Tuple[str, Dict[str, Any]], ...] = (
    ('horizon', {}), ('fixed tick', {'horizon': False}),
    ('fixed, waits', {'horizon': False, 'lockstep_timeout': 0.5}))


def one_demo(world, seed, extra):
    """Run one demo quietly; return its summary with the whole run's wall time."""
    from bumper_mdp.app.demo import Demo
    from bumper_mdp.app.demo_args import DemoOptions
    with tempfile.TemporaryDirectory() as out:
        args = DemoOptions(world=world, seed=seed, out=out, **extra)
        t0 = time.monotonic()
        with contextlib.redirect_stdout(io.StringIO()):
            summary = Demo(args).main()
        summary['total_wall_seconds'] = time.monotonic() - t0
        summary['turns'] = turns_driven(Path(out) / 'demo')
        summary['recorded'] = (Path(out) / 'demo.jsonl').read_text().splitlines()
    return summary


def turns_driven(bag):
    """Return the turn of every reaction in a recording (degrees, absolute)."""
    from rosbags.highlevel import AnyReader
    from bumper_mdp.mdp.angles import wrap_angle
    from bumper_mdp.nodes.messages import yaw_of  # read as the recorder reads it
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
                odom.append((t, yaw_of(msg.pose.pose.orientation), msg.twist.twist.linear.x))
    out = []
    for start, end in zip(bumps, bumps[1:]):
        leg = [o for o in odom if start <= o[0] <= end]
        cruise = [o for o in leg if o[2] > 0.0]
        if leg and cruise:  # the heading at the bump, and once it drives on
            out.append(abs(math.degrees(wrap_angle(cruise[0][1] - leg[0][1]))))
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
          'command) and the fixed tick waiting for every command; wall s of both '
          'phases, start-up excluded (whole run in brackets)')
    ratios = []
    for world, seed in runs:
        res = {label: one_demo(world, seed, extra) for label, extra in MODES}
        fast, fixed = res['horizon'], res['fixed tick']
        ratios.append(fast['wall_seconds'] / fixed['wall_seconds'])
        print(f'  {world} seed {seed}: ' + '; '.join(
            f'{label} {s["wall_seconds"]:.1f} s ({s["total_wall_seconds"]:.1f}), '
            f'{s["speed_up"]:.0f}x' for label, s in res.items())
            + f'; ratio horizon / fixed tick {ratios[-1]:.2f}')
        for label, s in res.items():
            print(f'    {label:12s}: {s["presentations"]} taught, learned '
                  f'{s["strategy_index"]}, operator {interval(s, "operator_mean_payoff")}, '
                  f'policy {interval(s, "policy_mean_payoff")} per bump; '
                  + (turn_figures(s['turns']) if world == 'room' else ''))
        for label in ('fixed tick', 'fixed, waits'):
            other = res[label]
            print(f'    horizon against {label}: same strategy '
                  f'{fast["strategy_index"] == other["strategy_index"]}; 90% intervals '
                  f'overlap: operator {overlap(fast, other, "operator_mean_payoff")}, '
                  f'policy {overlap(fast, other, "policy_mean_payoff")}')
    print(f'  wall time ratio horizon / fixed tick: median '
          f'{sorted(ratios)[len(ratios) // 2]:.2f}, worst {max(ratios):.2f}')
    return ratios
