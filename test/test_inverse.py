"""Inverse problem: stages 1 to 3, the online estimator and its checkpoint."""

import json

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.inverse import (
    closest_pure_strategy, decision_frequencies, learn, OnlineEstimator, Presentation)
from bumper_mdp.mdp.operator import simulate


def test_stage1_frequencies_and_closest_pure_strategy():
    # three states; state 3 never visited; state 1 mixes 2:1
    p = Presentation((0, 0, 0, 1, 1), (1, 1, 0, 0), 10.0)
    freq = decision_frequencies(p, 3, 2)
    assert freq[0].tolist() == pytest.approx([1 / 3, 2 / 3])
    assert freq[1].tolist() == [1.0, 0.0]
    assert np.isnan(freq[2]).all()
    assert closest_pure_strategy(freq).tolist() == [1, 0, -1]
    est = OnlineEstimator(3, 2)
    est.update(p)
    assert est.strategies == [[1, 0, -1]]
    assert est.frequencies[0][0] == pytest.approx([1 / 3, 2 / 3])
    assert est.frequencies[0][2] is None  # not visited: no frequency to keep


def test_stage2_prior_and_unvisited_rows():
    est = OnlineEstimator(2, 2, prior=1.0)
    est.update(Presentation((0, 1, 1, 0), (0, 0, 0), 3.0))
    # (k=1, i=1): one transition to 2, prior 0.5 each: (0.5, 1.5)/2
    assert est.P_hat[0, 0].tolist() == pytest.approx([0.25, 0.75])
    assert est.P_hat[1, 0].tolist() == [0.5, 0.5]  # never decided: uniform
    assert est.unvisited() == [(0, 1), (1, 1)]
    assert not est.identifiable()


def test_transitions_regressor_converges_to_the_true_payoffs(table1):
    rng = np.random.default_rng(2)
    est = learn(simulate(table1, 400, 30, rng), 2, 2, regressor='transitions')
    assert np.abs(est.R_hat - table1.R).max() < 0.5
    assert np.abs(est.r_hat - table1.r).max() < 0.5


def test_paper_regressor_is_biased_on_table1(table1):
    # The method note's measurement: regressing v_q on visit counts is biased.
    rng = np.random.default_rng(2)
    est = learn(simulate(table1, 2000, 30, rng), 2, 2, regressor='paper')
    assert np.abs(est.r_hat - table1.r).max() > 5.0


def test_learns_the_optimum_of_table1(table1):
    rng = np.random.default_rng(5)
    est = learn(simulate(table1, 100, 30, rng), 2, 2)
    assert tuple(est.solve().strategy) == (0, 1)
    assert est.identifiable()


def test_ranks_a_strategy_never_demonstrated(table1):
    rng = np.random.default_rng(6)
    ps = simulate(table1, 60, 30, rng, strategies=[(0, 0), (1, 1)])
    est = learn(ps, 2, 2)
    assert tuple(est.solve().strategy) == (0, 1)
    assert est.best_demonstrated() in {(0, 0), (1, 1)}  # the naive baseline cannot


def test_forgetting_follows_a_drifting_room(table1, table1_swapped):
    # After the drift, decisions swap their payoffs: the optimum becomes (2,1).
    drift = table1_swapped
    rng = np.random.default_rng(7)
    ps = simulate(table1, 150, 30, rng, drift_model=drift, drift_at=50)
    forgetful = learn(ps, 2, 2, forgetting=0.9)
    assert tuple(forgetful.solve().strategy) == (1, 0)


def test_bad_presentation_is_rejected_and_changes_nothing(table1):
    rng = np.random.default_rng(8)
    est = learn(simulate(table1, 5, 30, rng), 2, 2)
    before = json.dumps(est.to_dict())
    for bad, field in [(Presentation((0, 1), (0, 1), 1.0), 'states'),
                       (Presentation((0, 5), (0,), 1.0), 'states[1]'),
                       (Presentation((0, 1), (2,), 1.0), 'decisions[0]'),
                       (Presentation((0, 1), (0,), float('nan')), 'payoff')]:
        with pytest.raises(InputError) as e:
            est.update(bad)
        assert e.value.field == field
    assert json.dumps(est.to_dict()) == before


def test_checkpoint_round_trip_continues_identically(table1):
    rng = np.random.default_rng(9)
    ps = simulate(table1, 20, 30, rng)
    whole = learn(ps, 2, 2, forgetting=0.97)
    first = learn(ps[:10], 2, 2, forgetting=0.97)
    resumed = OnlineEstimator.from_dict(json.loads(json.dumps(first.to_dict())))
    for p in ps[10:]:
        resumed.update(p)
    assert np.allclose(resumed.r_hat, whole.r_hat)
    assert np.allclose(resumed.P_hat, whole.P_hat)
    assert resumed.strategies == whole.strategies
    assert resumed.frequencies == whole.frequencies


def test_checkpoint_of_another_kind_is_refused():
    with pytest.raises(InputError, match='format'):
        OnlineEstimator.from_dict({'format': 'something/else'})


# -- hostile payoffs: the gate holds back what would poison the estimates -------------
def test_an_absurd_payoff_is_held_back_and_does_not_flip_the_strategy(table1):
    ps = simulate(table1, 60, 30, np.random.default_rng(3))
    clean = learn(ps, 2, 2)
    est = OnlineEstimator(2, 2)
    for q, p in enumerate(ps):
        if q == 20:
            step = est.update(Presentation(p.states, p.decisions, 5e6))  # 1.7e5 per step
            assert step.outcome == 'held' and step.z > 1e3
            with pytest.raises(InputError, match='beyond any payoff of 30 steps'):
                est.update(Presentation(p.states, p.decisions, 1e12))  # refused outright
        est.update(p)
    assert est.outliers == 1 and est.changes == 0 and not est.held
    assert tuple(est.solve().strategy) == tuple(clean.solve().strategy) == (0, 1)
    assert np.allclose(est.r_hat, clean.r_hat)


def test_overflowing_payoffs_never_make_the_estimates_non_finite(table1):
    ps = simulate(table1, 5, 30, np.random.default_rng(4))
    for warm in (0, 5):  # first thing it sees, or after some learning
        est = learn(ps[:warm], 2, 2)
        for v in (1.7e308, -1.7e308, 1.7e308, -1.7e308):
            try:
                est.update(Presentation(ps[0].states, ps[0].decisions, v))
            except InputError as e:
                assert e.field == 'payoff'
            assert np.isfinite(est.r_hat).all() and np.isfinite(est.rls.C).all()
        json.dumps(est.to_dict(), allow_nan=False)  # a checkpoint without NaN
        assert np.isfinite(est.solve().mean_payoff)


def test_a_lasting_change_still_gets_through_the_gate(table1, table1_swapped):
    drift = table1_swapped
    for seed in range(5):
        ps = simulate(table1, 150, 30, np.random.default_rng(seed), drift_model=drift,
                      drift_at=50)
        est = learn(ps, 2, 2, forgetting=0.9)
        assert tuple(est.solve().strategy) == (1, 0)  # the new optimum
        assert est.changes >= 1
        gated = learn(ps, 2, 2, forgetting=0.9, gate=0.0)  # the gate off: same answer
        assert tuple(gated.solve().strategy) == (1, 0)


def test_outliers_that_contradict_each_other_are_no_change_of_the_world(table1):
    """Twenty valid, three wild (each within the bounds), twenty valid: as if never sent."""
    ps = simulate(table1, 40, 30, np.random.default_rng(11))
    clean = learn(ps, 2, 2)
    for wild in ((3e7, -2e7, 2.9e7), (2.5e7, 2.5e7 * 0.001, -1e7)):
        est = OnlineEstimator(2, 2)
        for q, p in enumerate(ps):
            if q == 20:
                for v in wild:
                    est.update(Presentation(p.states, p.decisions, v))
            est.update(p)
        assert est.changes == 0 and est.outliers == 3, wild
        assert np.allclose(est.r_hat, clean.r_hat, rtol=0.01)


@settings(max_examples=25, deadline=None)
@given(first=st.sampled_from((1.0, -1.0)), runs=st.integers(1, 3),
       sizes=st.lists(st.floats(1e5, 3e7), min_size=6, max_size=14),
       steps=st.booleans())
def test_outliers_that_take_turns_never_confirm_a_change(first, runs, sizes, steps):
    """
    +3e7 and -3e7 in turn: three "changes", estimates 54% off 180 presentations later.

    Outliers whose signs take turns (in runs of ``runs``), with their totals or with
    their steps' payoffs: no change is confirmed, and the estimates are those of the
    valid presentations alone, within 1%.
    """
    import dataclasses
    from bumper_mdp.mdp.model import load_model
    from conftest import TABLE1
    table1 = load_model(TABLE1)
    ps = simulate(table1, 70, 30, np.random.default_rng(21), with_step_payoffs=steps)
    clean = learn(ps, 2, 2)
    # each outlier on a path of its own, as sessions go (on one path, the second
    # outlier contradicts the first even to a widened fit)
    paths = simulate(table1, len(sizes), 30, np.random.default_rng(22))
    est, sent = OnlineEstimator(2, 2), False
    for q, p in enumerate(ps):
        if q >= 20 and est.gate_open and not sent:  # (before, nothing is held back)
            sent = True
            for n, (v, path) in enumerate(zip(sizes, paths)):
                v *= first * (-1.0) ** (n // runs)
                est.update(dataclasses.replace(
                    path, payoff=v, step_payoffs=(v / 30,) * 30 if steps else None))
        est.update(p)
    assert sent and est.changes == 0
    assert np.allclose(est.r_hat, clean.r_hat, rtol=0.01)
    assert tuple(est.solve().strategy) == tuple(clean.solve().strategy)


def test_a_lasting_change_is_still_followed(table1, table1_swapped):
    """Presentations that agree with each other (a new world) are a change, as before."""
    before = simulate(table1, 30, 30, np.random.default_rng(12))
    after = simulate(table1_swapped, 40, 30, np.random.default_rng(13))
    est = OnlineEstimator(2, 2)
    for p in before + after:
        est.update(p)
    assert est.changes >= 1
    assert tuple(est.solve().strategy) == (1, 0)  # the swapped world's optimum, (2,1)
