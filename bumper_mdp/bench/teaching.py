"""
What the learner knows, measured.

Calibration of its confidence, teaching effort with its hints against random
teaching, and the cost of the posterior.

Models: the paper's Table 1, and random models (m=4, K=3 and m=5, K=4) whose optimum
beats the runner-up by at least 1% of its V (random dense chains mostly have near-ties
of 0.1-0.4%, which no amount of teaching resolves to a confidence of 0.95 within a few
hundred presentations; the share of draws kept is printed). Presentations of 30 steps.
"""

import time

import numpy as np

from bumper_mdp.app.progress import Progress
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.model import load_model, random_model
from bumper_mdp.mdp.teaching import teach

THRESHOLD = 0.95
BINS = (0.0, 0.5, 0.8, 0.9, 0.95, 0.99, 1.0001)


def clear_optimum(model, min_gap=0.01):
    """Whether the optimum beats the runner-up by at least ``min_gap`` of its ``V``."""
    values = sorted((v for _, v in brute_force(model.P, model.r).table if v is not None),
                    reverse=True)
    return values[0] - values[1] >= min_gap * abs(values[0])


def models(m, K, n, min_gap=0.01):
    """``n`` random models with a distinguishable optimum; returns (models, draws)."""
    out, draws = [], 0
    while len(out) < n:
        model = random_model(m, K, np.random.default_rng(10_000 + draws))
        draws += 1
        if clear_optimum(model, min_gap):
            out.append(model)
    return out, draws


def effort(beliefs, true):
    """First presentation (1-based) from which it is right and confident, and stays."""
    ok = [b.strategy == true and b.confidence >= THRESHOLD for b in beliefs]
    for q in range(len(ok) - 1, -1, -1):
        if not ok[q]:
            return q + 2 if q + 1 < len(ok) else None
    return 1


def summary(values, horizon):
    """Median and 90th percentile, a run that never got there counted as horizon + 1."""
    v = np.array([horizon + 1 if e is None else e for e in values], float)
    return np.median(v), np.percentile(v, 90), sum(e is None for e in values)


def bootstrap_ratio(num, den, horizon, draws=2000, level=0.90, seed=0):
    """
    Return the ratio of the medians of paired efforts, and its bootstrap interval.

    ``num[s]`` and ``den[s]`` are two learners' efforts on the same session ``s``
    (None: never, counted as ``horizon + 1``); the seeds are resampled together, so
    the interval holds the spread over sessions, not a second draw of them.
    """
    a = np.array([horizon + 1 if e is None else e for e in num], float)
    b = np.array([horizon + 1 if e is None else e for e in den], float)
    rng = np.random.default_rng(seed)
    idx = rng.integers(len(a), size=(draws, len(a)))
    ratios = np.median(a[idx], axis=1) / np.median(b[idx], axis=1)
    lo, hi = np.quantile(ratios, [(1 - level) / 2, (1 + level) / 2])
    return float(np.median(a) / np.median(b)), float(lo), float(hi)


def main(quick=False):
    """Print calibration, teaching effort and cost."""
    seeds = 10 if quick else 50
    cases = [('Table 1', [load_model(config_path('paper_table1.yaml'))] * seeds, seeds, 40)]
    for m, K in ((4, 3), (5, 4)):
        ms, draws = models(m, K, seeds)
        cases.append((f'random m={m} K={K}', ms, draws, 60 if quick else 200))
    claims = {rule: [] for rule in ('random', 'hints')}
    print(f'== teaching: {seeds} seeds per model, presentations of 30 steps; effort = '
          f'presentations until the strategy is the optimum with confidence >= '
          f'{THRESHOLD} and stays so')
    for name, ms, draws, horizon in cases:
        row = {}
        with Progress(2 * len(ms), f'teaching {name}') as bar:
            for rule in ('random', 'hints'):
                efforts, cost = [], []
                for seed, model in enumerate(ms):
                    true = tuple(int(k) for k in brute_force(model.P, model.r).strategy)
                    t = time.perf_counter()
                    _, learner = teach(model, horizon, 30, np.random.default_rng(seed), rule,
                                       seed)
                    cost.append((time.perf_counter() - t) / horizon)
                    efforts.append(effort(learner.beliefs, true))
                    claims[rule] += [(b.confidence, b.strategy == true)
                                     for b in learner.beliefs]
                    bar.step()
                row[rule] = summary(efforts, horizon), float(np.median(cost))
        (rm, rp, rn), _ = row['random']
        (hm, hp, hn), cost = row['hints']
        kept = f' ({len(ms)} kept of {draws} drawn)' if draws != len(ms) else ''
        print(f'  {name}{kept}, horizon {horizon}:')
        print(f'    random teaching: median {rm:5.1f}, p90 {rp:5.1f}, never {rn}')
        print(f'    hints          : median {hm:5.1f}, p90 {hp:5.1f}, never {hn}; '
              f'hints / random: median {hm / rm:.2f}, p90 {hp / rp:.2f}')
        print(f'    cost per presentation (update + posterior + hint): {cost * 1e3:.1f} ms')
    print('== calibration: claimed confidence against how often the strategy was the '
          'optimum, over every presentation of every run above')
    both = claims['random'] + claims['hints']
    for lo, hi in zip(BINS, BINS[1:]):
        sel = [right for c, right in both if lo <= c < hi]
        if sel:
            print(f'  claimed {lo:.2f}-{min(hi, 1):.2f}: {len(sel):6d} times, right '
                  f'{np.mean(sel):6.1%}')
    sel = [right for c, right in both if c >= THRESHOLD]
    print(f'  claimed >= {THRESHOLD}: {len(sel)} times, right {np.mean(sel):.1%} '
          f'(target >= 95%)')
    cost_only()


def cost_only(repeats=50):
    """Time the posterior, confidence and hint beside the estimator's update."""
    from bumper_mdp.mdp.inverse import OnlineEstimator
    from bumper_mdp.mdp.operator import simulate
    from bumper_mdp.mdp.posterior import belief
    print('== cost per presentation, after 50 presentations (median)')
    for m, K in ((2, 2), (5, 4)):
        rng = np.random.default_rng(0)
        model = random_model(m, K, rng)
        ps = simulate(model, 50 + repeats, 30, rng)
        est = OnlineEstimator(m, K)
        for p in ps[:50]:
            est.update(p)
        upd, post = [], []
        for q, p in enumerate(ps[50:]):
            t = time.perf_counter()
            est.update(p)
            t1 = time.perf_counter()
            belief(est, np.random.default_rng(q))
            upd.append(t1 - t)
            post.append(time.perf_counter() - t1)
        print(f'  m={m} K={K}: update {np.median(upd) * 1e3:.2f} ms, posterior + confidence '
              f'+ hint {np.median(post) * 1e3:.2f} ms (target < {20 if m == 2 else 200} ms)')
