"""
Which reaction strategy is best depends on the room: useful path per bump.

Each pure strategy drives a world exactly as policy_executor would (the same
manoeuvres, default parameters, 20 Hz control, :class:`Drive`) for ``seconds`` of
simulated time from several seeded starts; the useful path is forward travel,
back-ups excluded, measured on the true pose. Two worlds: the kinematic room, with
the reactions timed (exact there), and MuJoCo physics, with the reactions closed on
the wheel-encoder odometry as the executor's default runs them; the table puts each
strategy's value in both side by side and says whether the kinematic world's best is
still the best in physics.
"""

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from bumper_mdp.io.resources import config_dir
from bumper_mdp.mdp.angles import wrap_angle
from bumper_mdp.mdp.direct import all_strategies
from bumper_mdp.mdp.model import format_strategy
from bumper_mdp.mdp.context import ContextTracker, Observation
from bumper_mdp.robot.reactions import (ClosedLoop, ClosedLoopRun, DEFAULT_MANOEUVRE,
                                        manoeuvre, ManoeuvreRun, OdomSample)
from bumper_mdp.sim.room import BUMPERS, load_room
from bumper_mdp.sim.worlds import WORLDS, WorldOptions

#: The executor's control period (20 Hz), as lock-stepped base_sim integrates it.
DT = 0.05
#: The worlds compared, and how the executor's reactions run in each.
CONTROL = {'room': 'timed', 'mujoco': 'odometry'}


class Drive:
    """
    A world driven reaction by reaction, as the executor drives it.

    Cruise at ``forward_speed`` until a bump; then the manoeuvre, from its first
    control tick (``DT``); a new bump while reacting ends it, and is the next
    decision's bump, as in the executor; then cruise again. The useful path is what
    the robot travels cruising, on its true pose. ``world``: a kind of
    :data:`bumper_mdp.sim.worlds.WORLDS` that drives a room; ``control``: the
    reactions ``timed`` or closed on the ``odometry`` (default: :data:`CONTROL`).
    """

    def __init__(self, room, seed, settings=DEFAULT_MANOEUVRE, world='room',
                 control: Optional[str] = None):
        options = WorldOptions(radius=0.17, turn_angles=settings.turn_angles,
                               metres_per_payoff=1.0)
        self.w = WORLDS[world].build(room, np.random.default_rng(seed), options)
        self.s = settings
        self.control = CONTROL[world] if control is None else control
        self.ticks = 0  # control ticks so far: time is counted, never summed in floats
        self.state = None
        #: what was observed at the current bump, for context states
        self.tracker = ContextTracker()
        self.seen: Optional[Observation] = None

    @property
    def t(self):
        """Return the simulated time (s)."""
        return self.ticks * DT

    def pose(self) -> Tuple[float, float, float]:
        """Return the true ``(x, y, theta)``: physics keeps it apart from the odometry."""
        truth = getattr(self.w, 'truth', None)
        return truth if truth is not None else (self.w.x, self.w.y, self.w.theta)

    def odom(self, now) -> OdomSample:
        """Return the world's odometry as the executor receives it, stamped ``now``."""
        w = self.w
        return OdomSample(now, w.x, w.y, w.theta, w.v, w.w)

    def _cruise(self, until):
        """Drive forward until a bump; return (useful path, the state bumped or None)."""
        useful = 0.0
        while self.t < until:
            x, y, _ = self.pose()
            fired = self.w.step(self.s.forward_speed, 0.0, DT)
            self.ticks += 1
            x1, y1, _ = self.pose()
            step = math.hypot(x1 - x, y1 - y)
            useful += step
            self.tracker.moved(step)
            if fired:
                self.seen = self.tracker.bumped(BUMPERS.index(fired))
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
        The turn is the true heading change; a new bump during the manoeuvre ends it with
        no useful path, that bump being the next state.
        """
        m = manoeuvre(angle, self.s.backup_speed, self.s.backup_duration, self.s.turn_rate)
        yaw0, start = self.pose()[2], self.ticks
        # the executor's own run of it, on whole ticks since the bump, as lock-stepped
        # base_sim integrates it
        if self.control == 'timed':
            run = ManoeuvreRun(m, 0.0)
        else:
            run = ClosedLoopRun(m, 0.0, self.odom(0.0), ClosedLoop())
        while True:
            now = (self.ticks - start) * DT
            run.observe(self.odom(now))
            cmd = run.command(now)
            if cmd is None:
                break
            fired = self.w.step(cmd[0], cmd[1], DT)
            self.ticks += 1
            if fired:
                self.state = BUMPERS.index(fired)
                self.seen = self.tracker.bumped(self.state)
                return wrap_angle(self.pose()[2] - yaw0), 0.0, self.state
        turn = wrap_angle(self.pose()[2] - yaw0)
        useful, self.state = self._cruise(self.t + 600.0 if until is None else until)
        return turn, useful, self.state


def drive(room, strategy, seed, seconds, settings=DEFAULT_MANOEUVRE, world='room'):
    """Return (useful metres per bump, covered m^2, bumps) of a pure strategy for a run."""
    d = Drive(room, seed, settings, world)
    useful, state = d.first_bump(seconds)
    bumps = 0
    while state is not None and d.t < seconds:
        bumps += 1
        _, path, state = d.react(settings.turn_angles[strategy[state]], seconds)
        useful += path
    return useful / max(bumps, 1), d.w.covered_area, bumps


@dataclass(frozen=True)
class Cell:
    """One strategy in one room and world: mean useful path per bump over the starts."""

    mean: float     # m per bump
    se: float       # its standard error over the starts
    area: float     # mean covered area, m^2


def _drive_cell(job):
    path, strategy, seed, seconds, world = job
    return drive(load_room(path), strategy, seed, seconds, world=world)[:2]


def table(rooms, strategies, seeds, seconds, world, pool=None):
    """Return ``{room path: [Cell per strategy]}`` driven in ``world``."""
    jobs = [(str(p), f, s, seconds, world) for p in rooms for f in strategies for s in seeds]
    runs = iter((pool.map if pool is not None else map)(_drive_cell, jobs))
    out = {}
    for p in rooms:
        cells = []
        for _ in strategies:
            r = np.array([next(runs) for _ in seeds])
            se = r[:, 0].std(ddof=1) / np.sqrt(len(r)) if len(r) > 1 else 0.0
            cells.append(Cell(float(r[:, 0].mean()), float(se), float(r[:, 1].mean())))
        out[p] = cells
    return out


def main(quick=False):
    """Print every pure strategy's useful path per bump in every room, in both worlds."""
    import multiprocessing
    runs = {'room': (120.0 if quick else 600.0, range(2 if quick else 8)),
            'mujoco': (120.0 if quick else 300.0, range(2 if quick else 8))}
    rooms = sorted((config_dir() / 'rooms').glob('*.yaml'))
    strategies = list(all_strategies(2, 2))
    with multiprocessing.get_context('spawn').Pool(2) as pool:
        tables = {w: table(rooms, strategies, seeds, seconds, w, pool)
                  for w, (seconds, seeds) in runs.items()}
    print('== useful path per bump (m) of the pure strategies, true pose; '
          '1 = back_turn_left, 2 = back_turn_right')
    for w, (seconds, seeds) in runs.items():
        print(f'  {w:<7} {seconds:.0f} s simulated x {len(seeds)} starts per room, '
              f'reactions {CONTROL[w]}')
    print('  mean +- standard error over the starts, (covered area)')
    names = ''.join(f'{format_strategy(f):>22}' for f in strategies)
    print(f'  {"room":<10} {"world":<7}{names}   best')
    for p in rooms:
        best = {}
        for w in runs:
            cells = tables[w][p]
            best[w] = int(np.argmax([c.mean for c in cells]))
            print(f'  {p.stem:<10} {w:<7}' + ''.join(f'{c.mean:6.2f}+-{c.se:4.2f} '
                                                     f'({c.area:4.1f}m2)' for c in cells)
                  + f'   {format_strategy(strategies[best[w]])}')
        phys = tables['mujoco'][p]
        k, m = best['room'], best['mujoco']
        near = phys[m].mean - phys[k].mean <= 2 * math.hypot(phys[m].se, phys[k].se)
        same = 'yes' if k == m else (
            f'no, {phys[k].mean:.2f} against {phys[m].mean:.2f} '
            f'({phys[k].mean / phys[m].mean:.2f}x; within 2 standard errors: '
            f'{"yes" if near else "no"})')
        print(f'  {"":<10} transfer: the kinematic best {format_strategy(strategies[k])} '
              f'is the best in physics: {same}')
