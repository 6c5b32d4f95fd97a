"""The learner node over DDS: priming, services, diagnostics, bad messages."""

import json

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from std_msgs.msg import Float64MultiArray, Int32MultiArray, String
from std_srvs.srv import Trigger

from bumper_mdp.app.cli import main as cli
from bumper_mdp.io.presentations import dumps
from bumper_mdp.nodes.common import LATCHED_QOS, PRESENTATIONS_QOS
from conftest import NAMES, TABLE1
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros


def call(node, name):
    client = node.create_client(Trigger, name)
    assert client.wait_for_service(timeout_sec=10)
    future = client.call_async(Trigger.Request())
    assert spin_until(node, future.done, 10)
    return future.result()


def test_primed_learner_publishes_at_once_and_survives_bad_messages(ros_node, nodes,
                                                                    tmp_path):
    prime = tmp_path / 'prime.jsonl'
    assert cli(['simulate', str(TABLE1), '--presentations', '30', '--seed', '4',
                '--out', str(prime)]) == 0
    strategies, payoffs, diags = [], [], []
    ros_node.create_subscription(Int32MultiArray, '/lrn/strategy',
                                 lambda m: strategies.append(list(m.data)), LATCHED_QOS)
    ros_node.create_subscription(Float64MultiArray, '/lrn/payoff_estimates',
                                 payoffs.append, LATCHED_QOS)
    ros_node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
    pub = ros_node.create_publisher(String, '/lrn/presentations', PRESENTATIONS_QOS)
    checkpoint = tmp_path / 'ckpt.json'
    learner = nodes('learner', {'prime_files': [str(prime)], 'checkpoint': str(checkpoint),
                                'model_file': str(TABLE1)}, remaps={'__ns': '/lrn'})
    assert spin_until(ros_node, lambda: strategies and payoffs, 20), learner.output()
    assert strategies[-1] == [0, 1]
    assert [d.label for d in payoffs[-1].layout.dim] == ['decision', 'state']

    def status():
        mine = [s for d in diags for s in d.status if '/lrn/learner' in s.name]
        return {kv.key: kv.value for kv in mine[-1].values} if mine else None
    assert spin_until(ros_node, lambda: status() and status()['presentations'] == '30', 10)
    assert status()['identifiable'] == 'True' and status()['unvisited'] == 'none'
    # malformed presentations: logged, nothing learned, the node lives on
    for bad in ('not json', json.dumps({'states': ['left_bumper'], 'decisions': [],
                                        'payoff': 1.0}),
                json.dumps({'states': ['left_bumper', 'nowhere'],
                            'decisions': ['back_turn_left'], 'payoff': 1.0})):
        pub.publish(String(data=bad))
    spin_for(ros_node, 1.5)
    assert learner.alive() and status()['presentations'] == '30'
    assert 'presentations: message rejected (1 so far): json' in learner.output()
    assert "states[1]: unknown name" in learner.output()
    # re-publish on request; reset empties it (and its checkpoint)
    n = len(strategies)
    assert call(ros_node, '/lrn/learner/publish_strategy').success
    assert spin_until(ros_node, lambda: len(strategies) > n, 5)
    assert call(ros_node, '/lrn/learner/save').success
    assert json.loads(checkpoint.read_text())['estimator']['presentations'] == 30
    assert call(ros_node, '/lrn/learner/reset').success
    assert spin_until(ros_node, lambda: status()['presentations'] == '0', 5)
    assert json.loads(checkpoint.read_text())['estimator']['presentations'] == 0
    assert not call(ros_node, '/lrn/learner/publish_strategy').success


def test_on_sim_time_with_no_clock_yet_it_publishes_and_reports(ros_node, nodes, tmp_path):
    # its timers batch and report for people: on the wall clock, not /clock
    lines = tmp_path / 'p.jsonl'
    assert cli(['simulate', str(TABLE1), '--presentations', '20', '--seed', '2',
                '--out', str(lines)]) == 0
    strategies, diags = [], []
    ros_node.create_subscription(Int32MultiArray, '/simt/strategy',
                                 lambda m: strategies.append(list(m.data)), LATCHED_QOS)
    ros_node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 10)
    pub = ros_node.create_publisher(String, '/simt/presentations', PRESENTATIONS_QOS)
    learner = nodes('learner', {'use_sim_time': True, 'model_file': str(TABLE1)},
                    remaps={'__ns': '/simt'})
    assert spin_until(ros_node, lambda: pub.get_subscription_count() > 0, 20)
    for i, line in enumerate(lines.read_text().splitlines()):
        pub.publish(String(data=json.dumps(dict(json.loads(line), session='simt', index=i))))
    assert spin_until(ros_node, lambda: strategies, 10), learner.output()
    assert spin_until(ros_node, lambda: any(
        '/simt/learner' in s.name for d in diags for s in d.status), 5)


#: Messages that once killed or hung a learner.
KILLERS = ['[' * 100000 + ']' * 100000,
           '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
           '"payoff":' + '9' * 401 + ',"session":"k","index":0}',
           '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
           '"payoff":1,"session":"k","index":' + '7' * 5000 + '}',
           '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
           '"payoff":1,"session":"k","index":true}',
           'x' * 2_000_000]


def presentation(p, index, session='good'):
    return String(data=dumps(p, *NAMES, {'session': session, 'index': index}))


def test_killer_messages_neither_kill_nor_teach_even_as_a_backlog(ros_node, nodes,
                                                                  tmp_path, table1):
    import numpy as np
    from bumper_mdp.mdp.operator import simulate
    ps = simulate(table1, 3, 30, np.random.default_rng(1))
    pub = ros_node.create_publisher(String, '/kill/presentations', PRESENTATIONS_QOS)
    strategies = []
    ros_node.create_subscription(Int32MultiArray, '/kill/strategy',
                                 lambda m: strategies.append(list(m.data)), LATCHED_QOS)
    pub.publish(presentation(ps[0], 0))
    for text in KILLERS:  # published before the learner exists: its backlog
        pub.publish(String(data=text))
    pub.publish(presentation(ps[1], 1))
    params = {'model_file': str(TABLE1), 'checkpoint': str(tmp_path / 'ckpt.json'),
              'require_identifiable': False}
    for attempt in range(2):  # a restarted learner is handed the same backlog
        learner = nodes('learner', params, remaps={'__ns': '/kill'})
        journal = tmp_path / 'ckpt.journal.jsonl'
        assert spin_until(ros_node, lambda: journal.exists() and
                          len(journal.read_text().splitlines()) == 2 and
                          'max_message_bytes' in learner.output(), 20), learner.output()
        spin_for(ros_node, 1.0)
        assert learner.alive(), learner.output()
        out = learner.output()
        assert 'Traceback' not in out
        assert 'json: nested too deeply' in out and 'payoff: is too large' in out
        assert 'longer than max_message_bytes' in out and 'index: must be an integer' in out
        assert max(len(line) for line in out.splitlines()) < 1000  # nothing logged whole
        if attempt == 0:
            assert learner.stop() == 0
        else:  # the good ones of the backlog were recognised as learned already
            assert 'repeat dropped: good index 0' in out and 'index 1' in out
    pub.publish(presentation(ps[2], 2))  # and it still learns
    assert spin_until(ros_node, lambda: len(journal.read_text().splitlines()) == 3, 10)
    assert strategies


def test_diagnostics_count_no_presentation_before_the_update_is_published(
        ros_node, nodes, table1):
    # With publish_period, a presentation is taken at once and published later: the
    # once-a-second diagnostics counted it beside the belief and strategy of before.
    import time
    import numpy as np
    from bumper_mdp.mdp.operator import simulate
    ps = simulate(table1, 3, 30, np.random.default_rng(2))
    pub = ros_node.create_publisher(String, '/batch/presentations', PRESENTATIONS_QOS)
    seen = []  # (wall time, presentations the learner's diagnostics count)
    ros_node.create_subscription(DiagnosticArray, '/diagnostics', lambda m: seen.extend(
        (time.monotonic(), kv.value) for s in m.status if '/batch/learner' in s.name
        for kv in s.values if kv.key == 'presentations'), 10)
    learner = nodes('learner', {'model_file': str(TABLE1), 'publish_period': 6.0,
                                'require_identifiable': False}, remaps={'__ns': '/batch'})
    assert spin_until(ros_node, lambda: pub.get_subscription_count() > 0, 20)
    pub.publish(presentation(ps[0], 0, 'batch'))  # published at once: the first in 6 s
    assert spin_until(ros_node, lambda: seen and seen[-1][1] == '1', 10), learner.output()
    sent = time.monotonic()
    pub.publish(presentation(ps[1], 1, 'batch'))  # both wait for the publish_period
    pub.publish(presentation(ps[2], 2, 'batch'))
    spin_for(ros_node, 4.0)
    waiting = [n for t, n in seen if t > sent]
    assert len(waiting) >= 2 and set(waiting) == {'1'}, waiting  # still reported, as before
    assert spin_until(ros_node, lambda: seen[-1][1] == '3', 10), learner.output()
