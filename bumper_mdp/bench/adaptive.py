"""
Adaptive in closed loop: exploration and drift, beside a bandit over pure strategies.

Each run: ``PRESENTATIONS`` presentations of 30 steps, ``TEACH`` taught at random,
then the learner's choice runs each presentation (core.closed_loop); with drift, the
world switches at ``DRIFT_AT`` to a model whose optimum differs. First the rows of
the reference table of adaptive rules (docs/benchmarks.md): no change detector (``outlier_gate``
0, as in the paper), forgetting 1.0 or 0.9; the first of them,
``none`` without the detector at forgetting 1.0, is the paper's rule, and every ratio
``/ paper`` is to it. Then the same rules with the change detector on and forgetting
1.0, as the learner runs by default: ``none``, ``epsilon`` 0.1, ``thompson`` (with
its default ``thompson_scale`` and with the posterior itself, scale 1), and the
peer a user would pick first: MABWiser's Thompson sampling over the K**m pure
strategies, each presentation's payoff per step its reward (scaled to [0, 1] by the
model's payoff range and binarised by a Bernoulli draw, the usual way to give
Beta-Bernoulli Thompson sampling bounded rewards), with and without a sliding window.
MABWiser is a benchmark-only dependency (``pip install -r requirements-bench.txt``).
"""

import numpy as np

from bumper_mdp.app.progress import Progress
from bumper_mdp.bench.teaching import clear_optimum
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.exploration import THOMPSON_SCALE
from bumper_mdp.mdp.model import ControlledMarkovChain, load_model, random_model
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.sim.closed_loop import closed_loop, score

PRESENTATIONS, TEACH, DRIFT_AT, STEPS = 200, 4, 100, 30
WINDOW = 30
RULES = ('none', 'epsilon', 'thompson')


def random_pairs(m, K, n, seed=20_000):
    """``n`` pairs of random models whose optima differ, each with a 1% gap."""
    out, draws = [], 0
    while len(out) < n:
        pair = []
        while len(pair) < 2:
            model = random_model(m, K, np.random.default_rng(seed + draws))
            draws += 1
            if clear_optimum(model):
                pair.append(model)
        a, b = pair
        b = ControlledMarkovChain(a.states, a.decisions, b.P, b.R)
        if tuple(brute_force(a.P, a.r).strategy) != tuple(brute_force(b.P, b.r).strategy):
            out.append((a, b))
    return out


def bandit_loop(model, rng, window=None, drift_model=None, drift_at=None):
    """Run MABWiser's Thompson sampling over pure strategies; returns a ClosedLoop."""
    from mabwiser.mab import LearningPolicy, MAB
    m, K = model.m, model.K
    arms = list(range(K ** m))
    models = [model] + ([drift_model] if drift_model is not None else [])
    lo = min(float(x.R.min()) for x in models)
    hi = max(float(x.R.max()) for x in models)
    coin = np.random.default_rng(rng.integers(2**31))

    def binarize(arm, reward):
        return int(coin.random() < (reward - lo) / max(hi - lo, 1e-12))

    mab = MAB(arms, LearningPolicy.ThompsonSampling(binarizer=binarize),
              seed=int(rng.integers(2**31)))
    chosen, rewards, run, arm_of = [], [], [], []

    def strategy_of(arm):
        return tuple(int(arm // K ** i % K) for i in range(m))

    def choose(done):
        if done:
            chosen.append(arm_of[-1])
            rewards.append(done[-1].payoff / len(done[-1].decisions))
            if window is None:
                (mab.partial_fit if len(chosen) > 1 else mab.fit)(chosen[-1:], rewards[-1:])
            else:
                mab.fit(chosen[-window:], rewards[-window:])
        if len(done) < TEACH:
            arm = int(rng.integers(len(arms)))
        else:
            arm = int(mab.predict())
        arm_of.append(arm)
        run.append(strategy_of(arm))
        return run[-1]

    simulate(model, PRESENTATIONS, STEPS, rng, drift_model=drift_model, drift_at=drift_at,
             teacher=choose)
    return score(model, run, drift_model, drift_at)


def have_mabwiser():
    """Whether the peer can run."""
    try:
        import mabwiser  # noqa: F401
        return True
    except ImportError:
        return False


def one(rule, model, seed, drift=None, **options):
    """
    Run one rule on one model; returns its ClosedLoop.

    ``options``: ``window`` for the bandit; closed_loop's keywords for the others.
    """
    rng = np.random.default_rng(seed)
    at = DRIFT_AT if drift is not None else None
    if rule == 'bandit':
        return bandit_loop(model, rng, options.get('window'), drift, at)
    return closed_loop(model, PRESENTATIONS, STEPS, TEACH, rule, rng, drift_model=drift,
                       drift_at=at, **options)


def pre_drift(run, model):
    """Return the regret of ``run``'s presentations before the drift."""
    return score(model, run.strategies[:DRIFT_AT]).regret


#: The paper's rule: certainty equivalence, no change detector, no forgetting.
PAPER = 'none, no detector (the paper)'
#: The reference table's rows (docs/benchmarks.md): no change detector, forgetting 1.0 or 0.9.
NOTES_ROWS = [(PAPER, 'none', {'gate': 0.0}),
              ('none, no detector, forgetting 0.9', 'none', {'gate': 0.0, 'forgetting': 0.9}),
              ('epsilon 0.1, no det., forgetting 0.9', 'epsilon',
               {'gate': 0.0, 'forgetting': 0.9}),
              ('thompson, no detector', 'thompson', {'gate': 0.0}),
              ('thompson, no detector, forgetting 0.9', 'thompson',
               {'gate': 0.0, 'forgetting': 0.9})]


def table(name, cases, rules, drift):
    """Run every rule on every case; print median regret and the new optimum's share."""
    res = {}
    with Progress(len(rules) * len(cases), f'adaptive {name}') as bar:
        for label, rule, options in rules:
            runs = []
            for seed, (model, other) in enumerate(cases):
                runs.append(one(rule, model, seed, other if drift else None, **options))
                bar.step()
            res[label] = runs
    median = {label: float(np.median([r.regret for r in runs])) for label, runs in res.items()}
    paper, none, eps = median[PAPER], median['none'], median['epsilon 0.1']
    print(f'  {name} ({len(cases)} seeds, {PRESENTATIONS} presentations'
          + (f', drift at {DRIFT_AT}' if drift else ', no drift') + '):')
    print('    rule                                   median regret  / paper  / none  '
          '/ epsilon  ' + ('optimum run from drift+30  before the drift'
                           if drift else 'optimum run (last 100)'))
    for label, runs in res.items():
        start = DRIFT_AT + 30 if drift else PRESENTATIONS - 100
        share = np.mean([np.mean(r.optimal[start:]) for r in runs])
        before = ''
        if drift:
            regret = np.median([pre_drift(r, m) for r, (m, _) in zip(runs, cases)])
            before = ' ' * 19 + f'{regret:10.1f}'
        print(f'    {label:38s} {median[label]:12.1f}  {median[label] / paper:6.2f}  '
              f'{median[label] / none:5.2f}  {median[label] / eps:7.2f}  {share:8.1%}' + before)
    return res


def main(quick=False):
    """Print the adaptive tables."""
    seeds = 6 if quick else 20
    t1 = load_model(config_path('paper_table1.yaml'))
    rules = NOTES_ROWS + [
        ('none', 'none', {}), ('epsilon 0.1', 'epsilon', {}),
        (f'thompson (scale {THOMPSON_SCALE:g})', 'thompson', {}),
        ('thompson, scale 1 (plain)', 'thompson', {'thompson_scale': 1.0})]
    if have_mabwiser():
        rules += [('bandit (MABWiser TS)', 'bandit', {}),
                  (f'bandit, window {WINDOW}', 'bandit', {'window': WINDOW})]
    else:
        print('  (MABWiser not installed: pip install -r requirements-bench.txt for the '
              'bandit peer)')
    print("== adaptive: closed loop; the reference table's rows (no change detector), then the "
          "learner's rules (change detector on, forgetting 1.0)")
    table1 = [(t1, load_model(config_path('paper_table1_swapped.yaml')))] * seeds
    pairs43 = random_pairs(4, 3, seeds)
    for name, cases in (('Table 1 -> swapped', table1), ('random m=4 K=3 pairs', pairs43)):
        table(name, cases, rules, drift=True)
        table(name.split(' ->')[0].replace(' pairs', ''), cases, rules, drift=False)
    pairs53 = random_pairs(5, 3, max(seeds // 2, 3))
    table('random m=5 K=3 (243 strategies)', pairs53, rules, drift=False)
    table('random m=5 K=3 (243 strategies)', pairs53, rules, drift=True)
