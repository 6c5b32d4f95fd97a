"""
The demo's monitor node in-process (``make_node``): what the demo says comes from here.

Which belief a presentation's line shows, which presentations count as the policy's,
and the switch per robot of a fleet.
"""

import functools
import json

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import String

from bumper_mdp.nodes.demo_monitor import Monitor


def status(name='/learner: inverse problem', **values):
    return DiagnosticArray(status=[DiagnosticStatus(
        name=name, values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])])


def hear(mon, **p):
    mon.on_presentation(String(data=json.dumps(p)))
    return mon.presentations[-1]


def monitor(make_node, table1, namespaces=('',)):
    return make_node(functools.partial(Monitor, table1, namespaces))


def test_a_line_shows_the_belief_the_learner_said_once_it_had_taken_that_presentation(
        make_node, table1):
    mon = monitor(make_node, table1)
    p1 = hear(mon, t_start=0.0, t_end=10.0)
    assert mon.learned_at(p1) is None  # not said yet
    mon.on_diagnostics(status(presentations=0, confidence=0.1))  # from before it
    mon.on_diagnostics(status(name='/other: inverse problem?', presentations=5))
    mon.on_diagnostics(status(presentations='x'))  # malformed: ignored
    assert mon.learned_at(p1) is None
    mon.on_diagnostics(status(presentations=1, confidence=0.595, running='(1,2)'))
    mon.on_diagnostics(status(presentations=1, confidence=0.9))  # a repeat of the count
    assert mon.learned_at(p1) == (0.595, '(1,2)')
    # a refused or held presentation is taken too: the counters together count them
    p2 = hear(mon, t_start=10.0, t_end=20.0)
    mon.on_diagnostics(status(presentations=1, refused=1, confidence=0.6))
    assert mon.learned_at(p2) == (0.6, 'none yet')


def test_the_policy_presentations_start_after_the_switch_and_were_not_driven_by_hand(
        make_node, table1):
    mon = monitor(make_node, table1)
    hear(mon, t_start=0.0, t_end=10.0)
    assert mon.policy_presentations() == [] and mon.mark_switch(['demo']) == 10.0
    running = hear(mon, t_start=9.0, t_end=19.0)  # part operator, part policy
    by_hand = hear(mon, t_start=19.0, t_end=29.0, decided_by=['executor', 'teleop'])
    policy = hear(mon, t_start=29.0, t_end=39.0, decided_by=['executor'])
    assert mon.policy_presentations() == [policy]
    assert running not in mon.policy_presentations() and by_hand['t_start'] > 10.0


def test_a_fleets_switch_is_each_robots_own_time(make_node, table1):
    mon = monitor(make_node, table1, ('/robot1', '/robot2'))
    hear(mon, session='a', t_start=0.0, t_end=50.0)
    hear(mon, session='b', t_start=0.0, t_end=7.0)
    assert mon.mark_switch(['a', 'b']) == {'a': 50.0, 'b': 7.0}
    late_b = hear(mon, session='b', t_start=8.0, t_end=15.0)
    early_a = hear(mon, session='a', t_start=20.0, t_end=30.0)  # before a's own switch
    assert mon.policy_presentations() == [late_b] and early_a not in mon.policy_presentations()


def test_the_monitor_keeps_reaction_results_and_skips_a_malformed_one(make_node):
    from std_msgs.msg import Float64MultiArray
    from bumper_mdp.nodes.demo_monitor import Monitor
    from bumper_mdp.nodes.messages import reaction_result_msg
    from bumper_mdp.robot.reactions import ReactionResult
    from bumper_mdp.mdp.model import load_model
    from bumper_mdp.io.resources import config_path
    mon = make_node(lambda **kw: Monitor(load_model(config_path('paper_table1.yaml')), **kw))
    good = ReactionResult(1.57, 1.56, 0.1, 1.6, 'done')
    mon.on_reaction_result(reaction_result_msg(0, 1, good))
    mon.on_reaction_result(Float64MultiArray(data=[1.0, 2.0]))  # no layout: skipped
    assert mon.reaction_results == [good]
