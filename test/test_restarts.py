"""
Restarts lose nothing.

A recorder restarted on its session goes on, a learner takes a restarted recorder's
presentations, and the learner's persistence does not grow with the history. Real
nodes built in-process (``make_node``).
"""

import json

import numpy as np

from bumper_mdp.core.operator import simulate
from bumper_mdp.core.presentations import dumps
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.teleop_recorder import TeleopRecorder
from conftest import TABLE1

NAMES = (('left_bumper', 'right_bumper'), ('back_turn_left', 'back_turn_right'))


def test_recorder_restarted_on_its_session_goes_on(make_node, tmp_path):
    first = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s')
    (tmp_path / 's.jsonl').write_text(
        '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
        '"payoff":1.0,"session":"s","index":0}\n'
        '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
        '"payoff":1.0,"session":"s","index":1}\n')
    first.destroy_node()
    second = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s')
    assert second.cutter.count == 2  # its next presentation is index 2
    assert (tmp_path / 's_2').is_dir() and second.bag.path == str(tmp_path / 's_2')
    assert second.run_id != first.run_id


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
    assert learner.est.presentations == 2 and learner.counts['repeats'] == 1
    take(learner, ps[2], 's', 10**15, run='a')  # a huge index hides nothing after it
    take(learner, ps[3], 's', 1, run='a')
    take(learner, ps[4], 's', 3, run='a')
    take(learner, ps[5], 's', 2, run='a')  # late, fills its gap
    assert learner.est.presentations == 6
    assert learner.counts['gaps'] == 1 and learner.counts['out_of_order'] == 3


def test_snapshot_size_does_not_grow_with_the_history(make_node, tmp_path, table1):
    ps = simulate(table1, 1200, 5, np.random.default_rng(3))
    sizes = []
    for n in (100, 1200):
        path = tmp_path / f'ckpt{n}.json'
        learner = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                            snapshot_every=10**6)
        for q, p in enumerate(ps[:n]):
            take(learner, p, 's', q)
        learner.save()
        sizes.append(path.stat().st_size)
        assert learner.journal.offset == (tmp_path / f'ckpt{n}.journal.jsonl').stat().st_size
    assert abs(sizes[1] - sizes[0]) < 200, sizes  # the numbers' digits, not the history
