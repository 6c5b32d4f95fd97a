"""
Which reaction strategy is best depends on the room: useful path per bump.

Each pure strategy drives the room world exactly as policy_executor would (the same
manoeuvres, default parameters, 20 Hz control) for ``minutes`` of simulated time
from several seeded starts; the useful path is forward travel, back-ups excluded.
"""

import math

import numpy as np

from bumper_mdp.io.resources import config_dir
from bumper_mdp.mdp.direct import all_strategies
from bumper_mdp.mdp.model import format_strategy
from bumper_mdp.robot.reactions import DEFAULT_MANOEUVRE
from bumper_mdp.sim.room import BUMPERS, load_room, RoomWorld


def drive(room, strategy, seed, seconds, dt=0.05, settings=DEFAULT_MANOEUVRE):
    """Return (useful metres per bump, covered m^2, bumps) for one run."""
    v = settings.forward_speed
    w = RoomWorld(room, np.random.default_rng(seed))
    t, active, useful, bumps = 0.0, None, 0.0, 0
    while t < seconds:
        if active is None:
            cmd = (v, 0.0)
        else:
            m, t0 = active
            cmd = m.command_at(t - t0)
            if cmd is None:
                active, cmd = None, (v, 0.0)
        x, y = w.x, w.y
        fired = w.step(*cmd, dt)
        if cmd[0] > 0:
            useful += math.hypot(w.x - x, w.y - y)
        if fired and active is None:
            bumps += 1
            k = strategy[BUMPERS.index(fired)]
            active = (settings.of(k), t)
        t += dt
    return useful / max(bumps, 1), w.covered_area, bumps


def main(quick=False):
    """Print the useful path per bump of every pure strategy in every shipped room."""
    seconds = 120.0 if quick else 600.0
    seeds = range(2 if quick else 8)
    rooms = sorted((config_dir() / 'rooms').glob('*.yaml'))
    print(f'== useful path per bump (m) of the pure strategies, {seconds:.0f} s simulated '
          f'x {len(seeds)} starts per room; 1 = back_turn_left, 2 = back_turn_right')
    strategies = list(all_strategies(2, 2))
    print('  mean +- standard error over the starts, (covered area)')
    print(f'  {"room":<10} ' + ''.join(f'{format_strategy(f):>22}' for f in strategies)
          + '   best')
    for path in rooms:
        room = load_room(path)
        cells = []
        for f in strategies:
            runs = np.array([drive(room, f, s, seconds)[:2] for s in seeds])
            se = runs[:, 0].std(ddof=1) / np.sqrt(len(runs)) if len(runs) > 1 else 0.0
            cells.append((runs[:, 0].mean(), se, runs[:, 1].mean()))
        best = int(np.argmax([c[0] for c in cells]))
        print(f'  {room.name:<10} ' + ''.join(f'{c[0]:6.2f}+-{c[1]:4.2f} ({c[2]:4.1f}m2)'
                                              for c in cells)
              + f'   {format_strategy(strategies[best])}')
