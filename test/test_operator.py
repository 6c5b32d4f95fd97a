"""The simulated operator and its chain (``mdp.operator``): offline teaching sessions."""

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.operator import parse_strategies, ScriptedOperator, simulate


def test_sessions_run_on_from_state_to_state_and_pay_what_the_model_says(table1):
    ps = simulate(table1, 5, 30, np.random.default_rng(0), with_step_payoffs=True)
    assert [len(p.decisions) for p in ps] == [30] * 5
    for p, q in zip(ps, ps[1:]):
        assert q.states[0] == p.states[-1]  # one continuous run
    for p in ps:
        steps = zip(p.states, p.decisions, p.states[1:])
        assert p.step_payoffs == tuple(table1.R[k, i, j] for i, k, j in steps)
        assert p.payoff == pytest.approx(sum(p.step_payoffs))
    assert simulate(table1, 2, 5, np.random.default_rng(0)) == \
        simulate(table1, 2, 5, np.random.default_rng(0))


def test_a_pure_strategy_is_followed_and_epsilon_takes_another_decision(table1):
    (p,) = simulate(table1, 1, 400, np.random.default_rng(1), strategies=[(1, 0)])
    assert all(k == (1, 0)[i] for i, k in zip(p.states, p.decisions))
    (mixed,) = simulate(table1, 1, 2000, np.random.default_rng(1), strategies=[(1, 0)],
                        epsilon=0.25)
    off = np.mean([k != (1, 0)[i] for i, k in zip(mixed.states, mixed.decisions)])
    assert abs(off - 0.25) < 0.04


def test_from_the_drift_presentation_on_the_drift_model_pays(table1, table1_swapped):
    ps = simulate(table1, 4, 50, np.random.default_rng(2), drift_model=table1_swapped,
                  drift_at=2, with_step_payoffs=True)
    for q, p in enumerate(ps):
        truth = table1_swapped if q >= 2 else table1
        assert p.step_payoffs == tuple(truth.R[k, i, j] for i, k, j in
                                       zip(p.states, p.decisions, p.states[1:]))


def test_step_noise_is_drawn_only_when_asked_and_the_total_keeps_the_sum(table1):
    (noisy,) = simulate(table1, 1, 30, np.random.default_rng(3), step_noise=5.0,
                        with_step_payoffs=True)
    steps = zip(noisy.states, noisy.decisions, noisy.states[1:])
    exact = [table1.R[k, i, j] for i, k, j in steps]
    assert noisy.step_payoffs != tuple(exact)
    assert noisy.payoff == pytest.approx(sum(noisy.step_payoffs))


@pytest.mark.parametrize('presentations, steps, noise, field', [
    (0, 1, 0.0, 'presentations'), (1, 0, 0.0, 'steps'), (1, 1, -1.0, 'step_noise'),
    (1, 1, float('nan'), 'step_noise')])
def test_bad_session_settings_are_refused_by_name(table1, presentations, steps, noise, field):
    with pytest.raises(InputError, match=field):
        simulate(table1, presentations, steps, np.random.default_rng(0), step_noise=noise)


def test_strategies_are_written_1_based_and_kept_0_based():
    assert parse_strategies('1,2 2,2', 2, 2) == [(0, 1), (1, 1)]
    for bad in ('', '1,3', '1', 'a,b'):
        with pytest.raises(InputError, match='strategies'):
            parse_strategies(bad, 2, 2)
    with pytest.raises(InputError, match='epsilon'):
        ScriptedOperator(2, 2, np.random.default_rng(0), epsilon=1.5)
