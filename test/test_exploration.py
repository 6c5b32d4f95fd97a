"""What the learner runs next (``mdp.exploration``): the optimum, a sample's, a random one."""

import numpy as np

from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.exploration import explore
from bumper_mdp.mdp.inverse import OnlineEstimator
from bumper_mdp.mdp.operator import simulate


def estimator(model, presentations, seed=5):
    est = OnlineEstimator(model.m, model.K)
    for p in simulate(model, presentations, 30, np.random.default_rng(seed)):
        est.update(p)
    return est


def runs(est, exploration, draws, seed=0, **kw):
    rng = np.random.default_rng(seed)
    return [explore(est, exploration, rng, **kw) for _ in range(draws)]


def test_none_runs_the_optimum_of_the_estimates(table1):
    est = estimator(table1, 3)
    best = tuple(int(k) for k in est.solve().strategy)
    assert set(runs(est, 'none', 20)) == {best}
    # epsilon 0 never explores; a given best is used as it is
    assert set(runs(est, 'epsilon', 20, epsilon=0.0)) == {best}
    assert explore(est, 'none', np.random.default_rng(0), best=(1, 0)) == (1, 0)


def test_epsilon_runs_a_random_pure_strategy_that_often(table1):
    est = estimator(table1, 3)
    best = tuple(int(k) for k in est.solve().strategy)
    always = runs(est, 'epsilon', 400, epsilon=1.0)
    assert set(always) == {(0, 0), (0, 1), (1, 0), (1, 1)}
    share = sum(s != best for s in runs(est, 'epsilon', 2000, epsilon=0.2)) / 2000
    assert abs(share - 0.2 * 3 / 4) < 0.04, share  # a random one is the best 1 in 4


def test_thompson_explores_while_unsure_and_settles_once_sure(table1):
    true_best = tuple(int(k) for k in brute_force(table1.P, table1.r).strategy)
    little = estimator(table1, 3, seed=4)  # every pair seen, but few times
    assert not little.unvisited()
    best = tuple(int(k) for k in little.solve().strategy)
    unsure = runs(little, 'thompson', 200)
    assert sum(s != best for s in unsure) > 20
    sure = runs(estimator(table1, 200), 'thompson', 200)
    assert sum(s == true_best for s in sure) >= 190
    # a narrower sample strays less from the estimates' optimum; one seed, one sequence
    narrow = runs(little, 'thompson', 200, thompson_scale=0.01)
    assert sum(s != best for s in narrow) < sum(s != best for s in unsure) / 4
    assert runs(little, 'thompson', 20, seed=7) == runs(little, 'thompson', 20, seed=7)
    # a pair never seen stays as unsure as its prior, however narrow the sample
    one = estimator(table1, 1, seed=2)
    assert one.unvisited() and len(set(runs(one, 'thompson', 200, thompson_scale=0.01))) > 1
