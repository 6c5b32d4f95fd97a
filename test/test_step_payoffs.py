"""Per-step payoffs: the record, the recorder, the estimator, the session, the posterior."""

import json
import math

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import (
    dumps, parse_line, Presentation, presentation_from_obj)
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.inverse import OnlineEstimator
from bumper_mdp.mdp.model import random_model
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.mdp.session import LearningSession
from bumper_mdp.mdp.teaching import teach
from bumper_mdp.robot.recording import PresentationCutter

from test_recording import ANGLES, DECISIONS, Drive, STATES


def test_the_recorder_gives_each_step_its_path_and_they_add_up_to_the_total():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=3)
    d = Drive(c)
    d.bump('left_bumper')
    for metres, state in ((2.0, 'right_bumper'), (0.5, 'left_bumper'),
                          (1.25, 'left_bumper')):
        d.leg(state, metres)
    p = c.finished[0].presentation
    assert p.step_payoffs == pytest.approx((2.0, 0.5, 1.25))
    assert math.fsum(p.step_payoffs) == pytest.approx(p.payoff, abs=1e-12)


def test_a_step_longer_than_the_odometry_history_still_has_its_path():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps_per_presentation=2)
    d = Drive(c)
    d.bump('left_bumper')
    d.leg('right_bumper')
    d.react(1.5)
    for _ in range(10):            # 10 m in 5,000 samples: more than the history holds
        d.forward(1.0, steps=500)
    d.bump('right_bumper')
    assert c.finished[0].presentation.step_payoffs == pytest.approx((1.0, 10.0))


def test_the_recorder_gives_each_step_its_new_area():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, 2, payoff='coverage')
    d = Drive(c)
    c.coverage(1.0)
    d.bump('left_bumper')
    d.leg('right_bumper', covered=1.75)
    d.leg('right_bumper', covered=2.0)
    p = c.finished[0].presentation
    assert p.payoff == pytest.approx(1.0) and p.step_payoffs == pytest.approx((0.75, 0.25))


def test_a_score_is_the_total_only():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, 1, payoff='operator_score')
    d = Drive(c)
    d.bump('left_bumper')
    d.leg('right_bumper')
    c.score(3.0)
    assert c.finished[0].presentation.step_payoffs is None


def obj(steps, payoff=3.0, kind=None):
    out = {'states': ['a', 'b', 'a', 'b'], 'decisions': ['x', 'y', 'x'], 'payoff': payoff,
           'step_payoffs': steps}
    if kind:
        out['payoff_kind'] = kind
    return out


@pytest.mark.parametrize('steps, payoff, kind, field', [
    ([1.0, 1.0, 1.5], 3.0, None, 'step_payoffs'),      # the sum is not the total
    ([1.0, 2.0], 3.0, None, 'step_payoffs'),           # one per decision
    ([1.0, 'x', 2.0], 3.0, None, r'step_payoffs\[1\]'),
    ([1.0, True, 2.0], 3.0, None, r'step_payoffs\[1\]'),
    ([4.0, -1.0, 0.0], 3.0, 'useful_path', r'step_payoffs\[1\]'),  # a path back
    ([2.0, None, 2.0], 3.0, 'useful_path', 'step_payoffs'),  # the unscored one < 0
    ([1.0, 1e300, 1.0], 3.0, None, r'step_payoffs\[1\]'),
    ({'a': 1}, 3.0, None, 'step_payoffs'),
])
def test_step_payoffs_that_do_not_fit_are_refused_by_name(steps, payoff, kind, field):
    with pytest.raises(InputError, match=field):
        presentation_from_obj(obj(steps, payoff, kind), ('a', 'b'), ('x', 'y'))


def test_step_payoffs_survive_a_line_and_a_step_may_have_none():
    p = presentation_from_obj(obj([1.0, None, 0.5]), ('a', 'b'), ('x', 'y'))
    assert p.step_payoffs == (1.0, None, 0.5) and p.scored_steps == 2
    assert parse_line(dumps(p, ('a', 'b'), ('x', 'y')), ('a', 'b'), ('x', 'y')) == p
    assert p.totals_only().step_payoffs is None and p.totals_only().payoff == 3.0
    exact = presentation_from_obj(obj([0.1, 0.2, 2.7]), ('a', 'b'), ('x', 'y'))
    assert exact.scored_steps == 3  # 0.1 + 0.2 + 2.7 != 3.0 in floats: within tolerance


def model_and_sessions(step_noise, presentations=40, seed=3):
    model = random_model(3, 2, np.random.default_rng(seed))
    ps = simulate(model, presentations, 30, np.random.default_rng(seed),
                  step_noise=step_noise, with_step_payoffs=True)
    return model, ps


def test_noise_free_steps_pin_each_payoff_seen_and_totals_do_not():
    model, ps = model_and_sessions(0.0, presentations=3)
    steps, totals = OnlineEstimator(3, 2), OnlineEstimator(3, 2)
    for p in ps:
        steps.update(p)
        totals.update(p.totals_only())
    seen = steps.counts.ravel() > 0
    assert np.allclose(steps.rls.theta[seen], model.R.ravel()[seen], atol=1e-3)
    assert not np.allclose(totals.rls.theta[seen], model.R.ravel()[seen], atol=1.0)
    assert steps.step_observations == 90 and steps.total_observations == 0
    assert totals.step_observations == 0 and totals.total_observations == 3


def test_ignore_learns_exactly_what_the_totals_alone_teach():
    _, ps = model_and_sessions(5.0)
    ignore, totals = LearningSession(3, 2, 'ignore'), LearningSession(3, 2)
    for p in ps:
        ignore.offer(p)
        totals.offer(p.totals_only())
    assert json.dumps(ignore.to_dict()) == json.dumps(totals.to_dict())
    assert ignore.est.step_observations == 0


def test_the_noise_of_a_step_is_estimated_in_units_of_a_total():
    sd = 8.0
    _, ps = model_and_sessions(sd, presentations=60)
    est = OnlineEstimator(3, 2)
    for p in ps:
        est.update(p)
    assert est.s2 == pytest.approx(30 * sd ** 2, rel=0.15)  # a total of 30 such steps


def test_a_session_may_score_some_steps_only():
    model, ps = model_and_sessions(0.0, presentations=60, seed=4)
    rng = np.random.default_rng(0)
    est = OnlineEstimator(3, 2)
    for p in ps:
        kept = tuple(v if rng.random() < 0.3 else None for v in p.step_payoffs)
        est.update(Presentation(p.states, p.decisions, p.payoff, step_payoffs=kept))
    assert 0 < est.step_observations < 60 * 30 and est.total_observations == 60
    seen = est.counts.ravel() > 5
    assert np.allclose(est.rls.theta[seen], model.R.ravel()[seen], atol=1e-3)


def test_a_held_step_presentation_survives_the_checkpoint_and_v3_still_reads():
    _, ps = model_and_sessions(1.0, presentations=30)
    est = OnlineEstimator(3, 2)
    for p in ps:
        est.update(p)
    odd = ps[-1]
    wild = Presentation(odd.states, odd.decisions, odd.payoff + 1e4,
                        step_payoffs=tuple(v + 1e4 / 30 for v in odd.step_payoffs))
    assert est.update(wild).outcome == 'held'
    again = OnlineEstimator.from_dict(json.loads(json.dumps(est.to_dict())))
    assert again.held[0][1] == wild and again.step_observations == est.step_observations
    assert json.dumps(again.to_dict()) == json.dumps(est.to_dict())
    old = est.to_dict()
    old.update(format='bumper_mdp.estimator/3', held=[])
    del old['observations']
    v3 = OnlineEstimator.from_dict(old)
    assert v3.step_observations == 0 and v3.total_observations == v3.presentations


def test_confident_claims_from_steps_are_right():
    claims = []
    for seed in range(4):
        model = random_model(3, 2, np.random.default_rng(100 + seed))
        true = tuple(int(k) for k in brute_force(model.P, model.r).strategy)
        _, learner = teach(model, 25, 30, np.random.default_rng(seed), 'random', seed,
                           step_noise=20.0, with_step_payoffs=True)
        claims += [b.strategy == true for b in learner.beliefs if b.confidence >= 0.95]
    assert len(claims) >= 20 and np.mean(claims) >= 0.95


@pytest.mark.parametrize('mode', ['use', 'ignore'])
def test_the_node_and_learn_agree_to_the_bit_with_step_payoffs(make_node, table1, tmp_path,
                                                               capsys, mode):
    from bumper_mdp.app.cli import main as cli
    from bumper_mdp.nodes.learner import Learner
    from conftest import TABLE1
    ps = simulate(table1, 12, 30, np.random.default_rng(7), step_noise=3.0,
                  with_step_payoffs=True)
    lines = [dumps(p, table1.states, table1.decisions, {'session': 's', 'index': q})
             for q, p in enumerate(ps)]
    path = tmp_path / 'steps.jsonl'
    path.write_text('\n'.join(lines) + '\n')
    learner = make_node(Learner, model_file=str(TABLE1), step_payoffs=mode)
    for line in lines + lines[:3]:  # and a backlog again: repeats
        learner.take(json.loads(line))
    capsys.readouterr()
    assert cli(['learn', '--model', str(TABLE1), str(path), '--step-payoffs', mode,
                '--json']) == 0
    offline = json.loads(capsys.readouterr().out)
    assert np.array_equal(np.array(offline['payoff_estimates']), learner.est.r_hat)
    assert learner.session.counts['repeats'] == 3
    steps = learner.est.step_observations
    assert offline['learned_steps'] == steps == (12 * 30 if mode == 'use' else 0)
    assert offline['learned_totals'] == (0 if mode == 'use' else 12)


def scored_session(bumps):
    c = PresentationCutter(STATES, DECISIONS, ANGLES, bumps, payoff='operator_score')
    d = Drive(c)
    d.bump('left_bumper')
    return c, d


def test_a_scored_reaction_is_its_steps_payoff_and_the_score_its_total():
    c, d = scored_session(3)
    with pytest.raises(InputError, match='reaction_score'):
        c.score_reaction(1.0)  # nothing decided yet
    d.leg('right_bumper')
    assert c.score_reaction(1.0) == 0
    d.leg('right_bumper')
    d.leg('right_bumper')         # the third closes it; it waits for its score
    assert c.finished == [] and c.waiting_for_score
    assert c.score_reaction(-1.0) == 2  # the last reaction of the one waiting
    c.score(4.0)
    p = c.finished[0].presentation
    assert p.payoff == 4.0 and p.step_payoffs == (1.0, None, -1.0)


def test_every_reaction_scored_needs_no_presentation_score():
    c, d = scored_session(2)
    d.leg('right_bumper')
    c.score_reaction(2.0)
    d.leg('right_bumper')
    assert c.waiting_for_score
    c.score_reaction(0.5)
    assert not c.waiting_for_score
    p = c.finished[0].presentation
    assert p.payoff == 2.5 and p.step_payoffs == (2.0, 0.5)


def test_a_reaction_is_scored_only_where_the_payoff_is_a_score():
    c = PresentationCutter(STATES, DECISIONS, ANGLES, 2)
    with pytest.raises(InputError, match='useful_path'):
        c.score_reaction(1.0)
    with pytest.raises(InputError, match='finite'):
        scored_session(2)[0].score_reaction(float('nan'))


def test_g_and_b_score_the_last_reaction_where_the_payoff_is_a_score(make_node):
    import io
    from std_msgs.msg import Float64
    from bumper_mdp.nodes.keyboard_teleop import KeyboardTeleop
    from bumper_mdp.robot.teleop_screen import render
    teleop = make_node(lambda **kw: KeyboardTeleop(stream=io.StringIO(), out=io.StringIO(),
                                                   **kw), payoff='operator_score')
    sent = []
    teleop.create_subscription(Float64, 'reaction_score', lambda m: sent.append(m.data), 10)
    teleop.view.last_reaction = 'left_bumper -> back_turn_right'
    teleop.on_key('g')
    assert 'scored +1' in teleop.view.message and 'back_turn_right' in teleop.view.message
    teleop.on_key('b')
    assert 'scored -1' in teleop.view.message
    assert 'g/b: good/bad' in '\n'.join(render(teleop.view))
    import time
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=teleop.context)
    executor.add_node(teleop)
    deadline = time.monotonic() + 5.0
    while len(sent) < 2 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    executor.remove_node(teleop)
    assert sent == [1.0, -1.0]
    path = make_node(lambda **kw: KeyboardTeleop(stream=io.StringIO(), out=io.StringIO(),
                                                 **kw))
    path.on_key('g')  # a path is measured, not scored
    assert 'unknown key' in path.view.message
    assert 'g/b' not in '\n'.join(render(path.view))


def ar_steps(model, presentations, seed, rho, sd):
    """Sessions of 30 steps whose steps' noises are AR(1), as a room's paths are."""
    rng = np.random.default_rng(seed + 1)
    out = []
    for p in simulate(model, presentations, 30, np.random.default_rng(seed)):
        noise, last = [], 0.0
        for _ in p.decisions:
            last = rho * last + math.sqrt(1 - rho ** 2) * sd * rng.standard_normal()
            noise.append(last)
        steps = tuple(float(model.R[k, i, j] + e) for k, i, j, e in
                      zip(p.decisions, p.states, p.states[1:], noise))
        out.append(Presentation(p.states, p.decisions, math.fsum(steps),
                                step_payoffs=steps))
    return out


def test_the_correlation_of_consecutive_steps_is_estimated_and_whitened():
    model = random_model(3, 2, np.random.default_rng(5))
    rho, sd = -0.55, 6.0
    est = OnlineEstimator(3, 2)
    for p in ar_steps(model, 60, 5, rho, sd):
        est.update(p)
    assert est.step_correlation == pytest.approx(rho, abs=0.1)
    assert est.s2 == pytest.approx(30 * sd ** 2, rel=0.2)  # a step's marginal variance
    independent = OnlineEstimator(3, 2)
    for p in model_and_sessions(sd, presentations=60)[1]:
        independent.update(p)
    assert abs(independent.step_correlation) < 0.1


def ar_session_error(monkeypatch, max_lag, seed):
    """Mean squared z of the predicted totals of 20 new presentations, given the truth."""
    import bumper_mdp.mdp.inverse as inverse
    from bumper_mdp.mdp.inverse import transition_counts
    from bumper_mdp.mdp.posterior import payoff_posterior
    monkeypatch.setattr(inverse, 'MAX_STEP_LAG', max_lag)
    model = random_model(3, 2, np.random.default_rng(seed))
    est = OnlineEstimator(3, 2)
    ps = ar_steps(model, 80, seed, -0.55, 6.0)
    for p in ps[:60]:
        est.update(p)
    mean, root = payoff_posterior(est)
    z2 = []
    for p in ps[60:]:
        x = transition_counts(p, 3, 2).ravel()
        z2.append((x @ (mean - model.R.ravel())) ** 2 / (x @ root @ root.T @ x))
    return float(np.mean(z2))


def test_whitened_steps_give_the_totals_an_honest_posterior(monkeypatch):
    whitened = np.mean([ar_session_error(monkeypatch, 0.9, s) for s in range(8)])
    independent = np.mean([ar_session_error(monkeypatch, 0.0, s) for s in range(8)])
    assert 0.75 <= whitened <= 1.5            # calibrated: errors as wide as claimed
    assert independent < 0.8 * whitened       # taken as independent: far too wide


def test_knowing_every_payoff_is_never_much_later_on_the_same_sessions():
    """
    Exact step payoffs against noisy ones (sd 20), on the same sessions seed for seed.

    The noise has a generator of its own, so both learners see the same trajectory.
    (Drawn from the trajectory's generator, the two learned different sessions, and
    exact payoffs looked slower on some seeds.) On every seed the exact learner is
    confident within 10% of the presentations of the noisy one, and sooner overall.
    """
    from bumper_mdp.bench.teaching import effort, models
    from bumper_mdp.mdp.direct import brute_force
    from bumper_mdp.mdp.teaching import teach
    noisy_total = exact_total = 0
    ms, _ = models(2, 2, 10)
    for seed, model in enumerate(ms):
        true = tuple(int(k) for k in brute_force(model.P, model.r).strategy)
        got = {}
        for noise in (20.0, 0.0):
            ps, learner = teach(model, 60, 30, np.random.default_rng(seed), 'random', seed,
                                'use', step_noise=noise, with_step_payoffs=True,
                                noise_rng=np.random.default_rng([seed, 1]))
            got[noise] = (effort(learner.beliefs, true) or 61, [p.states for p in ps])
        (noisy, states), (exact, same) = got[20.0], got[0.0]
        assert states == same  # one trajectory, whatever the noise
        assert exact <= max(1.1 * noisy, noisy + 1), (seed, exact, noisy)
        noisy_total, exact_total = noisy_total + noisy, exact_total + exact
    assert exact_total < noisy_total
