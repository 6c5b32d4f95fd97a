"""
Hostile input offline: what once crashed or poisoned the core, and must not again.

Each case comes from issue 7's reproductions: a message that killed the learner, a
payoff that poisoned the estimator, ids that bypassed the repeat check, files that
ended in a traceback.
"""

import json

import numpy as np
import pytest

from bumper_mdp.app.cli import main as cli
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.journal import SeenIndices
from bumper_mdp.io.presentations import (
    dumps, load_obj, parse_line, Presentation, presentation_id)
from bumper_mdp.mdp.inverse import learn, OnlineEstimator
from bumper_mdp.mdp.operator import simulate
from conftest import TABLE1

NAMES = (('left_bumper', 'right_bumper'), ('back_turn_left', 'back_turn_right'))
GOOD = '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'


@pytest.mark.parametrize('text, field', [
    ('[' * 100000 + ']' * 100000, 'json'),              # RecursionError before
    (GOOD + '"payoff":' + '9' * 401 + '}', 'payoff'),   # OverflowError before
    (GOOD + '"payoff":1,"index":' + '7' * 5000 + '}', 'json'),  # ValueError before
    (GOOD + '"payoff":true}', 'payoff'),
    (GOOD + '"payoff":NaN}', 'payoff'),
    ('{"states":[["x"]],"decisions":[],"payoff":1}', 'states[0]'),
])
def test_killer_messages_are_input_errors_naming_the_field(text, field):
    with pytest.raises(InputError) as e:
        parse_line(text, *NAMES)
    assert e.value.field == field
    assert len(str(e.value)) < 400  # the value is cut, not logged whole


@pytest.mark.parametrize('extra, field', [
    ({'session': 3, 'index': 0}, 'session'), ({'session': None, 'index': 0}, 'session'),
    ({'session': '', 'index': 0}, 'session'), ({'session': 's', 'index': 1.0}, 'index'),
    ({'session': 's', 'index': '1'}, 'index'), ({'session': 's', 'index': True}, 'index'),
    ({'session': 's', 'index': -1}, 'index'), ({'session': 's', 'index': 2**60}, 'index'),
    ({'session': 's', 'run': 5, 'index': 0}, 'run'), ({'index': 0}, 'session')])
def test_presentation_ids_are_validated_strictly(extra, field):
    with pytest.raises(InputError) as e:
        presentation_id(extra)
    assert e.value.field == field


def test_seen_indices_handle_gaps_out_of_order_and_huge_indices():
    seen = SeenIndices()
    assert [seen.add(i) for i in (0, 1, 4)] == [0, 0, 2]
    assert 4 in seen and 2 not in seen and seen.missing() == 2
    assert seen.add(2) == 0 and 2 in seen  # out of order: fills its gap
    seen.add(10**15)  # one huge index does not hide the ones after it
    assert 5 not in seen and seen.add(5) == 0 and 5 in seen
    assert seen.runs == [[0, 2], [4, 5], [10**15, 10**15]]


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


def test_learn_on_overflowing_payoffs_prints_valid_json(tmp_path, capsys, table1):
    ps = simulate(table1, 20, 30, np.random.default_rng(5))
    path = tmp_path / 'p.jsonl'
    lines = [dumps(p, *NAMES) for p in ps]
    lines.insert(10, dumps(Presentation(ps[0].states, ps[0].decisions, 1.7e308), *NAMES))
    lines.insert(11, dumps(Presentation(ps[0].states, ps[0].decisions, -1.7e308), *NAMES))
    path.write_text('\n'.join(lines) + '\n')
    assert cli(['learn', '--model', str(TABLE1), str(path), '--json']) == 0
    out = capsys.readouterr().out
    assert 'NaN' not in out and 'Infinity' not in out
    data = json.loads(out)
    assert data['strategy_index'] == [1, 2] and data['presentations'] >= 20


def test_learn_reports_binary_and_nested_lines_and_uses_the_good(tmp_path, capsys, table1):
    ps = simulate(table1, 6, 30, np.random.default_rng(6))
    path = tmp_path / 'p.jsonl'
    with open(path, 'wb') as f:
        for n, p in enumerate(ps):
            f.write(dumps(p, *NAMES).encode() + b'\n')
            if n == 1:
                f.write(b'\xff\xfe\x00binary\x89PNG\n')
            if n == 3:
                f.write(b'[' * 50000 + b']' * 50000 + b'\n')
    assert cli(['learn', '--model', str(TABLE1), str(path), '--json']) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)['presentations'] == 6
    assert f'{path}:3: encoding: not UTF-8' in captured.err
    assert f'{path}:6: json: nested too deeply' in captured.err
    assert 'Traceback' not in captured.err


def test_load_obj_refuses_deep_nesting_without_recursing_forever():
    with pytest.raises(InputError, match='nested too deeply'):
        load_obj('{"a":' * 100000 + '1' + '}' * 100000)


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


def test_a_lasting_change_is_still_followed(table1, table1_swapped):
    """Presentations that agree with each other (a new world) are a change, as before."""
    before = simulate(table1, 30, 30, np.random.default_rng(12))
    after = simulate(table1_swapped, 40, 30, np.random.default_rng(13))
    est = OnlineEstimator(2, 2)
    for p in before + after:
        est.update(p)
    assert est.changes >= 1
    assert tuple(est.solve().strategy) == (1, 0)  # the swapped world's optimum, (2,1)
