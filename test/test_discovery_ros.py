"""
Reaction discovery over DDS: base_sim, the recorder, the learner and the executor.

The executor starts on the +-90 degree reactions of the parameter file; the recorder
records the turn of each reaction; the learner, discovering, proposes a reaction
outside those two and the executor runs it: the recorder then records that turn.
"""

import json
import math

import pytest
from std_msgs.msg import Float64MultiArray, String

from bumper_mdp.nodes.common import LATCHED_QOS, PRESENTATIONS_QOS
from ros_harness import spin_until

pytestmark = pytest.mark.ros


def far_from_90(turn, tol=math.radians(20)):
    """Whether a turn is neither of the parameter file's +-90 degree decisions."""
    return min(abs(abs(turn) - math.pi / 2), math.pi) > tol


def test_the_executor_runs_a_reaction_the_learner_discovered(ros_node, nodes, tmp_path):
    ns = {'__ns': '/discover'}
    seen, proposed, active = [], [], []
    ros_node.create_subscription(String, '/discover/presentations',
                                 lambda m: seen.append(json.loads(m.data)), PRESENTATIONS_QOS)
    ros_node.create_subscription(Float64MultiArray, '/discover/reaction_strategy',
                                 lambda m: proposed.append(list(m.data)), LATCHED_QOS)
    ros_node.create_subscription(Float64MultiArray, '/discover/active_reactions',
                                 lambda m: active.append(list(m.data)), LATCHED_QOS)
    sim = {'use_sim_time': True}
    nodes('base_sim', {'world': 'room', 'publish_clock': True, 'real_time_factor': 40.0,
                       'time_step': 0.05, 'lockstep': True, 'seed': 3}, remaps=ns)
    nodes('teleop_recorder', dict(sim, bumps_per_presentation=4, discover=True,
                                  session_dir=str(tmp_path), session_name='d'), remaps=ns)
    learner = nodes('learner', dict(sim, discover=True, max_trial_share=1.0,
                                    reaction_range=[math.pi / 2, math.pi],
                                    reaction_resolution=math.pi / 4, publish_period=0.0,
                                    use_sim_time=False), remaps=ns)
    executor = nodes('policy_executor', dict(sim, command_horizon=0.5,
                                             initial_strategy=['back_turn_right',
                                                               'back_turn_left']), remaps=ns)
    # the learner proposes a turn of neither +-90 ...
    assert spin_until(ros_node, lambda: any(far_from_90(a) for f in proposed for a in f),
                      90), learner.output()[-3000:]
    # ... the executor takes it ...
    assert spin_until(ros_node, lambda: any(far_from_90(a) for f in active for a in f),
                      20), executor.output()[-3000:]
    # ... and runs it: the recorder records such a turn, nearest to a named decision
    assert spin_until(ros_node, lambda: any(far_from_90(t) for p in seen for t in p['turns']),
                      60), executor.output()[-3000:]
    assert all(len(p['turns']) == len(p['decisions']) for p in seen)
    assert all(abs(t) <= math.pi for p in seen for t in p['turns'])
    # every turn proposed is one of the reaction space's five candidates
    candidates = [math.pi / 2, -math.pi / 2, 3 * math.pi / 4, -3 * math.pi / 4, math.pi]
    assert all(min(abs(a - c) for c in candidates) < 1e-9 for f in proposed for a in f)
