"""
Durable learning over DDS.

A learner SIGKILLed at random moments, again and again, while presentations stream
in, loses none and counts none twice, and its estimates are those of ``bumper-mdp
learn`` on its journal, to the last bit.
"""

import json
import random
import time

import numpy as np
import pytest
from std_msgs.msg import String

from bumper_mdp.app.cli import main as cli
from bumper_mdp.io.presentations import dumps
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.nodes.common import PRESENTATIONS_QOS
from conftest import NAMES, TABLE1
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros


def test_random_kills_lose_nothing_and_replay_identically(ros_node, nodes, tmp_path,
                                                          table1, capsys):
    ps = simulate(table1, 400, 10, np.random.default_rng(12))
    pub = ros_node.create_publisher(String, '/dur/presentations', PRESENTATIONS_QOS)
    checkpoint = tmp_path / 'ckpt.json'
    journal = tmp_path / 'ckpt.journal.jsonl'
    params = {'model_file': str(TABLE1), 'checkpoint': str(checkpoint),
              'snapshot_every': 37, 'forgetting': 0.98}
    rng = random.Random(5)
    learner = nodes('learner', params, remaps={'__ns': '/dur'})
    sent, kills = 0, 0
    next_kill = time.monotonic() + rng.uniform(0.5, 1.5)
    while sent < len(ps) or kills < 4:
        if sent < len(ps):
            pub.publish(String(data=dumps(ps[sent], *NAMES,
                                          {'session': 'dur', 'run': 'r1', 'index': sent})))
            sent += 1
        spin_for(ros_node, 0.004)
        if time.monotonic() >= next_kill and kills < 4:
            learner.kill()  # at a random moment: mid-journal-write, mid-snapshot, idle
            kills += 1
            learner = nodes('learner', params, remaps={'__ns': '/dur'})
            next_kill = time.monotonic() + rng.uniform(0.8, 2.0)

    def lines():
        return journal.read_text().splitlines() if journal.exists() else []
    assert spin_until(ros_node, lambda: len(lines()) == len(ps), 60), learner.output()
    # the last learner may still be importing when the journal is complete: a SIGINT then
    # is Python's default (exit -2), not the node's clean stop this test is about
    # (a killed learner's subscription lingers in the graph, so its own log says when it
    # is up: it resumed, or learned what the topic kept)
    assert spin_until(ros_node, lambda: '[dur.learner]' in learner.output(), 60), \
        learner.output()
    spin_for(ros_node, 0.5)
    assert learner.stop() == 0
    ids = [json.loads(line)['index'] for line in lines()]
    assert sorted(ids) == list(range(len(ps)))  # none lost, none twice
    snapshot = json.loads(checkpoint.read_text())
    assert snapshot['estimator']['presentations'] == len(ps)
    from bumper_mdp.mdp.inverse import OnlineEstimator
    live = OnlineEstimator.from_dict(snapshot['estimator'])
    capsys.readouterr()
    assert cli(['learn', '--model', str(TABLE1), str(journal), '--forgetting', '0.98',
                '--json']) == 0
    offline = json.loads(capsys.readouterr().out)
    assert np.array_equal(np.array(offline['payoff_estimates']), live.r_hat)
    assert np.array_equal(np.array(offline['transition_estimates']), live.P_hat)


def test_what_a_killed_recorder_wrote_reaches_a_learner_that_was_down(ros_node, nodes,
                                                                      tmp_path, table1):
    """The recorder's file holds presentations no learner heard; its restart sends them."""
    ps = simulate(table1, 5, 10, np.random.default_rng(3))
    lines = [dumps(p, *NAMES, {'session': 's', 'run': 'killed', 'index': n,
                               'payoff_kind': 'useful_path'}) for n, p in enumerate(ps)]
    (tmp_path / 's.jsonl').write_text(''.join(line + '\n' for line in lines))
    journal = tmp_path / 'ckpt.journal.jsonl'
    nodes('learner', {'model_file': str(TABLE1), 'checkpoint': str(tmp_path / 'ckpt.json')},
          remaps={'__ns': '/lost'})
    recorder_params = {'model_file': str(TABLE1), 'session_dir': str(tmp_path),
                       'session_name': 's'}
    recorder = nodes('teleop_recorder', recorder_params, remaps={'__ns': '/lost'})

    def learned():
        return [json.loads(line) for line in journal.read_text().splitlines()] \
            if journal.exists() else []
    assert spin_until(ros_node, lambda: len(learned()) == 5, 30), recorder.output()
    recorder.kill()  # killed again: its restart sends the same five, taken as repeats
    nodes('teleop_recorder', recorder_params, remaps={'__ns': '/lost'})
    spin_for(ros_node, 3.0)
    assert [(p['run'], p['index']) for p in learned()] == [('killed', n) for n in range(5)]
