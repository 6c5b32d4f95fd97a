"""
The learning side over DDS.

A scripted session on Table 1, a learner killed and restarted mid-session, and the
recorded MCAP replayed through ``bumper-mdp learn``.
"""

import json
import os

import numpy as np
import pytest
from std_msgs.msg import Int32MultiArray, String

from bumper_mdp.app.cli import main as cli
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.inverse import OnlineEstimator
from bumper_mdp.nodes.common import LATCHED_QOS, PRESENTATIONS_QOS
from conftest import TABLE1
from bumper_mdp.app.processes import NodeProcess
from bumper_mdp.io.journal import journal_path
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros
BUMPS = 15


def test_a_scripted_session_over_dds(ros_node, tmp_path_factory, table1, capsys):
    """
    One session, three findings (one test: two test workers ran the session twice).

    It learns the true optimum; the learner killed mid-session resumes from its
    journal; the recorded MCAP and JSONL replayed give the live estimates.
    """
    session = scripted_session(ros_node, tmp_path_factory)
    it_learns_the_true_optimum(session, table1)
    the_killed_learner_resumes_from_its_journal(session)
    the_recording_replayed_gives_the_live_estimates(session, capsys)


def scripted_session(ros_node, tmp_path_factory):
    """Run a scripted session; kill -9 the learner after 3 presentations, restart it."""
    out = tmp_path_factory.mktemp('session')
    seen, strategies = [], []
    ros_node.create_subscription(String, '/loop/presentations',
                                 lambda m: seen.append(json.loads(m.data)), PRESENTATIONS_QOS)
    ros_node.create_subscription(Int32MultiArray, '/loop/strategy',
                                 lambda m: strategies.append(tuple(m.data)), LATCHED_QOS)
    common = {'use_sim_time': True, 'model_file': str(TABLE1)}
    ns = {'__ns': '/loop'}
    logs = out / 'logs'
    checkpoint = str(out / 'learner.json')
    procs = [
        # lock-stepped, as the demo runs: free-running at 40x a busy machine's operator
        # turned past its angle, and the session taught mostly (1,1) (CI, 2026-12-16)
        NodeProcess('base_sim', logs, {'world': 'markov', 'publish_clock': True, 'seed': 11,
                                       'real_time_factor': 40.0, 'time_step': 0.05,
                                       'lockstep': True},
                    remaps=ns),
        NodeProcess('scripted_operator', logs, dict(
            common, seed=11, bumps_per_presentation=BUMPS, backup_duration=0.3,
            turn_rate=3.0), remaps=ns),
        NodeProcess('teleop_recorder', logs, dict(common, bumps_per_presentation=BUMPS,
                                                  session_dir=str(out), session_name='s'),
                    remaps=ns),
    ]
    # the paper's rule: what it publishes is what it believes best, not a sample
    learner_params = dict(common, checkpoint=checkpoint, exploration='none')
    learner = NodeProcess('learner', logs, learner_params, remaps=ns)
    journal = journal_path(checkpoint)

    def learned():
        with open(journal) as f:
            return [json.loads(line) for line in f]
    result = {'out': out, 'checkpoint': checkpoint, 'seen': seen, 'strategies': strategies}
    try:
        assert spin_until(ros_node, lambda: len(seen) >= 3, 60), procs[0].output()
        # killed once it has learned some: it may match the recorder later than we did
        assert spin_until(ros_node, lambda: os.path.exists(journal) and len(learned()) >= 3,
                          30), learner.output()
        learner.kill()  # a crash, not a clean stop: no snapshot was written
        result['at_kill'] = len(learned())
        n_kill = len(seen)
        assert spin_until(ros_node, lambda: len(seen) >= n_kill + 2, 60)  # learner down
        learner = NodeProcess('learner', logs, learner_params, remaps=ns)
        assert spin_until(ros_node, lambda: len(seen) >= 10, 90)
        procs[1].stop()  # the operator stops: no more presentations
        spin_for(ros_node, 1.5)
        assert spin_until(ros_node, lambda: len(learned()) == len(seen), 20)
        # the journal is written before the strategy goes out: hear it before stopping
        assert spin_until(ros_node, lambda: strategies, 10), learner.output()
        spin_for(ros_node, 1.0)
        for p in procs[2:] + [learner, procs[0]]:
            assert p.stop() == 0, p.output()
        result['learner_log'] = learner.output()
        result['journal'] = learned()
        return result
    finally:
        for p in procs + [learner]:
            if p.alive():
                p.stop()


def it_learns_the_true_optimum(session, table1):
    """Check that the strategy published last is Table 1's optimum, reached early."""
    best = tuple(brute_force(table1.P, table1.r).strategy)
    assert session['strategies'] and session['strategies'][-1] == best
    # and it did not take the whole session to get there
    assert best in session['strategies'][:3]


def the_killed_learner_resumes_from_its_journal(session):
    """Check that each presentation is counted once, also those sent while it was down."""
    assert session['at_kill'] >= 3
    assert f'{session["at_kill"]} journal lines after it: {session["at_kill"]} ' \
        'presentations' in session['learner_log']
    est = OnlineEstimator.from_dict(json.load(open(session['checkpoint']))['estimator'])
    # every presentation counted exactly once, including those sent while it was down
    assert est.presentations == len(session['seen'])
    ids = [(p['session'], p['run'], p['index']) for p in session['journal']]
    assert sorted(ids) == sorted((p['session'], p['run'], p['index'])
                                 for p in session['seen'])


def the_recording_replayed_gives_the_live_estimates(session, capsys):
    """Check that ``bumper-mdp learn`` on the MCAP and the JSONL gives the live estimates."""
    from mcap.reader import make_reader
    bag = session['out'] / 's'
    assert (bag / 'metadata.yaml').exists()
    with open(bag / 's.mcap', 'rb') as f:
        topics = {c.topic for _, c, _ in make_reader(f).iter_messages()}
    assert {'/loop/bumper', '/loop/odom', '/loop/cmd_vel', '/loop/presentations'} <= topics
    live = OnlineEstimator.from_dict(json.load(open(session['checkpoint']))['estimator'])
    # the recorder keeps the presentation in progress as it stops (ended_by quit): it
    # is written after the learner stopped hearing, so the file holds it last, and the
    # learner's estimates are those of the lines before it
    lines = (session['out'] / 's.jsonl').read_text().splitlines()
    kept = [line for line in lines if json.loads(line)['ended_by'] != 'quit']
    assert lines[:len(kept)] == kept and len(lines) - len(kept) <= 1
    heard = session['out'] / 'heard.jsonl'
    heard.write_text(''.join(line + '\n' for line in kept))
    for source in (bag, heard):
        capsys.readouterr()
        assert cli(['learn', '--model', str(TABLE1), str(source), '--json']) == 0
        replay = json.loads(capsys.readouterr().out)
        assert replay['presentations'] == live.presentations
        assert np.allclose(replay['payoff_estimates'], live.r_hat, atol=1e-9)
        assert np.allclose(replay['transition_estimates'], live.P_hat, atol=1e-12)
    # the useful path per bump is one of Table 1's R entries (23 to 93) on average
    for p in session['seen']:
        assert 23.0 <= p['payoff'] / len(p['decisions']) <= 93.0
