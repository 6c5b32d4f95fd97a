"""
Which reaction strategy is best depends on the room: useful path per bump.

Each pure strategy drives the room world exactly as policy_executor would (the same
manoeuvres, default parameters, 20 Hz control, :class:`Drive`) for ``seconds`` of
simulated time from several seeded starts; the useful path is forward travel,
back-ups excluded.
"""

import math

import numpy as np

from bumper_mdp.io.resources import config_dir
from bumper_mdp.mdp.angles import wrap_angle
from bumper_mdp.mdp.direct import all_strategies
from bumper_mdp.mdp.model import format_strategy
from bumper_mdp.robot.reactions import DEFAULT_MANOEUVRE, manoeuvre, ManoeuvreRun
from bumper_mdp.sim.room import BUMPERS, load_room, RoomWorld

#: The executor's control period (20 Hz), as lock-stepped base_sim integrates it.
DT = 0.05


class Drive:
    """
    A room world driven reaction by reaction, as the executor drives it.

    Cruise at ``forward_speed`` until a bump; then the manoeuvre, from its first
    control tick (``DT``), a bump while reacting being no decision's bump; then cruise
    again. The useful path is what the robot travels cruising.
    """

    def __init__(self, room, seed, settings=DEFAULT_MANOEUVRE):
        self.w = RoomWorld(room, np.random.default_rng(seed))
        self.s = settings
        self.ticks = 0  # control ticks so far: time is counted, never summed in floats
        self.state = None

    @property
    def t(self):
        """Return the simulated time (s)."""
        return self.ticks * DT

    def _cruise(self, until):
        """Drive forward until a bump; return (useful path, the state bumped or None)."""
        useful = 0.0
        while self.t < until:
            x, y = self.w.x, self.w.y
            fired = self.w.step(self.s.forward_speed, 0.0, DT)
            self.ticks += 1
            useful += math.hypot(self.w.x - x, self.w.y - y)
            if fired:
                return useful, BUMPERS.index(fired)
        return useful, None

    def first_bump(self, until=math.inf):
        """Cruise to the first bump; return (useful path, the state bumped or None)."""
        useful, self.state = self._cruise(until)
        return useful, self.state

    def react(self, angle, until=None):
        """
        Run one reaction in the current state; return (turn driven, useful path, next state).

        ``until``: the simulated time the cruise after it ends at (None: 600 s later).
        """
        m = manoeuvre(angle, self.s.backup_speed, self.s.backup_duration, self.s.turn_rate)
        yaw0, start = self.w.theta, self.ticks
        # the executor's own run of it, on whole ticks since the bump, as lock-stepped
        # base_sim integrates it
        run = ManoeuvreRun(m, 0.0)
        while True:
            cmd = run.command((self.ticks - start) * DT)
            if cmd is None:
                break
            self.w.step(cmd[0], cmd[1], DT)
            self.ticks += 1
        turn = wrap_angle(self.w.theta - yaw0)
        useful, self.state = self._cruise(self.t + 600.0 if until is None else until)
        return turn, useful, self.state


def drive(room, strategy, seed, seconds, settings=DEFAULT_MANOEUVRE):
    """Return (useful metres per bump, covered m^2, bumps) of a pure strategy for a run."""
    d = Drive(room, seed, settings)
    useful, state = d.first_bump(seconds)
    bumps = 0
    while state is not None and d.t < seconds:
        bumps += 1
        _, path, state = d.react(settings.turn_angles[strategy[state]], seconds)
        useful += path
    return useful / max(bumps, 1), d.w.covered_area, bumps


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
