"""
Real node processes over DDS where nodes once died or hung.

A namespace with the shipped parameter file, killer messages (also as a
transient-local backlog that greets every restart), and Ctrl-C sent to the whole
process group twice.
"""

import json
import signal
import time

import pytest
from std_msgs.msg import Int32MultiArray, String

from bumper_mdp.io.presentations import dumps
from bumper_mdp.nodes.common import LATCHED_QOS, PRESENTATIONS_QOS
from bumper_mdp.nodes.messages import strategy_msg
from conftest import ROOT, TABLE1
from ros_harness import get_parameters, spin_for, spin_until

pytestmark = pytest.mark.ros
PARAMS = ROOT / 'config' / 'bumper_mdp.yaml'
NAMES = (('left_bumper', 'right_bumper'), ('back_turn_left', 'back_turn_right'))
KILLERS = ['[' * 100000 + ']' * 100000,
           '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
           '"payoff":' + '9' * 401 + ',"session":"k","index":0}',
           '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
           '"payoff":1,"session":"k","index":' + '7' * 5000 + '}',
           '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
           '"payoff":1,"session":"k","index":true}',
           'x' * 2_000_000]


def test_node_sections_of_the_parameter_file_match_in_any_namespace(ros_node, nodes,
                                                                    tmp_path, monkeypatch):
    # the learner's section sets checkpoint (default: empty, no persistence at all);
    # it must leave the rest to -p: rcl gives a node's own section precedence over them
    monkeypatch.setenv('ROS_HOME', str(tmp_path / 'ros_home'))  # the node inherits it
    tuned = {'forgetting': 0.9, 'prior': 2.0, 'regressor': 'paper',
             'require_identifiable': False}
    nodes('learner', dict(tuned, world='room:square@1'), params_file=PARAMS,
          remaps={'__ns': '/robot1'}, cwd=tmp_path)
    assert get_parameters(ros_node, '/robot1/learner', ['checkpoint', 'states', *tuned]) == \
        ['$ROS_HOME/bumper_mdp/learner_{world}.json', ['left_bumper', 'right_bumper'],
         *tuned.values()]
    # under ROS_HOME, one file per world, never in the working folder
    assert (tmp_path / 'ros_home' / 'bumper_mdp' /
            'learner_room_square_1.journal.jsonl').exists()
    assert not (tmp_path / 'sessions').exists()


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


def test_executor_never_logs_a_huge_strategy_whole(ros_node, nodes):
    pub = ros_node.create_publisher(Int32MultiArray, '/huge/strategy', LATCHED_QOS)
    ex = nodes('policy_executor', remaps={'__ns': '/huge'})
    active = []
    ros_node.create_subscription(Int32MultiArray, '/huge/active_strategy',
                                 lambda m: active.append(list(m.data)), LATCHED_QOS)
    assert spin_until(ros_node, lambda: active, 15)
    pub.publish(strategy_msg([1] * 4_000_000))
    assert spin_until(ros_node, lambda: 'message rejected' in ex.output(), 20)
    assert ex.alive() and active[-1] == [0, 0]
    assert max(len(line) for line in ex.output().splitlines()) < 1000


def test_ctrl_c_twice_to_every_node_ends_cleanly(ros_node, nodes, tmp_path):
    common = {'use_sim_time': True, 'model_file': str(TABLE1)}
    procs = [nodes('base_sim', {'world': 'markov', 'publish_clock': True,
                                'real_time_factor': 20.0}, remaps={'__ns': '/cc'}),
             nodes('scripted_operator', common, remaps={'__ns': '/cc'}),
             nodes('teleop_recorder', dict(common, session_dir=str(tmp_path),
                                           bumps_per_presentation=5),
                   remaps={'__ns': '/cc'}),
             nodes('learner', dict(common, checkpoint=str(tmp_path / 'c.json')),
                   remaps={'__ns': '/cc'}),
             nodes('policy_executor', common, remaps={'__ns': '/cc'})]
    # a person presses Ctrl-C once the nodes run (on a busy machine the last one
    # started could still be importing, and then ends saying nothing)
    names = {'base_sim', 'scripted_operator', 'teleop_recorder', 'learner', 'policy_executor'}

    def running():
        return {n for n, ns in ros_node.get_node_names_and_namespaces() if ns == '/cc'}
    assert spin_until(ros_node, lambda: names <= running(), 60)
    seen = []
    ros_node.create_subscription(String, '/cc/presentations', seen.append,
                                 PRESENTATIONS_QOS)
    journal = tmp_path / 'c.journal.jsonl'
    assert spin_until(ros_node, lambda: len(seen) >= 1 and journal.exists() and
                      journal.read_text(), 60)
    # as a terminal does: SIGINT to each group, then launch signals them again
    for p in procs:
        p.signal(signal.SIGINT)
    time.sleep(0.05)
    for p in procs:
        p.signal(signal.SIGINT)
    for p in procs:
        assert p.stop(timeout=15) == 0, p.output()
        out = p.output()
        assert 'Traceback' not in out and 'KeyboardInterrupt' not in out, out
        assert f'[{p.name}] stopped cleanly' in out
    bag = tmp_path / [d.name for d in tmp_path.iterdir() if d.is_dir()][0]
    assert (bag / 'metadata.yaml').exists()  # the recorder's cleanup ran to its end
    snapshot = json.loads((tmp_path / 'c.json').read_text())
    assert snapshot['estimator']['presentations'] >= 1  # and the learner's


def test_sigusr1_prints_a_nodes_stacks_and_leaves_it_running(ros_node, nodes):
    """What the tests' teardown asks a node that ignored SIGINT for, before SIGKILL."""
    mux = nodes('cmd_vel_mux', remaps={'__ns': '/usr1'})
    assert spin_until(ros_node, lambda: '/usr1' in str(
        ros_node.get_node_names_and_namespaces()), 20), mux.output()
    mux.signal(signal.SIGUSR1)
    assert spin_until(ros_node, lambda: 'most recent call first' in mux.output(), 5), \
        mux.output()
    assert mux.alive()
    assert mux.stop() == 0 and 'stopped cleanly' in mux.output()
