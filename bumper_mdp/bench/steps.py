"""
Learning from every step's payoff against learning from each presentation's total.

The same simulated sessions (random teaching, presentations of 30 steps, seeds
0..n-1 per model) are learned twice: from the totals only (``step_payoffs: ignore``,
the paper) and from the steps' payoffs (``use``). The noise is normal, on each
step's payoff, sd ``NOISE`` (20% of the random models' payoff scale, R ~ U(0, 100)),
or none. Reported, per model, side by side:

* presentations until the strategy is the optimum with confidence >= 0.95 and stays so
  (``bench teaching``'s effort), median and p90, a run that never got there counted
  as the horizon + 1; noise-free steps are what a learner that knew every payoff
  would need (only the transitions left to learn);
* calibration: of the claims >= 0.95 over every presentation of those runs, how many
  were right;
* hints against random teaching, with steps (on more seeds: ``hint_seeds``);
* the closed loop under drift (``bench adaptive``'s random m=4, K=3 pairs, drift at
  presentation 100 of 200, Thompson sampling, change detector on): the regret from the
  drift on, with steps, against totals only and against an oracle whose learner
  restarts at the exact presentation of the change;
* the room demo (the README's command, L room, seeds 1-6; ``--quick``: 1-3) with the
  learner's ``step_payoffs`` ``use`` and ``ignore``: presentations until phase 1 ended
  confident, whether the strategy was the room's best (by ``bench rooms``' driving,
  600 s x 4 starts per strategy), operator against policy; and each session re-learned
  offline both ways, its claims >= 0.95 counted right or wrong.
"""

from multiprocessing import Pool

import numpy as np

from bumper_mdp.bench.adaptive import DRIFT_AT, PRESENTATIONS, random_pairs, STEPS, TEACH
from bumper_mdp.bench.teaching import bootstrap_ratio, effort, models, summary, THRESHOLD
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.teaching import teach
from bumper_mdp.sim.closed_loop import closed_loop, score

#: sd of the noise on a step's payoff: 20% of the random models' payoff scale.
NOISE = 20.0


#: The noise's generator is ``default_rng([seed, NOISE_STREAM])``, apart from the
#: trajectory's ``default_rng(seed)``: totals, steps and the learner that knows every
#: payoff learn the same sessions, seed for seed.
NOISE_STREAM = 1


def _teach(job):
    """Effort and claims of one taught run: ``(effort, [(confidence, right)])``."""
    model, seed, horizon, noise, use, rule = job
    true = tuple(int(k) for k in brute_force(model.P, model.r).strategy)
    _, learner = teach(model, horizon, 30, np.random.default_rng(seed), rule, seed,
                       'use' if use else 'ignore', step_noise=noise,
                       with_step_payoffs=use,
                       noise_rng=np.random.default_rng([seed, NOISE_STREAM]))
    return effort(learner.beliefs, true), [(b.confidence, b.strategy == true)
                                           for b in learner.beliefs]


def gap_information_ratio(model, counts, sigma=NOISE):
    """
    Return how many times more presentations noisy step payoffs need to pin the optimum.

    The delta method on the gap ``G = V(best) - V(runner-up)`` of the true model,
    with the transitions estimated from ``counts`` (K, m, m) and each step's payoff
    ``R[k, i, j]`` known exactly or measured with noise sd ``sigma``:
    ``Var(G) = A + sigma**2 B``, where ``A`` comes from the transitions (their
    multinomial spread times ``dV/dP[k, i, j] = pi_i (R[k, i, j] + h_j)``, ``h`` the
    bias of the strategy's chain) and ``B = sum (pi_i)**2 / n[k, i]`` over the
    pairs the two strategies take. ``(A + sigma**2 B) / A`` is the ratio of the
    presentations the two learners need for the same confidence, whatever they do
    with what they see: the bound no learner of noisy steps can beat.
    """
    from bumper_mdp.mdp.direct import stationary_distribution
    rows = sorted(((v, f) for f, v in brute_force(model.P, model.r).table
                   if v is not None), reverse=True)
    m, K = model.m, model.K
    a, c = np.zeros((K, m, m)), np.zeros((K, m))
    for (_, f), sign in zip(rows[:2], (1.0, -1.0)):
        idx, f = np.arange(m), np.asarray(f)
        Pf, rf = model.P[f, idx, :], model.r[f, idx]
        pi = stationary_distribution(Pf)
        A = np.eye(m) - Pf
        A[:, 0] = 1.0  # h[0] = 0; that column carries the gain
        h = np.linalg.solve(A, rf)
        h[0] = 0.0
        for i in range(m):
            a[f[i], i] += sign * pi[i] * (model.R[f[i], i] + h)
            c[f[i], i] += sign * pi[i]
    n = np.maximum(counts.sum(axis=2), 1e-12)
    spread = np.einsum('kij,kil,kijl->ki', a, a, np.einsum(
        'kij,jl->kijl', model.P, np.eye(m)) - np.einsum('kij,kil->kijl', model.P, model.P))
    A, B = float(np.sum(spread / n)), float(np.sum(c ** 2 / n))
    return (A + sigma ** 2 * B) / A


def _bound(job):
    """Return the information ratio of one seed's model on its random-teaching sessions."""
    from bumper_mdp.mdp.inverse import transition_counts
    from bumper_mdp.mdp.operator import simulate
    model, seed, horizon = job
    ps = simulate(model, horizon, 30, np.random.default_rng(seed))
    return gap_information_ratio(model, sum(transition_counts(p, model.m, model.K)
                                            for p in ps))


def _drift(job):
    """Regret from the drift on of one closed-loop run."""
    (model, other), seed, use, oracle = job
    res = closed_loop(model, PRESENTATIONS, STEPS, TEACH, 'thompson',
                      np.random.default_rng(seed), drift_model=other, drift_at=DRIFT_AT,
                      step_noise=NOISE, step_payoffs='use' if use else 'ignore',
                      restart_at=DRIFT_AT if oracle else None)
    return score(other, res.strategies[DRIFT_AT:]).regret


def room_best(seconds=600.0, starts=4):
    """Return the L room's best pure strategy (0-based) by driving each, and the paths."""
    from bumper_mdp.bench.rooms import drive
    from bumper_mdp.io.resources import config_path
    from bumper_mdp.mdp.direct import all_strategies
    from bumper_mdp.sim.room import load_room
    room = load_room(config_path('rooms/l_shaped.yaml'))
    value = {tuple(f): np.mean([drive(room, f, s, seconds)[0] for s in range(starts)])
             for f in all_strategies(2, 2)}
    return max(value, key=value.get), value


def room(quick=False):
    """Print the room demo's figures with step payoffs used and ignored."""
    from bumper_mdp.bench.horizon import one_demo
    from bumper_mdp.io.presentations import parse_line
    from bumper_mdp.mdp.teaching import SimulatedLearner
    from bumper_mdp.robot.reactions import DEFAULT_DECISIONS, DEFAULT_STATES
    best, value = room_best()
    print(f'  room demo (L room; the best by driving: {tuple(k + 1 for k in best)}, '
          f'{value[best]:.2f} m per bump, the next {sorted(value.values())[-2]:.2f})')
    claims = {mode: [] for mode in ('use', 'ignore')}
    for mode in ('use', 'ignore'):
        for seed in range(1, 4 if quick else 7):
            s = one_demo('room', seed, {'step_payoffs': mode})
            right = tuple(k - 1 for k in s['strategy_index']) == best \
                if s['strategy_index'] else False
            print(f'    {mode:6s} seed {seed}: phase 1 {s["presentations"]:2d} presentations, '
                  f'ended {s["phase1_ended"]}, strategy {s["strategy_index"]} '
                  f'{"right" if right else "WRONG"}, operator {s["operator_mean_payoff"]:.2f}'
                  f' policy {s["policy_mean_payoff"]:.2f} m per bump', flush=True)
            ps = [parse_line(line, DEFAULT_STATES, DEFAULT_DECISIONS) for line in s['recorded']]
            for offline in ('use', 'ignore'):
                learner = SimulatedLearner(2, 2, 0, offline)
                learner.take(ps)
                claims[offline] += [b.strategy == best for b in learner.beliefs
                                    if b.confidence >= THRESHOLD]
    for mode, sel in claims.items():
        print(f'    the sessions re-learned offline, step_payoffs {mode}: claimed >= '
              f'{THRESHOLD} {len(sel)} times, right {np.mean(sel) if sel else float("nan"):.1%}')


def main(quick=False):
    """Print effort, calibration, hints and drift regret, steps against totals."""
    seeds = 6 if quick else 30
    #: Hints against random teaching take more seeds: a run that never gets there
    #: counts as the horizon, and 10 seeds' medians move by half with one such run.
    hint_seeds = 6 if quick else 20
    horizon = {(4, 3): 300 if quick else 600, (5, 4): 300 if quick else 600}
    claims = []
    print(f'== step payoffs: {seeds} seeds per model, random teaching, presentations of '
          f'30 steps; effort = presentations until the optimum with confidence >= '
          f'{THRESHOLD} and stays so; noise sd {NOISE:g} per step (20% of the payoff '
          'scale) or none; every learner of a seed learns the same sessions (the noise '
          'has a generator of its own); ratios of medians with 90% bootstrap intervals '
          'over the seeds')
    with Pool(2) as pool:
        for (m, K), H in horizon.items():
            ms, _ = models(m, K, max(seeds, hint_seeds))
            row, efforts = {}, {}
            for noise in (NOISE, 0.0):
                for use in (False, True):
                    out = pool.map(_teach, [(model, s, H, noise, use, 'random')
                                            for s, model in enumerate(ms[:seeds])])
                    efforts[noise, use] = [e for e, _ in out]
                    row[noise, use] = summary(efforts[noise, use], H)
                    if use and noise:
                        claims += [c for _, cs in out for c in cs]
            print(f'  random m={m} K={K}, horizon {H}:')
            for noise in (NOISE, 0.0):
                (tm, tp, tn), (sm, sp, sn) = row[noise, False], row[noise, True]
                print(f'    noise {noise:4g}: totals median {tm:5.1f} p90 {tp:5.1f} never '
                      f'{tn:2d} | steps median {sm:5.1f} p90 {sp:5.1f} never {sn:2d}')
            totals, steps, exact = (efforts[NOISE, False], efforts[NOISE, True],
                                    efforts[0.0, True])
            for label, num, den, target in (
                    ('steps / totals', steps, totals, '<= 0.4'),
                    ('knows every payoff / totals (the bound)', exact, totals, ''),
                    ('steps / knows every payoff', steps, exact, '<= 1.25')):
                r, lo, hi = bootstrap_ratio(num, den, H)
                print(f'    {label:40s} {r:5.2f} ({lo:.2f}-{hi:.2f})'
                      + (f'  target {target}' if target else ''))
            bound = pool.map(_bound, [(model, s, H) for s, model in enumerate(ms[:seeds])])
            print(f'    the information bound on these sessions (delta method on the gap '
                  f'between the best and the runner-up): noisy steps need '
                  f'{np.median(bound):.2f}x (quartiles {np.percentile(bound, 25):.2f}-'
                  f'{np.percentile(bound, 75):.2f}) the presentations of a learner that '
                  'knows every payoff, whatever the learner')
            later = [(s, e, n) for s, (e, n) in enumerate(zip(exact, steps))
                     if (e or H + 1) > 1.1 * (n or H + 1)]
            print(f'    knowing every payoff later than the noisy steps by more than 10%: '
                  f'{len(later)} of {seeds} seeds'
                  + (' (' + ', '.join(f'seed {s}: {e} against {n}' for s, e, n in later)
                     + ')' if later else ''))
            taught = steps + [e for e, _ in pool.map(_teach, [
                (ms[s], s, H, NOISE, True, 'random') for s in range(seeds, hint_seeds)])]
            taught = taught[:hint_seeds]
            hint = pool.map(_teach, [(model, s, H, NOISE, True, 'hints')
                                     for s, model in enumerate(ms[:hint_seeds])])
            hm, rh = summary([e for e, _ in hint], H), summary(taught, H)
            wins = sum((h or H + 1) < (r or H + 1) for (h, _), r in zip(hint, taught))
            claims += [c for _, cs in hint for c in cs]
            print(f'    {hint_seeds} seeds, with steps (noise {NOISE:g}): random median '
                  f'{rh[0]:5.1f} p90 {rh[1]:5.1f} never {rh[2]}; hints median {hm[0]:5.1f} '
                  f'p90 {hm[1]:5.1f} never {hm[2]}; hints / random {hm[0] / rh[0]:.2f}, '
                  f'hints sooner in {wins} of {hint_seeds} seeds')
        sel = [right for c, right in claims if c >= THRESHOLD]
        print(f'  calibration with steps (noise {NOISE:g}, random and hints): claimed >= '
              f'{THRESHOLD} {len(sel)} times, right {np.mean(sel):.1%} (target >= 95%)')
        pairs = random_pairs(4, 3, 6 if quick else 20)
        regret = {}
        for label, use, oracle in (('totals only', False, False), ('steps', True, False),
                                   ('steps, oracle restart', True, True)):
            regret[label] = float(np.median(pool.map(
                _drift, [(pair, s, use, oracle) for s, pair in enumerate(pairs)])))
    print(f'  closed loop under drift, random m=4 K=3 pairs ({len(pairs)} seeds, drift at '
          f'{DRIFT_AT} of {PRESENTATIONS}, thompson, noise {NOISE:g}): median regret from '
          'the drift on')
    for label, value in regret.items():
        print(f'    {label:24s} {value:8.1f}')
    print(f'    steps / oracle {regret["steps"] / regret["steps, oracle restart"]:.2f} '
          f'(target <= 1.5), steps / totals {regret["steps"] / regret["totals only"]:.2f} '
          '(target <= 0.5)')
    room(quick)
