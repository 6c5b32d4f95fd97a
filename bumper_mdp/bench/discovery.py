"""
Reaction discovery in the shipped rooms: a robot shown +-90 degrees against the oracle.

Driven as the nodes drive (the executor's manoeuvre, 20 Hz control, ``bench rooms``'s
room world), in presentations of ``BUMPS`` bumps. The operator teaches the first
``TEACH`` presentations, each a random one of the four +-90 degree strategies; then
the learner's :class:`~bumper_mdp.robot.discovery.Discovery` chooses every presentation
from every step learned (the turn actually driven, measured by the heading change,
and the useful path to the next bump).

Printed per room, median over the seeds: the oracle (the best angle per bumper state
by grid search over the reaction space), the best +-90 degree strategy, what the
robot made in presentations 31-40 and its ratios to both, the worst window of 10
consecutive presentations once the learner drives (as a share of the best +-90),
and the reactions it settled on; and the chain check (:func:`chain_check`): what the
robot's own model, fed ten runs of steps under random strategies, picks and makes,
and where it ranks the oracle.

Then, on the held-out seeds: the bumper zones alone with on-policy records against
the chain alone; a fleet of :data:`FLEET` robots feeding one learner; and each of
:data:`CONTEXTS` (:mod:`bumper_mdp.mdp.context`): discovery over the context states,
as ratios to the oracle pair, the best +-90 and the bumper zones alone, and its chain
check (:func:`context_row`).
"""

import copy
from dataclasses import dataclass
import math

import numpy as np

from bumper_mdp.bench.rooms import Drive
from bumper_mdp.io.resources import config_dir
from bumper_mdp.mdp.context import CONTEXT_KINDS, ContextStates, DEFAULT_CONTEXT
from bumper_mdp.robot.context_choice import chosen, score_contexts
from bumper_mdp.robot.discovery import Discovery, ReactionSpace
from bumper_mdp.robot.reactions import reaction_name
from bumper_mdp.sim.room import BUMPERS, load_room

PRESENTATIONS, BUMPS, TEACH = 40, 8, 4
#: The figures compare presentations 31-40 (0-based from 30).
LATE = 30
#: The +-90 degree strategies an operator shows: (left bumper, right bumper) turns.
SHOWN = [(a, b) for a in (math.pi / 2, -math.pi / 2) for b in (math.pi / 2, -math.pi / 2)]


def present(drive, angles, bumps=BUMPS, context=None, observed=None):
    """
    Drive one presentation of a turn per state; return (states, turns, step paths).

    ``context``: the :class:`~bumper_mdp.mdp.context.ContextStates` the states are
    of (None: the bumper zones); ``angles`` has a turn per state. ``observed``: a list
    that gets what was observed at each bump.
    """
    def state():
        if observed is not None:
            observed.append(drive.seen)
        return drive.state if context is None else context.state(drive.seen)
    states, turns, steps = [state()], [], []
    for _ in range(bumps):
        turn, useful, nxt = drive.react(angles[states[-1]])
        turns.append(turn)
        steps.append(useful)
        states.append(None if nxt is None else state())
        if nxt is None:
            break
    return states, turns, steps


def run(room, seed, space, share, presentations=PRESENTATIONS, bumps=BUMPS, teach=TEACH,
        fixed=None, then=None, switch=None, context=None, records=True):
    """
    Return the path per bump of each presentation and the final incumbent's angles.

    ``fixed``: a strategy driven from the start instead (no operator). ``switch``: a
    strategy driven after the operator's presentations instead of discovery's.
    ``then``: a fixed strategy also driven, on a copy of the world taken after
    presentation 30, over presentations 31-40; its path per bump of those is returned
    third (None without ``then``). ``context``: a context kind's name; a strategy given
    per zone turns alike in each context, and so does the operator's. ``records``:
    discovery keeps on-policy records (False: the chain alone, to compare).
    """
    rng = np.random.default_rng(seed + 1000)
    states = ContextStates.of(BUMPERS, context or DEFAULT_CONTEXT)
    fixed, then, switch = (None if f is None else tuple(f) if len(f) == states.m
                           else states.spread(f) for f in (fixed, then, switch))
    d = Discovery.over(states.names, space or ReactionSpace.from_list(fixed or switch), share,
                       records)
    drive = Drive(room, seed)
    drive.first_bump()
    out, fork = [], None
    for q in range(presentations):
        if q == LATE and then is not None:
            fork = copy.deepcopy(drive)
        trial = None
        if fixed is not None:
            angles = fixed
        elif q < teach:
            angles = states.spread(SHOWN[rng.integers(len(SHOWN))])
        elif switch is not None:
            angles = switch
        else:
            f, trial = d.choose(rng, bumps)
            # a state never bumped while taught: nothing to run there yet, the
            # operator shows one more presentation
            angles = d.angles(f) if f is not None else \
                states.spread(SHOWN[rng.integers(len(SHOWN))])
        seen, turns, steps = present(drive, angles, bumps, states)
        d.learn(seen, turns, steps, trial, strategy=[d.space.nearest(a) for a in angles])
        out.append(sum(steps) / len(steps))
    inc = d.incumbent()
    then_per = None
    if fork is not None:
        then_per = [np.mean(present(fork, then, bumps, states)[2])
                    for _ in range(LATE, presentations)]
    return np.array(out), (d.angles(inc) if inc else None), then_per


def fleet_run(room, seed, space, share, robots=None, presentations=PRESENTATIONS,
              bumps=BUMPS, teach=TEACH, context=None):
    """
    Return each robot's path per bump of each presentation: a fleet feeding one learner.

    Robot ``r`` (0-based) starts from seed ``seed * 100 + r``; in each round every robot
    drives one presentation, with what the shared :class:`Discovery` chooses for it
    (its own trial or the incumbent), and every robot's steps feed it.
    """
    robots = FLEET if robots is None else robots
    rng = np.random.default_rng(seed + 2000)
    states = ContextStates.of(BUMPERS, context or DEFAULT_CONTEXT)
    d = Discovery.over(states.names, space, share)
    drives = [Drive(room, seed * 100 + r) for r in range(robots)]
    for drive in drives:
        drive.first_bump()
    out = np.zeros((robots, presentations))
    for q in range(presentations):
        for r, drive in enumerate(drives):
            f, trial = (None, None) if q < teach else d.choose(rng, bumps)
            angles = d.angles(f) if f is not None else \
                states.spread(SHOWN[rng.integers(len(SHOWN))])
            seen, turns, steps = present(drive, angles, bumps, states)
            d.learn(seen, turns, steps, trial, strategy=[space.nearest(a) for a in angles])
            out[r, q] = sum(steps) / len(steps)
    return out


def fleet_runs(job):
    """:func:`fleet_run` of ``job`` = (room file, space, share, seed, context)."""
    path, space, share, seed, context = job
    return fleet_run(load_room(path), seed, space, share, context=context)


def fixed_runs(job):
    """
    Per-presentation path per bump of a fixed strategy.

    ``job`` = (room file, angles, seed[, context]): a turn per zone, or per state of
    the context.
    """
    path, angles, seed, *context = job
    return run(load_room(path), seed, None, 0.0, fixed=angles,
               context=context[0] if context else None)[0]


def switched_runs(job):
    """Per-presentation path per bump of a strategy run once the operator has taught."""
    path, angles, seed = job
    return run(load_room(path), seed, None, 0.0, switch=angles)[0]


def discovery_runs(job):
    """
    Return the learner's path per bump in each presentation, its choice and the oracle's.

    ``job`` = (room file, space, share, seed, oracle[, context[, records]]): the
    oracle's strategy is driven from where the learner is after presentation 30
    (:func:`run`'s ``then``).
    """
    path, space, share, seed, oracle, *more = job
    context = more[0] if more else None
    records = more[1] if len(more) > 1 else True
    return run(load_room(path), seed, space, share, then=oracle, context=context,
               records=records)


def random_presentations(job):
    """
    Presentations under random strategies: ``job`` = (room file, space, seed, count).

    Each presentation turns by a random member of the space per state; returns
    ``(states, turns, step paths)`` of each, as :func:`present` does.
    ``job`` may end with a context kind's name: a random turn per state of it then.
    """
    path, space, seed, count, *context = job
    states = ContextStates.of(BUMPERS, context[0] if context else DEFAULT_CONTEXT)
    rng = np.random.default_rng(seed + 5000)
    drive = Drive(load_room(path), seed)
    drive.first_bump()
    return [present(drive, [space.angles[rng.integers(len(space))] for _ in range(states.m)],
                    BUMPS, states) for _ in range(count)]


def observed_presentations(job):
    """
    Presentations under random strategies over the finest context, as observed.

    ``job`` = (room file, space, seed, count): each presentation turns by a random
    member of the space per state of :data:`FINEST`; returns what was observed at
    each bump, the turns and the step paths of each (for :func:`score_contexts`).
    """
    path, space, seed, count = job
    states = ContextStates.of(BUMPERS, FINEST)
    rng = np.random.default_rng(seed + 7000)
    drive = Drive(load_room(path), seed)
    drive.first_bump()
    out = []
    for _ in range(count):
        observed = []
        _, turns, steps = present(drive, [space.angles[rng.integers(len(space))]
                                          for _ in range(states.m)], BUMPS, states, observed)
        out.append((observed[:len(turns) + 1], turns, steps))
    return out


def choose_context(pool, path, space, data_seeds=range(1, 11),
                   data_presentations=PRESENTATIONS):
    """Score every context on random presentations (:func:`score_contexts`); best first."""
    runs = [r for part in pool.map(observed_presentations,
                                   [(path, space, s, data_presentations) for s in data_seeds])
            for r in part]
    return score_contexts(runs, BUMPERS, space, list(CONTEXT_KINDS))


@dataclass
class ChainCheck:
    """What :func:`chain_check` found: the model's optimum, and the oracle in the model."""

    chosen: tuple        # the model's optimum, a turn per state (rad)
    real: float          # its path per bump when driven (31-40, median of the seeds)
    model: float         # what the model says it makes per step
    oracle_model: float  # what the model says the oracle makes per step
    rank: int            # the oracle's rank (1-based) among the space's strategies in it
    strategies: int      # how many strategies the space has
    steps: int           # steps the model learned


def chain_check(pool, path, space, oracle, seeds, data_seeds=range(1, 11),
                data_presentations=PRESENTATIONS, drive=fixed_runs):
    """
    Find what the robot's own model concludes from plenty of steps, and its worth.

    The robot's model is a chain over the bumper states: each reaction's mean step
    path and next bump, per state. Fed every step of ``len(data_seeds)`` x
    ``data_presentations`` presentations under random strategies, its optimum is driven for
    real on ``seeds`` (``drive``: :func:`fixed_runs`). Returns a :class:`ChainCheck`.
    """
    d = Discovery(len(BUMPERS), space, 0.0)
    for part in pool.map(random_presentations,
                         [(path, space, s, data_presentations) for s in data_seeds]):
        for states, turns, steps in part:
            d.learn(states, turns, steps)
    inc = d.incumbent()
    chosen = d.angles(inc)
    real = float(np.median([late(p) for p in pool.map(
        drive, [(path, chosen, s) for s in seeds])]))
    C = len(space)
    values = [d.value((a, b)) for a in range(C) for b in range(C)]
    own = d.value(tuple(space.nearest(a) for a in oracle))
    rank = 1 + sum(v > own + 1e-12 for v in values)
    return ChainCheck(chosen, real, d.value(inc), own, rank, len(values), d.bumps)


#: The robots of ``bench discovery``'s fleet.
FLEET = 3
#: The contexts ``bench discovery`` compares with the bumper zones alone.
CONTEXTS = ('short_leg', 'previous_zone_short_leg')
#: The context the others are coarser than: random data over it serves them all.
FINEST = 'previous_zone_short_leg'


@dataclass
class ContextRow:
    """What discovery over a context makes, and what its chain concludes from random steps."""

    robot: float          # presentations 31-40 of discovery over it (median of the seeds)
    per_seed: list        # the same, per seed
    pick: str             # its model's optimum from random steps, for people
    real: float           # that optimum driven (31-40, median of the seeds)
    model: float          # what the model says it makes per step
    oracle_model: float   # what the model says the oracle pair makes
    steps: int            # the random steps it learned


def context_row(pool, path, space, held_out, seeds, context, oracle, data_seeds=range(1, 11),
                data_presentations=PRESENTATIONS, drive=fixed_runs, learn=discovery_runs):
    """
    Drive discovery over ``context`` on ``held_out`` seeds; check its chain on ``seeds``.

    The chain is fed ``data_presentations`` presentations under random strategies from
    each of ``data_seeds``, as :func:`chain_check` does; its optimum is driven with
    ``drive``.
    """
    runs = pool.map(learn, [(path, space, 0.2, s, None, context) for s in held_out])
    per_seed = [late(p) for p, _, _ in runs]
    states = ContextStates.of(BUMPERS, context)
    d = Discovery.over(states.names, space, 0.0)
    for part in pool.map(random_presentations,
                         [(path, space, s, data_presentations, context) for s in data_seeds]):
        for seen, turns, steps in part:
            d.learn(seen, turns, steps)
    inc = d.incumbent()
    chosen = d.angles(inc)
    real = float(np.median([late(p) for p in pool.map(
        drive, [(path, chosen, s, context) for s in seeds])]))
    pick = ', '.join(f'{n} {reaction_name(a)}' for n, a in zip(states.names, chosen))
    own = d.value(tuple(space.nearest(a) for a in states.spread(oracle)))
    return ContextRow(float(np.median(per_seed)), per_seed, pick, real, d.value(inc), own,
                      d.bumps)


def mirror_symmetric(space):
    """
    Return the strategies "left bumper turns a, right bumper -a" of the space's members.

    The right bumper's turn is the space's own member nearest -a: turning around is
    one reaction, +180 degrees, as the robot runs it (a strategy with -180 would be
    one the robot could never be told to run).
    """
    return list(dict.fromkeys((a, space.angles[space.nearest(-a)]) for a in space.angles))


def late(per):
    """Return the mean path per bump of presentations 31-40."""
    return float(np.mean(per[LATE:LATE + 10]))


def main(quick=False, workers=2):
    """Print the discovery benchmark (module docstring)."""
    from multiprocessing import Pool
    step = math.radians(45 if quick else 15)
    space = ReactionSpace.from_range(math.radians(45), math.pi, step)
    seeds = list(range(1, 3 if quick else 6))
    held_out = [s + len(seeds) for s in seeds]  # for the strategies chosen on ``seeds``
    rooms = sorted((config_dir() / 'rooms').glob('*.yaml'))
    mirrored = mirror_symmetric(space)
    around = (math.pi, math.pi)
    print(f'== reaction discovery: {PRESENTATIONS} presentations of {BUMPS} bumps, the '
          f'first {TEACH} shown by an operator (a random +-90 degree strategy each); '
          f'reaction space: turns of 45-180 degrees either way every '
          f'{math.degrees(step):.0f} ({len(space)} candidates); trials <= 20% of bumps; '
          f'seeds {seeds[0]}-{seeds[-1]}, medians over them')
    print('  path per bump (m) of presentations 31-40. oracle: the best of the '
          f'{len(mirrored)} mirror-symmetric strategies (left bumper a, right -a) and the '
          'four +-90, then each bumper\'s turn over the grid with the other one\'s kept; '
          'worst 10: the lowest mean of 10 consecutive presentations once the '
          'learner drives, over the best +-90\'s mean of all 40')
    with Pool(workers) as pool:
        def drive_all(strategies, by):
            new = [f for f in dict.fromkeys(strategies) if f not in by]
            runs = pool.map(fixed_runs, [(path, f, s) for f in new for s in seeds])
            for n, f in enumerate(new):
                by[f] = runs[n * len(seeds):(n + 1) * len(seeds)]
        for path in rooms:
            by = {}
            drive_all(SHOWN + mirrored + [around], by)
            fixed = list(by)
            value = {f: float(np.median([late(p) for p in by[f]])) for f in fixed}
            best = max(fixed, key=lambda f: value[f])
            for i in range(2):  # each bumper's turn over the grid, the other one's kept
                sweep = [tuple(a if j == i else best[j] for j in range(2))
                         for a in space.angles]
                drive_all(sweep, by)
                value.update({f: float(np.median([late(p) for p in by[f]])) for f in sweep})
                best = max(sweep, key=lambda f: value[f])
            fixed = list(by)
            early = {f: float(np.median([p[:10].mean() for p in by[f]])) for f in fixed}
            best90 = max(SHOWN, key=lambda f: value[f])
            whole90 = float(np.median([p.mean() for p in by[best90]]))
            oracle_f = max(fixed, key=lambda f: value[f])
            learned = pool.map(discovery_runs, [(path, space, 0.2, s, oracle_f)
                                                for s in seeds])
            # the oracle's strategy once the operator has taught (what a robot that
            # switched to it at once would make), and everything on the held-out seeds
            switched = pool.map(switched_runs, [(path, oracle_f, s) for s in seeds])
            fresh = pool.map(fixed_runs, [(path, f, s) for f in (oracle_f, best90)
                                          for s in held_out])
            fresh_robot = pool.map(discovery_runs, [(path, space, 0.2, s, None)
                                                    for s in held_out])
            k = len(held_out)
            fresh_oracle = float(np.median([late(p) for p in fresh[:k]]))
            fresh90 = float(np.median([late(p) for p in fresh[k:]]))
            fresh_rob = float(np.median([late(p) for p, _, _ in fresh_robot]))
            spread = ' '.join(f'{late(p):.2f}' for p in by[oracle_f])
            robot = float(np.median([late(p) for p, _, _ in learned]))
            worst = float(np.median([min(p[q:q + 10].mean()
                                         for q in range(TEACH, len(p) - 9))
                                     for p, _, _ in learned]))
            there = float(np.median([np.mean(o) for _, _, o in learned]))
            after = float(np.median([late(p) for p in switched]))
            print(f'  {load_room(path).name:<10} oracle {value[oracle_f]:5.2f} '
                  f'{shown(oracle_f)}, best +-90 {value[best90]:5.2f} {shown(best90)} '
                  f'(all 40: {whole90:4.2f}); robot {robot:5.2f} = '
                  f'{robot / value[oracle_f]:4.2f} x oracle, '
                  f'{robot / value[best90]:5.2f} x +-90; worst 10 {worst / whole90:4.2f} x '
                  f'+-90; settled on ' + ', '.join(shown(inc) for _, inc, _ in learned),
                  flush=True)
            print(f'  {"":<10} the oracle\'s strategy driven from where the robot is after '
                  f'presentation 30: {there:5.2f} in 31-40; robot / that '
                  f'{robot / there:4.2f}', flush=True)
            print(f'  {"":<10} the oracle per seed {spread}; its strategy run once the '
                  f'operator has taught: {after:5.2f} (robot / that {robot / after:4.2f})',
                  flush=True)
            print(f'  {"":<10} held-out seeds {held_out[0]}-{held_out[-1]}: oracle\'s '
                  f'strategy {fresh_oracle:5.2f} (per seed '
                  f'{" ".join(f"{late(p):.2f}" for p in fresh[:k])}), best +-90\'s '
                  f'{fresh90:5.2f}, robot {fresh_rob:5.2f} = {fresh_rob / fresh_oracle:4.2f} x '
                  f'oracle, {fresh_rob / fresh90:4.2f} x +-90', flush=True)
            c = chain_check(pool, path, space, oracle_f, seeds)
            print(f'  {"":<10} the robot\'s model fed {c.steps} steps under random '
                  f'strategies picks {shown(c.chosen)} ({c.model:4.2f} in the model): '
                  f'{c.real:5.2f} when driven = {c.real / value[oracle_f]:4.2f} x oracle; '
                  f'the oracle is {c.oracle_model:4.2f} in it, rank {c.rank} of '
                  f'{c.strategies}', flush=True)
            print(f'  {"":<10} presentations 1-10: oracle\'s {early[oracle_f]:5.2f}, best '
                  f'+-90\'s {early[best90]:5.2f}; turning around {early[around]:5.2f} in '
                  f'1-10, {value[around]:5.2f} in 31-40', flush=True)
            chain_only = float(np.median([late(p) for p, _, _ in pool.map(
                discovery_runs, [(path, space, 0.2, s, None, None, False) for s in held_out])]))
            print(f'  {"":<10} held-out, the bumper zones alone: with records (above) '
                  f'{fresh_rob:5.2f}, the chain alone {chain_only:5.2f} (records / chain '
                  f'{fresh_rob / chain_only:4.2f})', flush=True)
            fleets = {c: float(np.median([np.mean(f[:, LATE:LATE + 10]) for f in pool.map(
                fleet_runs, [(path, space, 0.2, s, c) for s in held_out])]))
                for c in (None,) + CONTEXTS[:1]}
            print(f'  {"":<10} a fleet of {FLEET} feeding one learner, held-out, presentations '
                  f'31-40 of every robot: ' + ', '.join(
                      f'{c or "zones alone"} {v:5.2f} = {v / fresh_oracle:4.2f} x oracle pair'
                      for c, v in fleets.items()), flush=True)
            print(f'  {"":<10} choosing the context on 3,200 random steps, by the held-out '
                  f'likelihood of the next zone and the payoff: '
                  f'{chosen(choose_context(pool, path, space))}', flush=True)
            for context in CONTEXTS:
                r = context_row(pool, path, space, held_out, seeds, context, oracle_f)
                print(f'  {"":<10} context {context}, held-out: robot {r.robot:5.2f} = '
                      f'{r.robot / fresh_oracle:4.2f} x oracle pair, '
                      f'{r.robot / fresh90:4.2f} x +-90, {r.robot / fresh_rob:4.2f} x '
                      f'zones with records, {r.robot / chain_only:4.2f} x zones by the chain '
                      f'alone (per seed {" ".join(f"{v:.2f}" for v in r.per_seed)})',
                      flush=True)
                print(f'  {"":<10}   its chain fed {r.steps} random steps picks {r.pick}: '
                      f'{r.real:5.2f} driven, {r.model:4.2f} in the chain '
                      f'({r.model / r.real:4.2f} x driven); the oracle pair {r.oracle_model:4.2f} '
                      f'in it', flush=True)


def shown(angles):
    """(left, right) reactions for people."""
    return '(' + ', '.join(reaction_name(a) for a in angles) + ')' if angles else '-'
