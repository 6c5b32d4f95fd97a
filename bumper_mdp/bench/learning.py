"""
Learning quality on Table 1: both regressors against the naive baseline.

100 seeds of 100 presentations x 30 steps, a random pure strategy per presentation
(the paper's model example). Reported: median worst ``|r_hat - r|``; presentations
until the chosen strategy is the optimum and stays so; the same for the naive
baseline (rank the demonstrated strategies by mean payoff per step); and, for an
operator who only demonstrates (1,1) and (2,2), how often the optimum is found.
"""

import numpy as np

from bumper_mdp.app.progress import Progress
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.inverse import OnlineEstimator
from bumper_mdp.mdp.model import format_strategy, load_model
from bumper_mdp.mdp.operator import simulate

COMPARED_REGRESSORS = ('transitions', 'paper')


def stable_from(chosen, best):
    """1-based presentation from which ``chosen`` equals ``best`` to the end (or None)."""
    bad = [q for q, f in enumerate(chosen) if f != best]
    if not bad:
        return 1
    return None if bad[-1] == len(chosen) - 1 else bad[-1] + 2


def one_run(model, seed, regressor, presentations, steps, strategies=None):
    """Learn after every presentation of one seeded session."""
    rng = np.random.default_rng(seed)
    ps = simulate(model, presentations, steps, rng, strategies)
    est = OnlineEstimator(model.m, model.K, regressor)
    chosen, naive, covered = [], [], None
    for q, p in enumerate(ps):
        est.update(p)
        chosen.append(tuple(est.solve('brute').strategy.tolist()))
        naive.append(est.best_demonstrated())
        if covered is None and est.visited.all():
            covered = q + 1
    return {'err': float(np.abs(est.r_hat - model.r).max()), 'chosen': chosen,
            'naive': naive, 'covered': covered}


def summarise(label, values, best):
    """Print the stable-from statistics of a list of per-seed histories."""
    stable = [stable_from(c, best) for c in values]
    ok = np.array([s is not None for s in stable])
    within5 = np.mean([s is not None and s <= 5 for s in stable])
    med = np.median([s for s in stable if s is not None]) if ok.any() else float('nan')
    print(f'  {label:<28} optimum stable within 5: {within5:6.1%}   median from '
          f'presentation {med:4.1f}   never stable: {np.sum(~ok)}')
    return within5


def main(quick=False):
    """Print the learning-quality figures."""
    model = load_model(config_path('paper_table1.yaml'))
    best = tuple(brute_force(model.P, model.r).strategy.tolist())
    seeds = range(20 if quick else 100)
    presentations, steps = 100, 30
    print(f'== learning on Table 1: {len(seeds)} seeds x {presentations} presentations x '
          f'{steps} steps, optimum {format_strategy(best)}')
    runs = {}
    with Progress(len(seeds) * len(COMPARED_REGRESSORS), 'learning bench') as bar:
        for reg in COMPARED_REGRESSORS:
            runs[reg] = []
            for s in seeds:
                runs[reg].append(one_run(model, s, reg, presentations, steps))
                bar.step()
    for reg in COMPARED_REGRESSORS:
        errs = [r['err'] for r in runs[reg]]
        print(f'  regressor {reg:<12} median worst |r_hat - r| = {np.median(errs):7.3f}  '
              f'(90th percentile {np.percentile(errs, 90):.3f})')
    for reg in COMPARED_REGRESSORS:
        summarise(f'learner, {reg}', [r['chosen'] for r in runs[reg]], best)
    summarise('naive baseline', [r['naive'] for r in runs[COMPARED_REGRESSORS[0]]], best)
    cov = [r['covered'] for r in runs[COMPARED_REGRESSORS[0]]]
    print(f'  (every (state, decision) pair demonstrated within 5 presentations in '
          f'{np.mean([c is not None and c <= 5 for c in cov]):.0%} of seeds)')

    print('== operator demonstrating only (1,1) and (2,2)')
    for reg in COMPARED_REGRESSORS:
        found, naive_found = 0, 0
        for s in seeds:
            r = one_run(model, 1000 + s, reg, presentations, steps,
                        strategies=[(0, 0), (1, 1)])
            found += r['chosen'][-1] == best
            naive_found += r['naive'][-1] == best
        print(f'  learner, {reg:<12} picks {format_strategy(best)} in '
              f'{found / len(seeds):6.1%} of seeds; naive baseline in '
              f'{naive_found / len(seeds):.1%}')
