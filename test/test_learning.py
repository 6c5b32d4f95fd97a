"""The learner without ROS (``robot.learning``): what it learns, keeps, holds back and says."""

import json

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import dumps, Presentation
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.robot.discovery import ReactionSpace
from bumper_mdp.robot.learning import LearnerSettings, OnlineLearner
from conftest import Said


def learner(table1, **settings):
    log = Said()
    return OnlineLearner(LearnerSettings(table1.states, table1.decisions, **settings), log), log


def obj(p, table1, index, session='s'):
    return json.loads(dumps(p, table1.states, table1.decisions,
                            {'session': session, 'index': index}))


def test_what_holds_the_strategy_back_is_named_and_follows_the_settings(table1):
    core, _ = learner(table1)
    assert core.held_back() == 'nothing learned yet'
    core.take(obj(Presentation((0, 1, 0, 1), (1, 0, 0), 120.0), table1, 0))  # never 2 in 2
    core.choices.exploration = 'none'
    assert core.held_back() == 'no identifiable strategy yet'
    core.choices.require_identifiable = False
    assert core.held_back() is None
    core.choices.publish_when, core.choices.confidence_threshold = 'confident', 1.0
    core.update_belief()
    assert core.held_back() == 'not confident enough yet'
    core.choices.exploration = 'thompson'  # exploring, need not be identifiable: confidence still
    assert core.held_back() == 'not confident enough yet'


def test_a_checkpoint_brings_back_what_was_learned_and_the_journal_after_it(table1, tmp_path):
    ps = simulate(table1, 6, 20, np.random.default_rng(2))
    checkpoint = str(tmp_path / 'c.json')
    first, _ = learner(table1, checkpoint=checkpoint, snapshot_every=4)
    first.recover([])
    for q, p in enumerate(ps):
        first.take(obj(p, table1, q))
    # a snapshot after 4, the journal holds all 6; a crash now loses nothing
    learned = first.session.to_dict()
    first.release()
    again, said = learner(table1, checkpoint=checkpoint)
    again.recover([])
    assert again.session.to_dict() == learned
    assert any('2 journal lines after it: 6 presentations' in m for _, m in said.lines)
    assert again.take(obj(ps[0], table1, 0)).kind == 'repeat'  # the seen indices came too
    again.close()
    first.save()  # the snapshot now names no world: resumed by any; one naming another:
    data = json.loads(open(checkpoint).read())
    open(checkpoint, 'w').write(json.dumps(dict(data, world='markov:t@1')))
    with pytest.raises(InputError, match="learned world 'markov:t@1'"):
        learner(table1, checkpoint=checkpoint, world='room:square@1')[0].recover([])


def test_a_refused_snapshot_leaves_the_checkpoint_free(table1, tmp_path):
    checkpoint = tmp_path / 'c.json'
    checkpoint.write_text('{"format": "bumper_mdp.learner/2", "states": ["x"]}')
    core, _ = learner(table1, checkpoint=str(checkpoint))
    with pytest.raises(InputError, match='other states'):
        core.recover([])
    assert core.store.lock is None
    checkpoint.unlink()
    free, _ = learner(table1, checkpoint=str(checkpoint))
    free.recover([])  # would raise if the first had kept the lock
    free.close()


def test_gaps_and_repeats_are_said_and_a_malformed_one_changes_nothing(table1):
    core, said = learner(table1)
    p = Presentation((0, 1, 0), (1, 0), 80.0)
    assert core.take(obj(p, table1, 0)).kind == 'learned'
    assert core.take(obj(p, table1, 0)).kind == 'repeat'
    assert core.take(obj(p, table1, 3)).skipped == 2
    before = json.dumps(core.session.to_dict())
    with pytest.raises(InputError, match='step_payoffs'):  # does not add up to 80
        core.take(dict(obj(p, table1, 4), step_payoffs=[1.0, 2.0]))
    assert json.dumps(core.session.to_dict()) == before
    assert said.lines == [('info', 'repeat dropped: s index 0'),
                          ('warn', 'gap: s skipped 2 presentations before index 3')]


def test_the_same_presentations_give_the_same_choices(table1):
    ps = simulate(table1, 10, 30, np.random.default_rng(5))
    runs = []
    for _ in range(2):
        core, _ = learner(table1, seed=3)
        chosen = []
        for q, p in enumerate(ps):
            core.take(obj(p, table1, q))
            core.solve()
            chosen.append((core.to_run(core.best()), core.update_belief().confidence))
        runs.append(chosen)
    assert runs[0] == runs[1]
    assert len({s for s, _ in runs[0]}) > 1  # Thompson sampling did explore


def test_diagnostics_say_what_discovery_tried(table1):
    space = ReactionSpace.from_list([-1.57, 1.57, 3.14159])
    core, _ = learner(table1, space=space)
    p = Presentation((0, 1, 0), (1, 0), 3.0, step_payoffs=(1.0, 2.0), turns=(-1.6, 1.5))
    core.take(obj(p, table1, 0))
    assert core.reactions_to_publish() is not None  # what the node publishes, noted
    values = core.diagnostics(0)
    assert values['reaction_steps'] == 2 and values['presentations'] == 1
    assert 'turn_-90 1 steps' in values['reactions_tried[left_bumper]']
    assert 'reactions_running' in values and 'running' not in values


def test_an_update_gives_what_is_new_to_publish_once(table1):
    from bumper_mdp.mdp.model import describe_strategy
    core, log = learner(table1)
    core.choices.exploration = 'none'
    ps = simulate(table1, 3, 30, np.random.default_rng(16))
    core.take(obj(ps[0], table1, 0))
    held = core.update()  # not identifiable yet: the optimum is new, nothing runs
    assert held.best == core.published_best is not None
    assert held.strategy is None and core.running is None
    for q in (1, 2):
        core.take(obj(ps[q], table1, q))
    assert core.est.identifiable()
    first = core.update()
    assert first.belief is not None
    assert first.strategy == core.running == core.published_best  # the optimum, running
    said = describe_strategy(core.running, table1.states, table1.decisions)
    assert ('info', f'strategy {said} after 3 presentations') in log.lines
    again = core.update()  # nothing new learned
    assert again.belief is not None  # the belief is given after every update
    assert again.best is None and again.strategy is None  # the same: not again
    assert core.update(force=True).strategy == core.running  # unless asked for
    # held back, nothing is run, however it is asked
    core.choices.publish_when, core.choices.confidence_threshold = 'confident', 1.0
    core.running = None
    assert core.update(force=True).strategy is None and core.running is None
    core.forget()
    assert (core.running, core.published_best) == (None, None)
