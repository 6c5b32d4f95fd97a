"""What the learner knows: posterior, confidence, intervals, hints; offline and in the nodes."""

import json

import numpy as np
import pytest

from bumper_mdp.app.cli import main as cli
from bumper_mdp.io.presentations import dumps
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.inverse import learn, OnlineEstimator
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.mdp.posterior import belief, belief_rng
from bumper_mdp.mdp.teaching import teach
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.messages import strategy_msg
from bumper_mdp.nodes.scripted_operator import ScriptedOperatorNode
from conftest import TABLE1


def test_belief_is_deterministic_and_survives_a_checkpoint(table1):
    est = learn(simulate(table1, 6, 30, np.random.default_rng(1)), 2, 2)
    a = belief(est, belief_rng(3, est))
    b = belief(OnlineEstimator.from_dict(json.loads(json.dumps(est.to_dict()))),
               belief_rng(3, est))
    assert a == b and a.strategy == (0, 1)
    assert 0.0 <= a.confidence <= 1.0 and a.interval[0] < 71.15 < a.interval[1]
    assert belief(est, belief_rng(4, est)) != a  # another seed, other samples


def test_confidence_grows_and_the_interval_narrows_with_teaching(table1):
    ps = simulate(table1, 30, 30, np.random.default_rng(2))
    early, late = (belief(e, belief_rng(0, e)) for e in
                   (learn(ps[:2], 2, 2), learn(ps, 2, 2)))
    assert late.confidence > early.confidence and late.confidence > 0.95
    assert late.interval[1] - late.interval[0] < early.interval[1] - early.interval[0]


def test_forgetting_widens_the_posterior(table1):
    ps = simulate(table1, 40, 30, np.random.default_rng(3))
    width = [np.subtract(*belief(e, belief_rng(0, e)).interval[::-1]) for e in
             (learn(ps, 2, 2), learn(ps, 2, 2, forgetting=0.8))]
    assert width[1] > 2 * width[0]


def test_confidence_is_calibrated_on_table1(table1):
    claims = []
    for seed in range(12):
        _, learner = teach(table1, 15, 30, np.random.default_rng(seed), 'random', seed)
        claims += [b.strategy == (0, 1) for b in learner.beliefs if b.confidence >= 0.95]
    assert len(claims) > 50 and np.mean(claims) >= 0.95


def test_hints_show_unseen_pairs_first_then_the_contenders(table1):
    p = simulate(table1, 1, 30, np.random.default_rng(4), strategies=[(0, 0)])
    est = learn(p, 2, 2)
    assert belief(est, belief_rng(0, est)).next_demonstration == (1, 1)  # never shown
    model = brute_force(table1.P, table1.r)
    _, learner = teach(table1, 12, 30, np.random.default_rng(5), 'hints', 5)
    assert learner.beliefs[-1].strategy == tuple(model.strategy)


def test_hints_teach_table1_no_slower_than_random(table1):
    from bumper_mdp.bench.teaching import effort, summary

    def median_effort(rule):
        out = []
        for seed in range(30):
            _, learner = teach(table1, 20, 30, np.random.default_rng(seed), rule, seed)
            out.append(effort(learner.beliefs, (0, 1)))
        return summary(out, 20)[0]
    assert median_effort('hints') <= median_effort('random')


def test_learn_json_and_trace_agree_with_the_hints_the_operator_followed(tmp_path, capsys):
    path = tmp_path / 'h.jsonl'
    assert cli(['simulate', str(TABLE1), '--presentations', '6', '--teach', 'hints',
                '--seed', '7', '--out', str(path)]) == 0
    capsys.readouterr()
    assert cli(['learn', '--model', str(TABLE1), str(path), '--trace', '--seed', '7',
                '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert 0.0 <= out['confidence'] <= 1.0 and len(out['mean_payoff_interval']) == 2
    assert all(k in (1, 2) for k in out['next_demonstration'])
    trace = out['trace']
    assert len(trace) == 6 and trace[-1]['confidence'] == out['confidence']
    shown = [json.loads(line)['decisions'] for line in path.read_text().splitlines()]
    names = ['back_turn_left', 'back_turn_right']
    for q in range(5):  # presentation q+2 demonstrated the hint after q+1
        hint = trace[q]['next_demonstration']
        first = json.loads(path.read_text().splitlines()[q + 1])
        for state, decision in zip(first['states'], shown[q + 1]):
            assert names.index(decision) + 1 == hint[['left_bumper', 'right_bumper']
                                                     .index(state)]


@pytest.mark.parametrize('exploration', ['none', 'thompson'])
def test_learner_node_publishes_belief_and_waits_for_confidence(make_node, table1,
                                                                exploration):
    learner = make_node(Learner, model_file=str(TABLE1), publish_when='confident',
                        confidence_threshold=0.999, publish_period=0.0,
                        exploration=exploration)
    ps = simulate(table1, 3, 30, np.random.default_rng(16))  # identifiable after 3
    for q, p in enumerate(ps):
        learner.take(json.loads(dumps(p, table1.states, table1.decisions,
                                      {'session': 's', 'index': q})))
    b = learner.core.belief
    assert learner.est.identifiable() and b is not None and b.confidence < 0.999
    assert learner.core.running is None  # identifiable, but not confident enough
    expected = belief(learner.est, belief_rng(0, learner.est))
    assert b == expected  # the same belief as bumper-mdp learn after 3
    from rclpy.parameter import Parameter
    assert learner.set_parameters([Parameter('confidence_threshold', value=0.0)])[0] \
        .successful
    learner.publish_if_dirty()
    assert learner.core.running is not None
    if exploration == 'none':
        assert learner.core.running == b.strategy


def test_scripted_operator_follows_the_hints(make_node):
    op = make_node(ScriptedOperatorNode, follow_hints=True, bumps_per_presentation=3)
    handler = next(s.callback.handler for s in op.subscriptions
                   if s.topic_name.endswith('next_demonstration'))
    handler(strategy_msg((1, 0)))
    for _ in range(3):
        op.choose(0)
    assert op.choose(0) == 1 and op.choose(1) == 0  # the new presentation shows the hint
    assert op.operator.current == (1, 0)
    with pytest.raises(Exception):
        handler(strategy_msg((5, 0)))


def test_the_paper_fit_beside_bounds_the_noise_long_before_the_transitions_can():
    from bumper_mdp.mdp.inverse import OnlineEstimator
    from bumper_mdp.mdp.model import random_model
    from bumper_mdp.mdp.operator import simulate
    from bumper_mdp.mdp.posterior import noise_variance, NOISE_PRIOR
    rng = np.random.default_rng(3)
    model = random_model(5, 4, rng)
    est = OnlineEstimator(5, 4)  # 100 unknowns: no informative innovation for ~100
    for p in simulate(model, 40, 30, rng):
        est.update(p)
    assert est.s2_count == 0 and est.bound.s2_count >= 3
    assert noise_variance(est) == pytest.approx(min(est.bound.s2, (NOISE_PRIOR * est.scale) ** 2))
    assert noise_variance(est) < 0.5 * (NOISE_PRIOR * est.scale) ** 2
    # the bound round-trips with the estimator, and a v2 checkpoint (none) still loads
    again = OnlineEstimator.from_dict(json.loads(json.dumps(est.to_dict())))
    assert again.bound.to_dict() == est.bound.to_dict()
    old = dict(est.to_dict(), format='bumper_mdp.estimator/2')
    del old['bound']
    assert OnlineEstimator.from_dict(old).bound is None


def test_a_tempered_sample_keeps_the_mean_and_scales_the_spread(table1):
    from bumper_mdp.mdp.posterior import sample
    est = learn(simulate(table1, 20, 30, np.random.default_rng(5)), 2, 2)
    full = sample(est, 4000, np.random.default_rng(0))
    half = sample(est, 4000, np.random.default_rng(1), scale=0.5)
    for a, b in zip(full, half):  # P, then r
        sd = a.std(axis=0)
        assert np.all(np.abs(b.mean(axis=0) - a.mean(axis=0)) <= 0.1 * sd + 1e-12)
        ratio = b.std(axis=0)[sd > 0] / sd[sd > 0]
        assert np.all((ratio > 0.4) & (ratio < 0.6)), ratio


def _room_like_sessions(seed, shown, n=30):
    """Presentations of a path payoff in a two-bumper world where (2,1) is best."""
    from bumper_mdp.io.presentations import Presentation
    P = np.array([[[0.9, 0.1], [0.8, 0.2]], [[0.2, 0.8], [0.1, 0.9]]])
    R = np.array([[[0.1, 0.4], [2.5, 1.5]], [[1.8, 2.6], [0.2, 0.3]]])
    rng = np.random.default_rng(seed)
    out = []
    for f in shown:
        s, d, v = [int(rng.integers(2))], [], 0.0
        for _ in range(n):
            k = f[s[-1]]
            j = int(rng.choice(2, p=P[k, s[-1]]))
            v += max(0.0, R[k, s[-1], j] + rng.normal(0, 0.3))
            d.append(k)
            s.append(j)
        out.append(Presentation(tuple(s), tuple(d), v, nonnegative=True))
    return out


def test_a_path_is_never_estimated_negative_and_the_point_lies_in_its_interval():
    """Four presentations for eight unknowns: the raw fit went negative in 22 of 30."""
    from bumper_mdp.mdp.inverse import OnlineEstimator
    from bumper_mdp.mdp.posterior import belief, belief_rng
    raw_negative = 0
    for seed in range(30):
        est = OnlineEstimator(2, 2)
        for p in _room_like_sessions(seed, [(1, 0), (0, 0), (1, 0), (0, 1)]):
            est.update(p)
        raw_negative += bool((est.rls.theta < 0).any())
        assert (est.R_hat >= 0).all() and (est.r_hat >= 0).all()
        b = belief(est, belief_rng(0, est))
        sol = est.solve()
        assert b.interval[0] <= sol.mean_payoff <= b.interval[1]
    assert raw_negative >= 10  # the case is real: the least-squares fit alone goes below 0


def test_a_score_may_be_estimated_negative():
    from bumper_mdp.io.presentations import Presentation
    from bumper_mdp.mdp.inverse import OnlineEstimator
    est = OnlineEstimator(2, 2)
    for p in _room_like_sessions(3, [(1, 0), (0, 0), (1, 0), (0, 1)]):
        est.update(Presentation(p.states, p.decisions, p.payoff - 40.0))  # a score
    assert not est.nonnegative and (est.R_hat < 0).any()


def test_a_negative_path_is_refused_by_name():
    from bumper_mdp.io.errors import InputError
    from bumper_mdp.io.presentations import presentation_from_obj
    obj = {'states': ['a', 'b'], 'decisions': ['x'], 'payoff': -0.5,
           'payoff_kind': 'useful_path'}
    with pytest.raises(InputError, match='payoff.*cannot be negative'):
        presentation_from_obj(obj, ('a', 'b'), ('x',))
    with pytest.raises(InputError, match='payoff_kind'):
        presentation_from_obj(dict(obj, payoff_kind='joy'), ('a', 'b'), ('x',))
    p = presentation_from_obj(dict(obj, payoff_kind='operator_score'), ('a', 'b'), ('x',))
    assert p.payoff == -0.5 and not p.nonnegative


def near_tie_model(table1):
    """Table 1 with the second decision's payoffs 0.3% above the first's, the same P."""
    from bumper_mdp.mdp.model import ControlledMarkovChain
    P = np.stack([table1.P[0], table1.P[0]])
    R = np.stack([table1.R[0], table1.R[0] * 1.003])
    return ControlledMarkovChain(table1.states, table1.decisions, P, R)


def test_near_ties_are_as_good_within_the_tolerance_and_named(table1):
    """Strategies within 0.3% of each other: a coin toss to be the best, sure to be near."""
    model = near_tie_model(table1)
    est = learn(simulate(model, 20, 30, np.random.default_rng(7)), 2, 2)
    b = belief(est, belief_rng(0, est))
    assert b.confidence < 0.9  # which of them is the best is not settled
    assert b.near_confidence >= 0.95 and b.near[b.strategy] == b.near_confidence
    assert len(b.ties) == 3 and b.strategy not in b.ties  # every other strategy ties
    strict = belief(est, belief_rng(0, est), tolerance=0.0)
    assert strict.near_confidence == strict.prob_optimal.get(strict.strategy, 0.0)
    # a clear optimum (Table 1, (1,2), 6% ahead of (2,2)) has no ties
    clear = learn(simulate(table1, 20, 30, np.random.default_rng(7)), 2, 2)
    c = belief(clear, belief_rng(0, clear))
    assert c.strategy == (0, 1) and c.ties == () and c.near_confidence >= 0.95
    assert c.prob_optimal == {(0, 1): 1.0}


def test_a_hint_shown_and_ruled_out_gives_way_to_a_contender():
    """The square room asked for (1,2) again after it was shown at 0.1 m per bump."""
    from types import SimpleNamespace
    from bumper_mdp.mdp.posterior import next_demonstration
    est = SimpleNamespace(m=2, K=2, visits=np.array([[5.0, 5.0], [1.0, 9.0]]))
    best = np.array([[0, 0]] * 60 + [[1, 1]] * 40)  # leader (1,1), challenger (2,2)
    plain = next_demonstration(est, best, (0, 0))
    assert plain == (1, 0)  # each state's less shown of its two contenders
    near = {(0, 0): 0.9, (1, 1): 0.5, (1, 0): 0.0, (0, 1): 0.01}
    assert next_demonstration(est, best, (0, 0), near) == (1, 1)
    assert next_demonstration(est, best, (0, 0), {**near, (1, 0): 0.2}) == (1, 0)
    # only the leader is left: teach the leader
    assert next_demonstration(est, best, (0, 0), {**near, (1, 1): 0.0}) == (0, 0)
    # never shown in full: asked for whatever the posterior says
    est.visits = np.array([[5.0, 5.0], [0.0, 9.0]])
    assert next_demonstration(est, best, (0, 0), near) == (1, 0)
