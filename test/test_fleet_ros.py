"""A fleet over DDS: a robot that stops does not disturb the others; a late one joins."""

import json

import pytest
from std_msgs.msg import Int32MultiArray

from bumper_mdp.io.journal import journal_path
from bumper_mdp.nodes.common import LATCHED_QOS
from conftest import TABLE1
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros
BUMPS = 10
SHARED = {'presentations': '/fleet/presentations', 'strategy': '/fleet/strategy'}


def robot(nodes, name, seed, tmp_path):
    """One robot in /fleet/<name> on its own clock, feeding the fleet's learner."""
    ns = f'/fleet/{name}'
    remaps = dict(SHARED, __ns=ns, **{'/clock': f'{ns}/clock'})
    common = {'use_sim_time': True, 'model_file': str(TABLE1)}
    return [
        nodes('base_sim', {'world': 'markov', 'publish_clock': True, 'seed': seed,
                           'real_time_factor': 20.0, 'time_step': 0.05},
              remaps={'__ns': ns, '/clock': f'{ns}/clock'}),
        nodes('scripted_operator', dict(common, seed=seed, bumps_per_presentation=BUMPS,
                                        backup_duration=0.2, turn_rate=4.0), remaps=remaps),
        nodes('teleop_recorder', dict(common, bumps_per_presentation=BUMPS,
                                      session_dir=str(tmp_path), session_name=name),
              remaps=remaps),
    ]


def test_a_robot_that_stops_leaves_the_fleet_learning_and_a_late_one_joins(
        ros_node, nodes, tmp_path):
    strategies = []
    learner = nodes('learner', {'model_file': str(TABLE1),
                                'checkpoint': str(tmp_path / 'learner.json')},
                    remaps={'__ns': '/fleet'})
    one, two = robot(nodes, 'robot1', 1, tmp_path), robot(nodes, 'robot2', 2, tmp_path)

    def learned(name):
        try:
            with open(journal_path(str(tmp_path / 'learner.json'))) as f:
                return sum(json.loads(line)['session'] == name for line in f)
        except FileNotFoundError:
            return 0
    # robot 2 runs until the learner has some of its presentations (a recorder that
    # stops before the learner matched it takes its backlog along: the JSONL stays)
    assert spin_until(ros_node, lambda: learned('robot1') >= 2 and learned('robot2') >= 2,
                      90), learner.output()
    for proc in two:  # robot 2 is switched off
        proc.stop()
    assert all(not p.alive() for p in two)
    before = learned('robot1')
    assert spin_until(ros_node, lambda: learned('robot1') >= before + 3, 60)
    assert learner.alive() and all(p.alive() for p in one)
    # the learner's journal: each presentation once, every one as a recorder wrote it,
    # robot 2's no more after it stopped (read once robot 1 stopped too: no half lines)
    for proc in one:
        proc.stop()
    spin_for(ros_node, 1.0)

    def ids(path):
        with open(path) as f:
            return [(p['session'], p['run'], p['index']) for p in map(json.loads, f)]
    journal = ids(journal_path(str(tmp_path / 'learner.json')))
    recorded = set(ids(tmp_path / 'robot1.jsonl')) | set(ids(tmp_path / 'robot2.jsonl'))
    assert len(journal) == len(set(journal)) and set(journal) <= recorded
    assert 2 <= sum(i[0] == 'robot2' for i in journal) <= len(ids(tmp_path / 'robot2.jsonl'))
    # a robot started late gets the fleet's current strategy at once (latched)
    ros_node.create_subscription(Int32MultiArray, '/fleet/strategy',
                                 lambda m: strategies.append(list(m.data)), LATCHED_QOS)
    assert spin_until(ros_node, lambda: strategies, 10)
    active = []
    ros_node.create_subscription(Int32MultiArray, '/fleet/robot3/active_strategy',
                                 lambda m: active.append(list(m.data)), LATCHED_QOS)
    late = nodes('policy_executor', {'model_file': str(TABLE1)},
                 remaps={'__ns': '/fleet/robot3', 'strategy': '/fleet/strategy'})
    assert spin_until(ros_node, lambda: active and active[-1] == strategies[-1], 15), \
        late.output()
