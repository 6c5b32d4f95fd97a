"""
What every node shares (nodes.common), in real node processes over DDS.

Node sections of the shipped parameter file in any namespace, and run()'s signals:
Ctrl-C sent to the whole process group twice, SIGUSR1 for a node's stacks.
"""

import json
import signal
import time

import pytest
from std_msgs.msg import String

from bumper_mdp.nodes.common import PRESENTATIONS_QOS
from conftest import ROOT, TABLE1
from ros_harness import get_parameters, spin_until

pytestmark = pytest.mark.ros
PARAMS = ROOT / 'config' / 'bumper_mdp.yaml'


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
    # in the graph is not yet built: its last word, not its name (a mux signalled
    # while it was declaring its parameters once stopped before it was up)
    assert spin_until(ros_node, lambda: 'sources: ' in mux.output(), 20), mux.output()
    mux.signal(signal.SIGUSR1)
    assert spin_until(ros_node, lambda: 'most recent call first' in mux.output(), 5), \
        mux.output()
    assert mux.alive()
    code = mux.stop()
    assert code == 0 and 'stopped cleanly' in mux.output(), (code, mux.output())


@pytest.mark.parametrize('delay', [0.2, 0.4])
def test_a_stop_while_a_node_imports_is_quiet(tmp_path, delay):
    """
    SIGINT in a node's first 0.2 s raised KeyboardInterrupt in an import (exit -2).

    (Before the interpreter runs the launcher, in its first tens of milliseconds, no
    handler of ours can be in place: the delays start after that.)
    """
    from bumper_mdp.app.processes import NodeProcess
    learner = NodeProcess('learner', tmp_path / 'logs')
    time.sleep(delay)
    learner.signal(signal.SIGINT)
    code = learner.stop(timeout=15)
    out = learner.output()
    assert code == 0, out
    assert 'Traceback' not in out and 'KeyboardInterrupt' not in out, out
    assert '[learner] stopped while starting' in out or '[learner] stopped cleanly' in out
