"""
Near-ties in the rooms: is "within 5% of the best, 95% sure" right, and how soon.

A person teaches in a kinematic room by following the learner's hint (``teach
next``), presentation after presentation of ``BUMPS`` bumps, from (1,1) first; the
learner is the simulated one (:class:`bumper_mdp.mdp.teaching.SimulatedLearner`), fed
each presentation's bumps, decisions and useful path per step, as the recorder gives
them. The truth is ``bench rooms``' value of each pure strategy (useful path per bump,
driven from ``TRUTH_STARTS`` starts of ``TRUTH_SECONDS`` s).

- Calibration: of every claim ``near_confidence >= 0.95``, the share whose strategy is
  truly within ``TOLERANCE`` of the best.
- Effort, against the confidence of being *the* optimum with the plain hint, on the
  same seeds: presentations until the screen says ``enough taught`` and goes on
  saying it of the same strategy, with the within-tolerance confidence and the hint
  that never asks again for a strategy ruled out; and which strategy it names then.
"""

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from bumper_mdp.app.teach import FIRST_SESSION_BUMPS
from bumper_mdp.bench.discovery import present
from bumper_mdp.bench.rooms import Drive, table
from bumper_mdp.bench.teaching import bootstrap_ratio, summary
from bumper_mdp.io.presentations import Presentation
from bumper_mdp.io.resources import config_dir
from bumper_mdp.mdp.direct import all_strategies
from bumper_mdp.mdp.model import format_strategy
from bumper_mdp.mdp.posterior import TOLERANCE
from bumper_mdp.mdp.teaching import SimulatedLearner
from bumper_mdp.robot.reactions import DEFAULT_MANOEUVRE
from bumper_mdp.robot.teleop_screen import CONFIDENT
from bumper_mdp.sim.room import BUMPERS, load_room

#: Bumps per presentation, as a person teaches (teach's default).
BUMPS = FIRST_SESSION_BUMPS
#: How the truth is measured: ``bench rooms``' starts and simulated seconds.
TRUTH_STARTS = 8
TRUTH_SECONDS = 600.0
#: The first strategy a person shows, before the learner has a hint.
FIRST = (0, 0)


@dataclass(frozen=True)
class Step:
    """The learner's belief after one presentation (0-based strategies)."""

    strategy: Tuple[int, ...]
    confidence: float        # that it is the optimum
    near_confidence: float   # that it is within the tolerance of the optimum
    ties: Tuple[Tuple[int, ...], ...]


def taught(job) -> List[Step]:
    """
    Teach one seeded session by the hints; ``job`` = (room file, seed, count, rule_out).

    ``rule_out``: the hint rules out strategies shown and far worse (False: the plain
    leader-or-challenger hint).
    """
    path, seed, count, rule_out = job
    drive = Drive(load_room(path), seed)
    drive.first_bump()
    learner = SimulatedLearner(len(BUMPERS), 2, seed, rule_out=rule_out)
    done: List[Presentation] = []
    out: List[Step] = []
    strategy: Tuple[int, ...] = FIRST
    for _ in range(count):
        angles = [DEFAULT_MANOEUVRE.turn_angles[k] for k in strategy]
        states, _, steps = present(drive, angles, BUMPS)
        if states[-1] is None:
            break  # the robot stopped bumping: nothing more to show
        done.append(Presentation(tuple(states), tuple(strategy[i] for i in states[:-1]),
                                 float(sum(steps)), True, 'useful_path',
                                 step_payoffs=tuple(steps)))
        b = learner.take(done)
        assert b is not None
        out.append(Step(b.strategy, b.confidence, b.near_confidence, b.ties))
        strategy = b.next_demonstration
    return out


def enough(steps: List[Step], near: bool) -> Optional[int]:
    """
    Return the presentation (1-based) from which the screen says ``enough taught``.

    Of the same strategy, and it goes on saying so to the end; None if it never does.
    ``near``: said of the within-tolerance confidence (else of being the optimum).
    """
    ok = [(s.near_confidence if near else s.confidence) >= CONFIDENT for s in steps]
    q = len(ok)
    while q > 0 and ok[q - 1] and steps[q - 1].strategy == steps[-1].strategy:
        q -= 1
    return q + 1 if q < len(ok) else None


def main(quick: bool = False) -> None:
    """Print the calibration of the within-tolerance confidence and the teaching effort."""
    import multiprocessing
    seeds = range(6 if quick else 30)
    count = 20 if quick else 40
    strategies = list(all_strategies(2, 2))
    rooms = [config_dir() / 'rooms' / f'{name}.yaml' for name in ('square', 'l_shaped')]
    with multiprocessing.get_context('spawn').Pool(2) as pool:
        truth = table(rooms, strategies, range(TRUTH_STARTS), TRUTH_SECONDS, 'room', pool)
        runs = {(p, rule): pool.map(taught, [(str(p), s, count, rule) for s in seeds])
                for p in rooms for rule in (True, False)}
    print(f'== near-ties: teaching by the hints in the rooms, {len(seeds)} seeds, up to '
          f'{count} presentations of {BUMPS} bumps; tolerance {TOLERANCE:.0%} of the best')
    for p in rooms:
        values = {f: c.mean for f, c in zip(strategies, truth[p])}
        top = max(values.values())
        best = max(values, key=lambda f: values[f])
        good = {f for f, v in values.items() if v >= top - TOLERANCE * abs(top)}
        print(f'  {p.stem}: ' + ', '.join(f'{format_strategy(f)} {values[f]:.2f}'
                                          for f in strategies)
              + f' m per bump; within {TOLERANCE:.0%} of the best: '
              + ', '.join(format_strategy(f) for f in strategies if f in good))
        claims = [s.strategy in good for run in runs[p, True] for s in run
                  if s.near_confidence >= CONFIDENT]
        exact = [s.strategy == best for run in runs[p, False] for s in run
                 if s.confidence >= CONFIDENT]
        print(f'    claims "95% sure within {TOLERANCE:.0%}": {len(claims)}, right '
              f'{np.mean(claims) if claims else float("nan"):.1%} (target >= 95%); claims '
              f'"95% sure it is the optimum" (today): {len(exact)}, right '
              f'{np.mean(exact) if exact else float("nan"):.1%}')
        print('    enough taught (95% sure, said to the end): presentation, median, '
              'p90, never; the strategy it names then')
        said = {}
        for rule, near, name in ((False, False, 'of the optimum, plain hint (today)'),
                                 (True, True, f'within {TOLERANCE:.0%}, ruling out')):
            said[rule] = [enough(r, near) for r in runs[p, rule]]
            named = [r[q - 1].strategy for r, q in zip(runs[p, rule], said[rule]) if q]
            med, p90, never = summary(said[rule], count)
            print(f'      {name:<34}: {med:5.1f}, {p90:5.1f}, {never:2d}; the best '
                  f'{sum(f == best for f in named)} of {len(named)}, within '
                  f'{TOLERANCE:.0%} {sum(f in good for f in named)} of {len(named)}')
        ratio, lo, hi = bootstrap_ratio(said[True], said[False], count)
        print(f'      ratio of medians: {ratio:.2f} ({lo:.2f}-{hi:.2f} over the seeds)')
        ties = sum(bool(s.ties) for run in runs[p, True] for s in run)
        shown = sum(len(run) for run in runs[p, True])
        print(f'    a tie named in {ties} of {shown} beliefs')
