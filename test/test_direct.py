"""Direct problem: stationary law, V^f, brute force and policy iteration."""

import numpy as np
import pytest

from bumper_mdp.io.errors import MultichainError
from bumper_mdp.mdp import direct
from bumper_mdp.mdp.model import ControlledMarkovChain, random_model


def test_table1_mean_payoffs_match_the_method_note(table1):
    sol = direct.brute_force(table1.P, table1.r)
    values = {f: round(v, 2) for f, v in sol.table}
    assert values == {(0, 0): 40.77, (0, 1): 71.15, (1, 0): 31.42, (1, 1): 50.39}
    assert tuple(sol.strategy) == (0, 1)


def test_policy_iteration_agrees_with_brute_force_on_random_models():
    rng = np.random.default_rng(3)
    for trial in range(40):
        m, K = rng.integers(2, 6), rng.integers(2, 4)
        model = random_model(m, K, rng, density=0.6 if trial % 2 else 1.0)
        brute = direct.brute_force(model.P, model.r)
        pi = direct.policy_iteration(model.P, model.r)
        assert pi.mean_payoff == pytest.approx(brute.mean_payoff, rel=1e-9)
        assert direct.mean_payoff(model, pi.strategy) == pytest.approx(brute.mean_payoff)


def test_stationary_distribution_solves_balance(table1):
    Pf, _ = direct.strategy_chain(table1.P, table1.r, (0, 1))
    pi = direct.stationary_distribution(Pf)
    assert pi.sum() == pytest.approx(1.0)
    assert np.allclose(Pf.T @ pi, pi)


def periodic_model():
    # Two states that always swap (a 2-cycle): state 1 pays 1 or 3, state 2 pays 0.
    P = [[[0, 1], [1, 0]], [[0, 1], [1, 0]]]
    R = [[[0, 1], [0, 0]], [[0, 3], [0, 0]]]
    return ControlledMarkovChain(['a', 'b'], ['x', 'y'], P, R)


def test_periodic_chain_gain_is_the_time_average():
    model = periodic_model()
    pi = direct.policy_iteration(model.P, model.r)
    # half the steps are in state 1, whose best payoff is 3: gain 1.5, not 3
    assert pi.mean_payoff == pytest.approx(1.5)
    assert direct.brute_force(model.P, model.r).mean_payoff == pytest.approx(1.5)
    assert pi.strategy[0] == 1


def test_multichain_is_reported_not_solved():
    # decision 1 keeps each state where it is: two closed classes
    P = [[[1, 0], [0, 1]], [[0.5, 0.5], [0.5, 0.5]]]
    R = [[[5, 0], [0, 1]], [[1, 1], [1, 1]]]
    model = ControlledMarkovChain(['a', 'b'], ['stay', 'mix'], P, R)
    with pytest.raises(MultichainError, match='2 closed classes') as e:
        direct.mean_payoff(model, (0, 0))
    assert e.value.classes == [[0], [1]]
    sol = direct.brute_force(model.P, model.r)
    assert [f for f, v in sol.table if v is None] == [(0, 0)]
    assert len(sol.multichain) == 1
    with pytest.raises(MultichainError):
        direct.policy_iteration(model.P, model.r, start=(0, 0))


def test_transient_states_are_fine():
    # state 3 is transient under every decision
    P = [[[1, 0, 0], [1, 0, 0], [0.5, 0.5, 0]]]
    R = [[[2, 0, 0], [0, 0, 0], [0, 0, 0]]]
    model = ControlledMarkovChain(['a', 'b', 'c'], ['x'], P, R)
    assert direct.mean_payoff(model, (0, 0, 0)) == pytest.approx(2.0)


def test_brute_force_refuses_huge_enumerations():
    rng = np.random.default_rng(0)
    model = random_model(25, 2, rng)
    with pytest.raises(ValueError, match='policy-iteration'):
        direct.brute_force(model.P, model.r)


@pytest.mark.parametrize('self_loop', [None, 0.99])
def test_iterative_evaluation_matches_the_direct_solve(self_loop):
    rng = np.random.default_rng(11)
    model = random_model(300, 3, rng, self_loop=self_loop)
    assert model.m >= direct.ITERATIVE_FROM
    sol = direct.policy_iteration(model.P, model.r)
    Pf, rf = direct.strategy_chain(model.P, model.r, sol.strategy)
    pi = direct.stationary_distribution(Pf)
    assert sol.mean_payoff == pytest.approx(float(pi @ rf), rel=1e-10)
    # optimality: no single-state change improves V (checked exactly on 20 states)
    for i in rng.choice(model.m, 20, replace=False):
        for k in range(model.K):
            f = sol.strategy.copy()
            f[i] = k
            assert direct.mean_payoff(model, f) <= sol.mean_payoff + 1e-9


def test_the_batched_policy_iteration_is_the_same_rule():
    from bumper_mdp.mdp.direct import policy_iteration, policy_iteration_many
    from bumper_mdp.mdp.model import random_model
    models = [random_model(5, 3, np.random.default_rng(s)) for s in range(20)]
    P = np.stack([m.P for m in models])
    r = np.stack([m.r for m in models])
    batched = policy_iteration_many(P, r, np.zeros(5, dtype=int))
    for m, f in zip(models, batched):
        assert tuple(f) == tuple(policy_iteration(m.P, m.r, start=np.zeros(5, int)).strategy)
    # an exact tie keeps the decision it starts from, in both
    tied = random_model(5, 2, np.random.default_rng(99))
    rt = tied.r.copy()
    Pt = tied.P.copy()
    Pt[1], rt[1] = Pt[0], rt[0]
    for start in ((0,) * 5, (1,) * 5):
        assert tuple(policy_iteration(Pt, rt, start=np.array(start)).strategy) == start
        assert tuple(policy_iteration_many(Pt[None], rt[None], start)[0]) == start


def test_closed_classes_dense_and_sparse_agree():
    """Up to DENSE_CLASSES_UP_TO states numpy finds them; scipy above: the same classes."""
    from bumper_mdp.mdp import direct
    rng = np.random.default_rng(4)
    for _ in range(300):
        m = int(rng.integers(1, 14))
        P = (rng.random((m, m)) < rng.uniform(0.05, 0.5)) * rng.random((m, m))
        P[np.arange(m), rng.integers(m, size=m)] += 0.1
        P /= P.sum(axis=1, keepdims=True)
        dense = sorted(direct.closed_classes(P))
        limit, direct.DENSE_CLASSES_UP_TO = direct.DENSE_CLASSES_UP_TO, 0
        try:
            sparse = sorted(direct.closed_classes(P))
        finally:
            direct.DENSE_CLASSES_UP_TO = limit
        assert dense == sparse, P
