"""The learner in closed loop (core and bumper-mdp closed-loop): exploration and drift."""

import json

import numpy as np
import pytest

from bumper_mdp.app.cli import main as cli
from bumper_mdp.io.errors import InputError
from bumper_mdp.sim.closed_loop import closed_loop
from conftest import TABLE1, TABLE1_SWAPPED


def test_after_a_drift_the_change_detector_finds_the_new_optimum_the_paper_does_not(
        table1, table1_swapped):
    # with the detector (the default gate) Thompson follows the drift; the greedy rule,
    # held back as the node holds it (after a change the fresh estimates are not
    # identifiable, so what ran runs on), follows it only where the taught strategy
    # shows the new optimum; the paper's rule as the paper has it (gate 0) rarely
    runs = {(ex, gate): [closed_loop(table1, 160, 30, 4, ex, np.random.default_rng(seed),
                                     drift_model=table1_swapped, drift_at=60, gate=gate)
                         for seed in range(6)]
            for ex, gate in (('none', 6.0), ('thompson', 6.0), ('none', 0.0))}
    late = {key: np.mean([np.mean(r.optimal[90:]) for r in rs]) for key, rs in runs.items()}
    regret = {key: np.median([r.regret for r in rs]) for key, rs in runs.items()}
    assert late['thompson', 6.0] >= 0.9 and late['none', 6.0] < late['thompson', 6.0]
    assert late['none', 0.0] < 0.6
    assert regret['thompson', 6.0] < 0.3 * regret['none', 0.0]
    r = runs['thompson', 6.0][0]
    assert r.true_optimum[59] == (0, 1) and r.true_optimum[60] == (1, 0)


def test_without_the_change_detector_exploring_alone_does_not_follow_the_drift(
        table1, table1_swapped):
    # adaptive.md's row "Thompson, forgetting 1.0": 1% of the new optimum; with the
    # detector (the default gate) the test above sees >= 90%.
    runs = [closed_loop(table1, 160, 30, 4, 'thompson', np.random.default_rng(seed),
                        drift_model=table1_swapped, drift_at=60, gate=0.0)
            for seed in range(3)]
    assert np.mean([np.mean(r.optimal[90:]) for r in runs]) < 0.2


def test_without_drift_exploring_costs_little(table1):
    regret = {ex: np.median([closed_loop(table1, 100, 30, 4, ex,
                                         np.random.default_rng(seed)).regret
                             for seed in range(6)]) for ex in ('none', 'thompson')}
    assert regret['thompson'] <= 1.5 * regret['none'] + 50


def test_a_tempered_thompson_sample_explores_less():
    from bumper_mdp.mdp.model import random_model
    model = random_model(4, 3, np.random.default_rng(7))

    def switches(**kw):
        runs = [closed_loop(model, 100, 30, 4, 'thompson', np.random.default_rng(seed), **kw)
                for seed in range(4)]
        return sum(f != g for r in runs for f, g in zip(r.strategies[20:], r.strategies[21:]))
    assert switches() < 0.7 * switches(thompson_scale=1.0)


def test_closed_loop_command_json(capsys, table1, table1_swapped):
    assert cli(['closed-loop', str(TABLE1), '--presentations', '40', '--teach', '4',
                '--exploration', 'epsilon', '--epsilon', '0.2',
                '--drift-model', str(TABLE1_SWAPPED),
                '--drift-at', '21', '--seed', '3', '--outlier-gate', '0', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out['strategies']) == len(out['optimal']) == 40
    assert out['true_optimum'][19] == [1, 2] and out['true_optimum'][20] == [2, 1]
    assert out['optimal'] == [s == t for s, t in zip(out['strategies'], out['true_optimum'])]
    assert out['regret'] >= 0.0
    # the same run as the core's, its change detector off as asked
    same = closed_loop(table1, 40, 30, 4, 'epsilon', np.random.default_rng(3), 0.2,
                       drift_model=table1_swapped, drift_at=20, gate=0.0)
    assert out['regret'] == pytest.approx(same.regret)
    assert out['strategies'] == [[k + 1 for k in f] for f in same.strategies]


def test_bad_arguments_name_the_field(table1):
    with pytest.raises(InputError, match='exploration'):
        closed_loop(table1, 10, 30, 2, 'greedy', np.random.default_rng(0))
    with pytest.raises(InputError, match='thompson_scale'):
        closed_loop(table1, 10, 30, 2, 'thompson', np.random.default_rng(0), thompson_scale=0.0)
    with pytest.raises(InputError, match='teach'):
        closed_loop(table1, 10, 30, 11, 'none', np.random.default_rng(0))
    with pytest.raises(InputError, match="outlier_gate.*-1"):
        closed_loop(table1, 10, 30, 2, 'none', np.random.default_rng(0), gate=-1.0)


def test_the_closed_loop_holds_back_as_the_learner_node_does(table1):
    """Certainty equivalence runs an optimum only once the estimates are identifiable."""
    from bumper_mdp.mdp.exploration import held_back
    from bumper_mdp.mdp.operator import simulate
    from bumper_mdp.mdp.session import LearningSession
    run = closed_loop(table1, 6, 30, 1, 'none', np.random.default_rng(5)).strategies
    # what one taught presentation shows of Table 1: its strategy's decisions only
    one = simulate(table1, 1, 30, np.random.default_rng(0), teacher=lambda done: run[0])
    session = LearningSession(table1.m, table1.K, 'ignore')
    session.offer(one[0])
    assert held_back(session.est, 'none') == 'no identifiable strategy yet'
    assert held_back(session.est, 'thompson') is None  # exploring, it may run
    assert run == [run[0]] * 6  # never identifiable: what was taught runs on
