"""
The learner node in-process (``make_node``): sources, checkpoints and poison.

It keeps sources apart and drops only true repeats, its snapshot does not grow with
the history, a checkpoint of another world or a crafted one is refused by name, and
poison neither sticks nor kills it.
"""

import json
import math
import os
import re

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import dumps
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.nodes.learner import Learner
from conftest import NAMES, TABLE1


def take(learner, p, session, index, run=None):
    extra = {'session': session, 'index': index}
    if run:
        extra['run'] = run
    learner.take(json.loads(dumps(p, *NAMES, extra)))


def test_learner_keeps_sources_apart_and_drops_only_true_repeats(make_node, table1):
    ps = simulate(table1, 8, 30, np.random.default_rng(2))
    learner = make_node(Learner, model_file=str(TABLE1))
    take(learner, ps[0], 's', 0, run='a')
    take(learner, ps[1], 's', 0, run='b')  # a restarted recorder, elsewhere: new
    take(learner, ps[0], 's', 0, run='a')  # the backlog again: a repeat
    assert learner.est.presentations == 2 and learner.session.counts['repeats'] == 1
    take(learner, ps[2], 's', 10**15, run='a')  # a huge index hides nothing after it
    take(learner, ps[3], 's', 1, run='a')
    take(learner, ps[4], 's', 3, run='a')
    take(learner, ps[5], 's', 2, run='a')  # late, fills its gap
    assert learner.est.presentations == 6
    assert learner.session.counts['gaps'] == 1 and learner.session.counts['out_of_order'] == 3
    # the presentations still missing, not the events: 4 .. 10**15 - 1 of run a
    assert learner.session.missing == 10**15 - 4


def test_snapshot_size_does_not_grow_with_the_history(make_node, tmp_path, table1):
    ps = simulate(table1, 1200, 5, np.random.default_rng(3))
    sizes = []
    for n in (100, 1200):
        path = tmp_path / f'ckpt{n}.json'
        learner = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                            snapshot_every=10**6)
        for q, p in enumerate(ps[:n]):
            take(learner, p, 's', q)
        learner.core.save()
        sizes.append(path.stat().st_size)
        journal = tmp_path / f'ckpt{n}.journal.jsonl'
        assert learner.core.store.journal.offset == journal.stat().st_size
    assert abs(sizes[1] - sizes[0]) < 200, sizes  # the numbers' digits, not the history


def test_a_learner_never_resumes_the_checkpoint_of_another_world(make_node, tmp_path, table1):
    from bumper_mdp.io.errors import InputError
    ps = simulate(table1, 3, 5, np.random.default_rng(4))
    path = tmp_path / 'ckpt.json'
    first = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                      world='markov:paper_table1@12345678')
    for q, p in enumerate(ps):
        take(first, p, 's', q)
    first.destroy_node()  # saves, and gives the checkpoint up
    with pytest.raises(InputError) as refused:  # one line: which world, which learner
        make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                  world='room:l_shaped@abcdef01')
    assert "'markov:paper_table1@12345678'" in str(refused.value) and \
        "'room:l_shaped@abcdef01'" in str(refused.value)
    again = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                      world='markov:paper_table1@12345678')
    assert again.est.presentations == 3  # its own world's: resumed


def test_the_default_checkpoint_is_per_world_under_ros_home(make_node, tmp_path, monkeypatch):
    import yaml
    from conftest import ROOT
    monkeypatch.setenv('ROS_HOME', str(tmp_path / 'home'))
    shipped = yaml.safe_load((ROOT / 'config' / 'bumper_mdp.yaml').read_text())
    value = shipped['/**/learner']['ros__parameters']['checkpoint']
    paths = {w: make_node(Learner, model_file=str(TABLE1), checkpoint=value,
                          world=w).core.settings.checkpoint
             for w in ('room:square@1', 'markov:t@2')}
    assert len(set(paths.values())) == 2
    for path in paths.values():
        assert path.startswith(str(tmp_path / 'home' / 'bumper_mdp') + os.sep)


def test_one_learner_learns_one_payoff_kind_its_own(make_node, table1, tmp_path):
    """One message of another kind locked a learner; a kind-less negative path was learned."""
    from bumper_mdp.io.errors import InputError
    ps = simulate(table1, 4, 5, np.random.default_rng(5))

    def obj(p, q, **extra):
        return json.loads(dumps(p, *NAMES, dict({'session': 's', 'index': q}, **extra)))
    path = tmp_path / 'ckpt.json'
    learner = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    # a plausible score first: refused, and it decides nothing
    with pytest.raises(InputError, match="payoff_kind: this learner learns useful_path"):
        learner.take(obj(ps[0], 0, payoff_kind='operator_score'))
    learner.take(obj(ps[1], 1, payoff_kind='useful_path'))
    learner.take(obj(ps[2], 2))  # says no kind: taken as the learner's
    assert learner.est.presentations == 2 and learner.est.payoff_kind == 'useful_path'
    # a kind-less presentation is checked as the learner's kind: a path is never < 0
    negative = obj(ps[3], 3)
    negative['payoff'] = -abs(negative['payoff'])
    negative.pop('step_payoffs', None)
    with pytest.raises(InputError, match='cannot be negative'):
        learner.take(negative)
    assert learner.est.presentations == 2
    learner.destroy_node()
    # a learner of scores refuses that checkpoint, and learns scores
    with pytest.raises(InputError, match="learned 'useful_path' payoffs"):
        make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                  payoff='operator_score')
    scores = make_node(Learner, model_file=str(TABLE1), payoff='operator_score')
    scores.take(obj(ps[0], 0, payoff_kind='operator_score'))
    with pytest.raises(InputError, match='payoff_kind'):
        scores.take(obj(ps[1], 1, payoff_kind='useful_path'))
    assert scores.est.presentations == 1


def test_two_learners_never_share_a_checkpoint(make_node, tmp_path, table1):
    from bumper_mdp.io.errors import InputError
    path = tmp_path / 'ckpt.json'
    first = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    with pytest.raises(InputError, match=f'in use by a learner, pid {os.getpid()}'):
        make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    for q, p in enumerate(simulate(table1, 2, 5, np.random.default_rng(6))):
        take(first, p, 's', q)
    first.destroy_node()  # stopping gives it up
    again = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    assert again.est.presentations == 2


def test_a_lone_surrogate_in_a_name_is_learned_and_logged_escaped(make_node, table1):
    """The gap warning made rclpy's logging raise: journaled, but not learned."""
    ps = simulate(table1, 2, 5, np.random.default_rng(7))
    learner = make_node(Learner, model_file=str(TABLE1))
    for index, p in ((0, ps[0]), (5, ps[1])):  # the second one skips ahead: a gap, logged
        line = dumps(p, *NAMES, {'session': 'ab\ud800', 'index': index})
        learner.take(json.loads(line))
    assert learner.est.presentations == 2 and learner.session.counts['gaps'] == 1


def test_max_message_bytes_counts_bytes_not_characters(make_node):
    from std_msgs.msg import String
    from bumper_mdp.io.errors import InputError
    learner = make_node(Learner, model_file=str(TABLE1), max_message_bytes=1000)
    emoji = '{"states": ["' + '\U0001F600' * 300 + '"]}'  # 316 characters, 1216 bytes
    with pytest.raises(InputError, match='1216 bytes'):
        learner.on_presentation(String(data=emoji))
    with pytest.raises(InputError, match='decisions: missing'):  # 316 bytes: read
        learner.on_presentation(String(data=emoji.replace('\U0001F600', 'x')))


def crafted(data, change):
    """Return a deep copy of a snapshot with ``change`` applied."""
    import copy
    out = copy.deepcopy(data)
    change(out)
    return out


CRAFTED = {
    'm=3 for an m=2 model': (lambda d: d['estimator'].update(m=3), 'estimator.m'),
    'm=100000': (lambda d: d['estimator'].update(m=100_000), 'estimator.m'),
    'NaN noise.scale': (lambda d: d['estimator']['noise'].update(scale=math.nan),
                        'noise.scale'),
    'NaN rls.max_variance': (lambda d: d['estimator']['rls'].update(max_variance=math.nan),
                             'max_variance'),
    'step_mean 1e308': (lambda d: d['estimator']['noise'].update(step_mean=1e308),
                        'noise.step_mean'),
    'journal_offset -5': (lambda d: d.update(journal_offset=-5), 'journal_offset'),
    'seen [[0, 2**53]]': (lambda d: d['seen'].update(s=[[0, 2**53]]), 'checkpoint: seen'),
}


@pytest.mark.parametrize('name', list(CRAFTED))
def test_a_crafted_snapshot_is_one_line_naming_its_field(make_node, tmp_path, table1, name):
    from bumper_mdp.io.errors import InputError
    path = tmp_path / 'ckpt.json'
    first = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    for q, p in enumerate(simulate(table1, 3, 5, np.random.default_rng(8))):
        take(first, p, 's', q)
    first.destroy_node()
    change, field = CRAFTED[name]
    path.write_text(json.dumps(crafted(json.loads(path.read_text()), change)))
    with pytest.raises(InputError, match=re.escape(field)) as refused:
        make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    assert '\n' not in str(refused.value)


def test_a_deeply_nested_snapshot_is_refused(make_node, tmp_path):
    from bumper_mdp.io.errors import InputError
    path = tmp_path / 'ckpt.json'
    path.write_text('[' * 100_000 + ']' * 100_000)
    with pytest.raises(InputError, match='nested too deeply'):
        make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))


def test_poison_neither_sticks_nor_kills_the_learner_or_its_restart(make_node, tmp_path, table1):
    """+-1e300 after 60 valid ones raised OverflowError for every later one, and on restart."""
    ps = simulate(table1, 80, 30, np.random.default_rng(9))
    path = tmp_path / 'ckpt.json'
    learner = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    clean = make_node(Learner, model_file=str(TABLE1))
    for q, p in enumerate(ps[:60]):
        take(learner, p, 's', q)
        take(clean, p, 's', q)
    for n, v in enumerate((1e300, -1e300, 1e300, 1e12, 1.7e308)):
        bad = json.loads(dumps(ps[0], *NAMES, {'session': 'poison', 'index': n}))
        bad['payoff'] = v
        with pytest.raises(InputError, match='payoff'):
            learner.take(bad)
    for q, p in enumerate(ps[60:], 60):
        take(learner, p, 's', q)
        take(clean, p, 's', q)
    assert learner.est.presentations == clean.est.presentations == 80
    assert np.allclose(learner.est.r_hat, clean.est.r_hat, rtol=0.01)
    learner.destroy_node()
    again = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    assert again.est.presentations == 80
    assert np.allclose(again.est.r_hat, clean.est.r_hat, rtol=0.01)


def test_the_acknowledgement_names_the_recent_sources_not_every_one(make_node, table1):
    """At 5,000 sources every publication of learned_presentations was 204 kB."""
    from bumper_mdp.robot.learning import ACK_SOURCES
    learner = make_node(Learner, model_file=str(TABLE1))
    p = simulate(table1, 1, 5, np.random.default_rng(2))[0]
    for n in range(ACK_SOURCES + 50):
        learner.take(json.loads(dumps(p, *NAMES, {'session': f's{n}', 'index': 0})))
    acks = learner.core.acknowledgements()
    assert len(acks) == ACK_SOURCES and f's{ACK_SOURCES + 49}' in acks and 's0' not in acks
    assert len(json.dumps(acks)) < 30_000
    learner.take(json.loads(dumps(p, *NAMES, {'session': 's0', 'index': 1})))
    assert learner.core.acknowledgements()['s0'] == {'taken': 2, 'last': 1, 'missing': 0}
