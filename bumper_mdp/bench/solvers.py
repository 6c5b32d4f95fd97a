"""
Direct solvers: brute force vs Howard's policy iteration vs a peer's solver.

The peer is pymdptoolbox's ``RelativeValueIteration`` (average reward), the solver a
user would reach for on PyPI. Random MDPs up to m=1000, K=10, dense fast-mixing
ones and slowly mixing ones (self-transition probability 0.99, a robot that mostly
stays in one sensor state). Agreement is checked by evaluating each returned
strategy exactly with our stationary-law evaluation.

Tests: test_bench.py.
"""

import time

import numpy as np

from bumper_mdp.mdp.direct import brute_force, mean_payoff, policy_iteration
from bumper_mdp.mdp.model import random_model


def peer_rvi(model, max_iter):
    """Run pymdptoolbox's relative value iteration; returns (strategy, gain, iters, s)."""
    import warnings
    with warnings.catch_warnings():  # the peer's own deprecation noise, for this call only
        warnings.simplefilter('ignore')
        import mdptoolbox.mdp
        t = time.perf_counter()
        rvi = mdptoolbox.mdp.RelativeValueIteration(np.asarray(model.P), model.r.T.copy(),
                                                    epsilon=1e-4, max_iter=max_iter)
        rvi.setSilent()
        rvi.run()
    return np.array(rvi.policy), float(rvi.average_reward), int(rvi.iter), \
        time.perf_counter() - t


def timed(fn, *args, repeat=3):
    """Best-of-``repeat`` wall time and the last result."""
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t)
    return best, out


def main(quick=False):
    """Print the solver figures."""
    rng = np.random.default_rng(0)
    print('== brute force vs policy iteration (exhaustive agreement)')
    agree, n = 0, 0
    for m, K in [(2, 2), (4, 3), (6, 3), (8, 3)]:
        for _ in range(5):
            model = random_model(m, K, rng)
            tb, b = timed(brute_force, model.P, model.r, repeat=1)
            tp, p = timed(policy_iteration, model.P, model.r)
            n += 1
            agree += abs(b.mean_payoff - p.mean_payoff) < 1e-9 * max(1, abs(b.mean_payoff))
        print(f'  m={m} K={K} ({K ** m:5d} strategies): brute {tb * 1e3:8.2f} ms, '
              f'policy iteration {tp * 1e3:6.2f} ms, ratio {tb / tp:8.1f}x')
    print(f'  same optimal V in {agree}/{n} models')

    print('== policy iteration vs pymdptoolbox RelativeValueIteration (peer)')
    sizes = [(10, 10), (100, 10)] + ([] if quick else [(1000, 10)])
    for kind, self_loop in (('fast-mixing dense', None), ('slowly mixing (0.99)', 0.99)):
        for m, K in sizes:
            model = random_model(m, K, rng, self_loop=self_loop)
            tp, p = timed(policy_iteration, model.P, model.r, repeat=5)
            repeat = 1 if self_loop and m >= 1000 else 3  # the slow case takes seconds
            runs = [peer_rvi(model, 200_000) for _ in range(repeat)]
            f, gain, iters, _ = runs[-1]
            tr = min(r[3] for r in runs)  # best of, as for policy iteration
            v_peer = mean_payoff(model, f)
            same = np.array_equal(f, p.strategy)
            print(f'  {kind:<21} m={m:4d} K={K}: PI {tp * 1e3:8.1f} ms ({p.iterations} '
                  f'iterations), peer {tr * 1e3:9.1f} ms ({iters} sweeps): peer/PI '
                  f'{tr / tp:6.1f}x; same strategy: {same}; V: PI {p.mean_payoff:.4f}, '
                  f'peer policy {v_peer:.4f}, peer reported gain {gain:.4f}')

    print('== periodic 2-cycle (states swap every step; state 1 pays 1, state 2 pays 0)')
    from bumper_mdp.mdp.model import ControlledMarkovChain
    cyc = ControlledMarkovChain(['a', 'b'], ['x'], [[[0, 1], [1, 0]]],
                                [[[0, 1], [0, 0]]])
    p = policy_iteration(cyc.P, cyc.r)
    _, gain, _, _ = peer_rvi(cyc, 1000)
    print(f'  true gain 0.5; policy iteration {p.mean_payoff:.4f}; peer RVI {gain:.4f}')
