"""Reaction discovery: the reaction space, the learner's proposals, and their record."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from rclpy.parameter import Parameter

from bumper_mdp.app.cli import main as cli
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import dumps, Presentation, presentation_from_obj
from bumper_mdp.mdp.model import load_model, model_from_dict
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.messages import reactions_msg
from bumper_mdp.nodes.policy_executor import PolicyExecutor
from bumper_mdp.robot.discovery import AngleFamily, Discovery, ReactionSpace
from bumper_mdp.robot.reactions import reaction_name
from bumper_mdp.robot.recording import PresentationCutter
from test_recording import Drive

STATES = ('left_bumper', 'right_bumper')
DECISIONS = ('back_turn_left', 'back_turn_right')
DEG = math.pi / 180


def test_the_reaction_space_from_a_range_or_a_list():
    space = ReactionSpace.from_range(45 * DEG, math.pi, 45 * DEG)
    assert [round(a / DEG) for a in space.angles] == [-135, -90, -45, 45, 90, 135, 180]
    assert space.nearest(-170 * DEG) == space.angles.index(math.pi)  # on the circle
    assert len(ReactionSpace.from_list([math.pi, -math.pi, 1.0])) == 2
    assert reaction_name(-math.pi) == 'turn_180' and reaction_name(2.356) == 'turn_+135'
    for args, field in (((1.0, 0.5, 0.1), 'reaction_range'),
                        ((0.5, 4.0, 0.1), 'reaction_range'),
                        ((0.5, 3.0, 0.0), 'reaction_resolution'),
                        ((math.nan, 3.0, 0.1), 'reaction_range[0]')):
        with pytest.raises(InputError, match=field.replace('[', r'\[')):
            ReactionSpace.from_range(*args)
    with pytest.raises(InputError, match=r'reaction_angles\[1\]'):
        ReactionSpace.from_list([1.0, 7.0])


def world(rng, state, angle):
    """Return a step of a synthetic room: turning away pays, most at 135 degrees."""
    away = -angle if state == 0 else angle
    mean = 0.2 + 2.0 * max(0.0, math.cos(away - 135 * DEG))
    return max(0.0, mean + rng.normal(0.0, 0.5)), int(rng.integers(2))


def teach_and_discover(share, presentations=40, bumps=8, seed=1):
    """Show +-90 for 4 presentations, then run what discovery chooses; return both."""
    rng = np.random.default_rng(seed)
    d = Discovery(2, ReactionSpace.from_range(45 * DEG, math.pi, 15 * DEG), share)
    state, runs = 0, []
    for q in range(presentations):
        trial = None
        if q < 4:
            angles = [(math.pi / 2, -math.pi / 2), (-math.pi / 2, math.pi / 2)][q % 2]
        else:
            f, trial = d.choose(rng, bumps)
            angles = d.angles(f)
        states, turns, steps = [state], [], []
        for _ in range(bumps):
            y, state = world(rng, state, angles[state])
            turns.append(angles[states[-1]])
            steps.append(y)
            states.append(state)
        d.learn(states, turns, steps, trial)
        runs.append(angles)
    return d, runs


def test_discovery_finds_a_reaction_better_than_both_it_was_shown():
    d, runs = teach_and_discover(0.2)
    best = d.angles(d.incumbent())
    assert abs(best[0] - (-135 * DEG)) <= 15.1 * DEG and abs(best[1] - 135 * DEG) <= 15.1 * DEG
    assert d.value(d.incumbent()) > 1.5  # the shown +-90 make at most 0.2 + 2 cos 45 = 1.61
    assert d.trial_bumps <= 0.2 * d.bumps + 8  # the budget, give or take a presentation
    tried = {a for f in runs[4:] for a in f}
    assert len(tried) > 2  # it tried reactions it was never shown


def test_no_trial_budget_runs_only_what_was_seen():
    d, runs = teach_and_discover(0.0)
    assert d.trial_bumps == 0
    assert {a for f in runs for a in f} <= {math.pi / 2, -math.pi / 2}


def test_a_bad_step_changes_nothing_and_a_snapshot_fits_only_its_space():
    d, _ = teach_and_discover(0.2, presentations=6)
    before = json.dumps(d.to_dict())
    with pytest.raises(InputError, match=r'turns\[1\]'):
        d.learn([0, 1, 0], [1.0, math.nan], [1.0, 1.0])
    with pytest.raises(InputError, match=r'step_payoffs\[0\]'):
        d.learn([0, 1, 0], [1.0, 1.0], [math.inf, 1.0])
    assert json.dumps(d.to_dict()) == before
    again = Discovery(2, d.space).load(json.loads(before))
    assert again.incumbent() == d.incumbent() and again.bumps == d.bumps
    with pytest.raises(InputError, match='discovery.angles'):
        Discovery(2, ReactionSpace.from_range(DEG * 90, math.pi, DEG * 45)).load(d.to_dict())


def test_a_presentation_carries_the_turns_driven():
    p = Presentation((0, 1, 0), (0, 1), 3.0, turns=(2.9, -1.2))
    obj = json.loads(dumps(p, STATES, DECISIONS))
    assert obj['turns'] == [2.9, -1.2]
    assert presentation_from_obj(obj, STATES, DECISIONS) == p
    for turns, field in (([2.9], 'turns'), ([2.9, 'x'], r'turns\[1\]'),
                         ([2.9, 4.0], r'turns\[1\]')):
        with pytest.raises(InputError, match=field):
            presentation_from_obj(dict(obj, turns=turns), STATES, DECISIONS)


@pytest.mark.parametrize('discover', [False, True])
def test_the_recorder_records_a_turn_around_only_when_discovering(discover):
    c = PresentationCutter(STATES, DECISIONS, (math.pi / 2, -math.pi / 2), 2,
                           discover=discover)
    d = Drive(c)
    d.forward(1.0)
    d.bump('left_bumper')
    d.leg('right_bumper', angle=3.1)  # nearly around: as near +90 as -90
    d.leg('left_bumper', angle=-2.2)
    d.react(1.5)
    d.forward(0.5)
    if not discover:  # no decision: dropped, the next bump starts a presentation anew
        assert not c.finished and c.current.states[0] == 1
        assert c.current.decisions == [1, 0]
        return
    (done,) = c.finished
    assert done.presentation.turns == pytest.approx((3.1, -2.2))
    assert done.presentation.decisions == (0, 1)  # the nearest named decisions


def test_the_executor_runs_reactions_within_its_limits_and_keeps_the_last_good(make_node):
    ex = make_node(PolicyExecutor, turn_limits=[-2.5, 2.5], reaction_control='timed')
    handler = next(s.callback.handler for s in ex.subscriptions
                   if s.topic_name.endswith('/reaction_strategy'))
    published = []
    ex.reactions_pub.publish = lambda m: published.append(list(m.data))
    handler(reactions_msg([-2.4, 2.0]))
    assert ex.reactions == (-2.4, 2.0) and ex.strategy == (1, 0)  # nearest decisions
    assert published[-1] == [-2.4, 2.0]
    ex.start_manoeuvre(0, ex.choose(0))
    assert ex.active.manoeuvre.segments[-1][1] < 0  # turning right, by 2.4 rad
    assert ex.active.manoeuvre.duration == pytest.approx(0.5 + 2.4 / 2.0)
    for bad in ([3.0, 1.0], [math.nan, 1.0], [1.0]):
        with pytest.raises(InputError):
            handler(reactions_msg(bad))
    assert ex.reactions == (-2.4, 2.0)
    handler(reactions_msg([1.8, -1.8]))  # mid-manoeuvre: waits for its end
    assert ex.reactions == (-2.4, 2.0) and ex.pending[1] == (1.8, -1.8)
    ex.cut_manoeuvre()
    assert ex.reactions == (1.8, -1.8)


def test_the_discovering_learner_publishes_reactions_from_turns(make_node):
    learner = make_node(Learner, discover=True, publish_period=0.0, max_trial_share=0.0)
    sent = []
    learner.reaction_pub.publish = lambda m: sent.append(list(m.data))
    obj = {'states': ['left_bumper', 'right_bumper', 'left_bumper'],
           'decisions': ['back_turn_right', 'back_turn_left'], 'payoff': 3.0,
           'step_payoffs': [1.0, 2.0], 'turns': [-2.4, 2.4], 'session': 's', 'index': 0,
           'payoff_kind': 'useful_path'}
    learner.take(obj)
    learner.publish_all()
    # the candidates nearest to the turns driven: -135 and +135 degrees (15 apart)
    assert sent[-1] == pytest.approx([-135 * DEG, 135 * DEG])
    assert learner.discovery.bumps == 2
    learner.take(dict(obj, index=1, turns=None))  # no turns: nothing for discovery
    assert learner.discovery.bumps == 2 and learner.est.presentations == 2
    # max_trial_share is writable: it reaches discovery at once, and survives a reset
    assert learner.discovery.max_trial_share == 0.0
    assert learner.set_parameters([Parameter('max_trial_share', value=0.3)])[0].successful
    assert learner.discovery.max_trial_share == 0.3 and learner.core.trial_share == 0.3
    learner.core.forget()
    assert learner.discovery.bumps == 0 and learner.discovery.max_trial_share == 0.3


FAMILY = Path(__file__).resolve().parents[1] / 'config' / 'reaction_family.yaml'


def test_a_model_family_over_the_angle_interpolates_on_the_circle():
    model = load_model(FAMILY)
    family = AngleFamily(model)
    for k, a in enumerate(model.turn_angles):  # at each decision's turn: its own rows
        for i in range(model.m):
            P, R = family.at(a, i)
            assert P == pytest.approx(model.P[k, i]) and R == pytest.approx(model.R[k, i])
    # -135 degrees: halfway between turning around (180 = -180) and -90
    P, R = family.at(-135 * DEG, 0)
    assert R == pytest.approx((model.R[2, 0] + model.R[1, 0]) / 2)
    assert P.sum() == pytest.approx(1.0)
    with pytest.raises(InputError, match=r'turn_angles\[1\]'):
        model_from_dict(dict(model.to_dict(), turn_angles=[1.0, 9.0, 3.0, 0.5, -0.5]))
    with pytest.raises(InputError, match='turn_angles'):
        AngleFamily(load_model(FAMILY.parent / 'paper_table1.yaml'))


def test_closed_loop_discover_surpasses_the_shown_reactions(capsys):
    assert cli(['closed-loop', str(FAMILY), '--discover', '--presentations', '40',
                '--steps', '8', '--step-noise', '0.5', '--seed', '3', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['oracle'] == ['turn_180', 'turn_180']
    assert out['last_ten_mean_payoff'] >= 0.9 * out['oracle_mean_payoff']
    assert out['last_ten_mean_payoff'] >= 1.25 * out['shown_mean_payoff']
    assert out['trial_share'] <= 0.2 + 8 / 320
    assert out['reactions'][0] != out['reactions'][-1]
    assert cli(['closed-loop', str(FAMILY), '--discover', '--max-trial-share', '0',
                '--presentations', '20', '--seed', '3', '--json']) == 0
    still = json.loads(capsys.readouterr().out)
    assert still['trial_share'] == 0.0
    assert {r for f in still['reactions'] for r in f} <= {'turn_+90', 'turn_-90'}


def test_the_report_of_a_discovering_demo_draws_the_reactions_run(tmp_path):
    from bumper_mdp.app.report import draw
    table1 = FAMILY.parent / 'paper_table1.yaml'
    rng = np.random.default_rng(0)
    lines = []
    for q in range(6):
        turns = [float(a) for a in rng.choice([1.57, -1.57, 2.36, 3.14], 4)]
        lines.append({'states': ['left_bumper', 'right_bumper'] * 2 + ['left_bumper'],
                      'decisions': ['back_turn_left', 'back_turn_right'] * 2,
                      'payoff': 4.0, 'step_payoffs': [1.0] * 4, 'turns': turns,
                      'session': 'demo', 'index': q, 't_start': 10.0 * q,
                      't_end': 10.0 * q + 9.0})
    (tmp_path / 'demo.jsonl').write_text(''.join(json.dumps(o) + '\n' for o in lines))
    (tmp_path / 'summary.json').write_text(json.dumps({
        'world': 'markov', 'model_file': str(table1), 'switch_time': 25.0,
        'confidence_threshold': 0.95, 'discover': True, 'operator_mean_payoff': 1.0,
        'policy_mean_payoff': 1.0}))
    png = draw(tmp_path)
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b'\x89PNG'


def test_the_learner_keeps_what_discovery_learned_across_a_restart(make_node, tmp_path):
    checkpoint = str(tmp_path / 'learner.json')
    listed = [-math.pi / 2, math.pi / 2, 2.0, math.pi]
    first = make_node(Learner, discover=True, checkpoint=checkpoint, reaction_angles=listed)
    assert first.discovery.space.angles == tuple(sorted(listed))
    obj = {'states': ['left_bumper', 'right_bumper', 'left_bumper'],
           'decisions': ['back_turn_right', 'back_turn_left'], 'payoff': 3.0,
           'step_payoffs': [1.0, 2.0], 'turns': [-1.6, 2.1], 'session': 's', 'index': 0,
           'payoff_kind': 'useful_path'}
    first.take(obj)
    first.take(dict(obj, index=1))
    learned = first.discovery.to_dict()
    first.destroy_node()  # writes its snapshot
    again = make_node(Learner, discover=True, checkpoint=checkpoint, reaction_angles=listed)
    assert again.discovery.to_dict() == learned and again.discovery.bumps == 4
    again.destroy_node()
    with pytest.raises(InputError, match='discovery.angles'):  # another space: refused
        make_node(Learner, discover=True, checkpoint=checkpoint)


def test_discovery_learns_only_what_the_learner_learned_inside_its_space(make_node):
    """A held-back 9e5 m per step at +-45 degrees, and turns of 3 degrees, were learned."""
    learner = make_node(Learner, discover=True, publish_period=0.0, max_trial_share=0.0)
    rng = np.random.default_rng(2)

    def presentation(q, turn, per_step):
        states = [int(s) for s in rng.integers(2, size=9)]
        steps = [float(per_step + rng.normal(0, 0.2)) for _ in range(8)]
        return {'states': [STATES[s] for s in states],
                'decisions': [DECISIONS[0] if s == 0 else DECISIONS[1] for s in states[:-1]],
                'turns': [turn if s == 0 else -turn for s in states[:-1]],
                'payoff': math.fsum(steps), 'step_payoffs': steps, 'session': 's',
                'index': q, 'payoff_kind': 'useful_path'}
    for q in range(20):
        learner.take(presentation(q, math.pi / 2, 1.5))
    bumps, running = learner.discovery.bumps, learner.core.choose_reactions()
    out = learner.take(presentation(20, math.pi / 4, 9e5))
    assert out.kind == 'held'  # the gate held it back: so does discovery
    assert learner.discovery.bumps == bumps and learner.core.choose_reactions() == running
    out = learner.take(presentation(21, 0.05, 1.5))  # 3 degrees: no turn of 45..180
    assert out.kind == 'learned' and learner.est.presentations == 21
    assert learner.discovery.bumps == bumps and learner.discovery.outside == 8
    assert learner.core.diagnostics(0)['reaction_turns_outside'] == 8
    space = learner.discovery.space
    assert space.candidate(math.radians(47)) == space.nearest(math.pi / 4)  # 2 deg off
    assert space.candidate(math.radians(37)) is None  # 8 deg below its 45 deg end


def test_a_confident_record_of_whole_presentations_overrules_the_chain():
    """A chain that misjudges a whole strategy gives way to what driving it made."""
    rng = np.random.default_rng(3)
    d = Discovery(2, ReactionSpace.from_list([-math.pi / 2, math.pi / 2]), 0.2)
    right, left = 0, 1  # candidates: -90 (turn right), +90 (turn left)
    for _ in range(40):  # the chain: turning left pays 1.0 everywhere, right 0.8
        for i in range(2):
            d.learn_step(i, math.pi / 2, 1.0 + rng.normal(0, 0.1), int(rng.integers(2)))
            d.learn_step(i, -math.pi / 2, 0.8 + rng.normal(0, 0.1), int(rng.integers(2)))
    assert d.incumbent() == (left, left)
    ran = (right, right)
    states, turns = [0, 1, 0, 1], [-math.pi / 2] * 3
    # a presentation in which one turn was not the strategy's is no record of it
    d.learn(states, [-math.pi / 2, math.pi / 2, -math.pi / 2], [1.6] * 3, strategy=ran)
    assert ran not in d.records
    d.learn(states, turns, [1.5, 1.6, 1.4], strategy=ran)
    first = d.confirmed_value(ran)
    assert d.value(ran) < first < 1.5  # the prediction moved towards the record
    for y in (1.45, 1.55, 1.5, 1.52):
        d.learn(states, turns, [y] * 3, strategy=ran)
    assert d.confirmed_value(ran) > first and d.incumbent() == ran
    # the records are kept in a snapshot, and a bad one is refused by name
    again = Discovery(2, d.space).load(json.loads(json.dumps(d.to_dict())))
    assert again.records == d.records and again.incumbent() == ran
    bad = d.to_dict()
    bad['records'][0][0] = [0, 7]
    with pytest.raises(InputError, match=r'discovery.records\[0\]'):
        Discovery(2, d.space).load(bad)
    with pytest.raises(InputError, match='strategy'):
        d.learn(states, turns, [1.0] * 3, strategy=(0,))


def test_the_contexts_of_a_zone_share_what_they_learn_as_far_as_the_data_say():
    """A context seen only at one turn starts from what its zone's other context knows."""
    rng = np.random.default_rng(5)
    space = ReactionSpace.from_range(45 * DEG, math.pi, 45 * DEG)

    def learned(zones, alike):
        d = Discovery(2, space, zones=zones)
        for _ in range(30):  # state 0 (zone 0, context 0): every turn; best at +135
            for a in space.angles:
                d.learn_step(0, a, 1.0 + math.cos(a - 135 * DEG) + rng.normal(0, 0.1), 0)
        for _ in range(30):  # state 1 (zone 0, context 1): one turn only
            y = 1.0 + math.cos(alike(-90 * DEG)) + rng.normal(0, 0.1)
            d.learn_step(1, -90 * DEG, y, 1)
        return d.posterior(1)
    best = space.angles.index(135 * DEG)
    apart = learned(None, lambda a: a - 135 * DEG)
    shared = learned((0, 0), lambda a: a - 135 * DEG)
    # alone, state 1 knows nothing of +135 (flat); sharing, it expects it best
    seen = space.angles.index(-90 * DEG)
    assert apart.mean[best] == pytest.approx(apart.mean[seen], abs=1e-6)
    assert int(np.argmax(shared.mean)) == best
    assert shared.mean[best] > shared.mean[seen] + 1.0
    # a context unlike its zone's other: what they share is what the data allow
    unlike = learned((0, 0), lambda a: a + 45 * DEG)  # best at -45 there
    assert unlike.mean[space.angles.index(-90 * DEG)] == pytest.approx(
        1.0 + math.cos(-45 * DEG), abs=0.1)
    with pytest.raises(InputError, match='zones'):
        Discovery(2, space, zones=(0,))


def test_a_zone_and_its_mirror_image_share_a_turn_as_its_opposite():
    """Learned at the left bumper: turning right by 135 pays; at the right one, left by 135."""
    rng = np.random.default_rng(2)
    space = ReactionSpace.from_range(45 * DEG, math.pi, 45 * DEG)
    d = Discovery(2, space, zones=(0, 1), mirrors=(1, 0))
    for _ in range(20):
        for a in space.angles:  # the left bumper, every turn
            d.learn_step(0, a, 1.0 + math.cos(a + 135 * DEG) + rng.normal(0, 0.1), 0)
        d.learn_step(1, -90 * DEG, 1.0 + math.cos(-90 * DEG - 135 * DEG) + rng.normal(0, 0.1), 1)
    right = d.posterior(1)
    assert space.angles[int(np.argmax(right.mean))] == pytest.approx(135 * DEG)
    alone = Discovery(2, space, zones=(0, 1))
    alone.load(d.to_dict())
    assert np.ptp(alone.posterior(1).mean) < 1e-6  # apart, it knows one turn only
    with pytest.raises(InputError, match='mirrors'):
        Discovery(2, space, zones=(0, 0), mirrors=(1, 0))  # an image is another zone's
