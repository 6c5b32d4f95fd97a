"""
Every writable parameter takes effect at run time; bad values are refused by name.

The nodes are real rclpy nodes built in this process (``make_node``), so a set
request goes through the same callback as ``ros2 param set``.
"""

import math
import subprocess

import pytest
from rclpy.exceptions import ParameterException
from rclpy.parameter import Parameter

from bumper_mdp.app.processes import node_executable
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import dumps, Presentation
from bumper_mdp.nodes.base_sim import BaseSim
from bumper_mdp.nodes.cmd_vel_mux import CmdVelMux
from bumper_mdp.nodes.common import rejected, runtime_parameters
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.policy_executor import PolicyExecutor
from bumper_mdp.nodes.scan_bumper import ScanBumper
from bumper_mdp.nodes.scripted_operator import ScriptedOperatorNode
from bumper_mdp.nodes.teleop_recorder import TeleopRecorder
from conftest import ROOT, TABLE1

NODE_CLASSES = (BaseSim, CmdVelMux, Learner, PolicyExecutor, ScanBumper,
                ScriptedOperatorNode, TeleopRecorder)


def set_param(node, name, value):
    return node.set_parameters([Parameter(name, value=value)])[0]


def writable(node):
    return {name for name, p in node._parameters.items()
            if not node.describe_parameter(name).read_only} - {'use_sim_time'}


@pytest.mark.parametrize('node_class', NODE_CLASSES, ids=lambda c: c.__name__)
def test_every_writable_parameter_has_a_runtime_effect(make_node, node_class, tmp_path):
    extra = {'session_dir': str(tmp_path)} if node_class is TeleopRecorder else {}
    node = make_node(node_class, **extra)
    assert writable(node) and writable(node) == runtime_parameters(node)


def test_driver_speeds_angles_and_enabled_apply_at_once(make_node):
    ex = make_node(PolicyExecutor)
    for name, value in (('forward_speed', 0.4), ('backup_speed', 0.3),
                        ('backup_duration', 0.7), ('turn_rate', 3.0)):
        assert set_param(ex, name, value).successful
        assert getattr(ex.settings, name) == value
    assert set_param(ex, 'turn_angles', [0.5, -1.0]).successful
    assert ex.turn_angles == [0.5, -1.0]
    assert set_param(ex, 'enabled', False).successful and ex.settings.enabled is False
    # a request with one bad value applies none of its values
    result = ex.set_parameters_atomically([Parameter('forward_speed', value=0.1),
                                           Parameter('turn_angles', value=[0.5, 0.5])])
    assert not result.successful and 'turn_angles[1]' in result.reason
    assert ex.settings.forward_speed == 0.4


@pytest.mark.parametrize('angles, field', [([math.nan, 0.0], 'turn_angles[0]'),
                                           ([1.0, 1.0], 'turn_angles[1]'),
                                           ([1.0], 'turn_angles'),
                                           ([4.0, 0.0], 'turn_angles[0]')])
def test_bad_turn_angles_are_refused_by_every_node_that_has_them(make_node, tmp_path,
                                                                 angles, field):
    nodes = [make_node(TeleopRecorder, session_dir=''), make_node(PolicyExecutor),
             make_node(BaseSim, world='markov', model_file=str(TABLE1))]
    for node in nodes:
        before = list(node.get_parameter('turn_angles').value)
        result = set_param(node, 'turn_angles', angles)
        assert not result.successful and result.reason.startswith(f'turn_angles: {field}:')
        assert list(node.get_parameter('turn_angles').value) == before


def test_recorder_and_markov_world_classify_with_new_turn_angles(make_node):
    rec = make_node(TeleopRecorder, session_dir='')
    assert set_param(rec, 'turn_angles', [0.7, -0.7]).successful
    assert rec.cutter.turn_angles == [0.7, -0.7]
    sim = make_node(BaseSim, world='markov', model_file=str(TABLE1))
    assert set_param(sim, 'turn_angles', [0.7, -0.7]).successful
    assert sim.world.turn_angles == [0.7, -0.7]


def test_base_sim_seed_timeout_and_repeat(make_node):
    sim = make_node(BaseSim)
    result = set_param(sim, 'seed', -1)
    assert not result.successful  # out of range: the next ~/reset would have raised
    assert set_param(sim, 'seed', 7).successful
    sim.reset_world()
    s = sim.settings  # typed, and what a set made it
    assert s.seed == 7
    assert set_param(sim, 'cmd_vel_timeout', 2.5).successful and s.cmd_vel_timeout == 2.5
    assert set_param(sim, 'bump_repeat', 0.0).successful and s.bump_repeat == 0.0
    assert set_param(sim, 'lockstep_timeout', 0.2).successful and s.lockstep_timeout == 0.2
    assert not set_param(sim, 'bump_repeat', -1.0).successful and s.bump_repeat == 0.0
    assert not set_param(sim, 'lockstep', True).successful  # read-only: fixed at start


@pytest.mark.parametrize('node_class, params', [
    (BaseSim, {'seed': -1}), (ScriptedOperatorNode, {'seed': -1}),
    (Learner, {'solver': 'bogus'}), (Learner, {'regressor': 'nope'}),
    (BaseSim, {'world': 'moon'}), (TeleopRecorder, {'payoff': 'fun', 'session_dir': ''}),
    (PolicyExecutor, {'turn_angles': [0.0, 0.0]})])
def test_bad_values_at_start_are_refused_naming_the_parameter(make_node, node_class, params):
    with pytest.raises((ParameterException, ValueError)) as e:
        make_node(node_class, **params)
    name = next(iter(params))
    assert name in str(e.value)


def test_mux_reads_twist_mux_parameters_and_sets_priorities_at_run_time(make_node):
    mux = make_node(CmdVelMux, **{'topics.nav.topic': 'nav_vel', 'topics.nav.timeout': 0.2,
                                  'topics.nav.priority': 10, 'topics.joy.topic': 'joy_vel',
                                  'topics.joy.priority': 100,
                                  'locks.stop.topic': 'e_stop', 'locks.stop.priority': 255})
    assert [(s.name, s.topic, s.timeout, s.priority) for s in mux.arbiter.sources] == [
        ('joy', 'joy_vel', 0.5, 100), ('nav', 'nav_vel', 0.2, 10)]
    assert [lk.topic for lk in mux.arbiter.locks] == ['e_stop']
    assert set_param(mux, 'topics.nav.priority', 200).successful
    assert mux.arbiter.sources[1].priority == 200
    assert not set_param(mux, 'topics.nav.priority', 256).successful
    assert {s.topic_name.rsplit('/', 1)[1] for s in mux.subscriptions} == {
        'joy_vel', 'nav_vel', 'e_stop', 'joy_vel_horizon', 'nav_vel_horizon'}
    default = make_node(CmdVelMux)
    assert [s.name for s in default.arbiter.sources] == ['executor', 'teleop']
    assert [lk.name for lk in default.arbiter.locks] == ['pause_executor']


def test_base_sim_world_changes_while_running(make_node, tmp_path):
    import time
    moved = tmp_path / 'moved.yaml'  # the square room with a table where the robot is
    moved.write_text('name: moved\nwalls: [[0, 0], [4, 0], [4, 4], [0, 4]]\n'
                     'obstacles: [[[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]]]\n'
                     'start: [3.0, 3.0, 3.14]\n')
    sim = make_node(BaseSim, room_file=str(ROOT / 'config' / 'rooms' / 'square.yaml'),
                    drift_file=str(moved), drift_at_time=0.2)
    before = sim.world.room
    sim.tick()
    assert sim.world.room is before
    time.sleep(0.25)
    sim.tick()
    assert sim.world.room.name == 'moved' and (sim.world.x, sim.world.y) == (3.0, 3.0)
    sim.reset_world()
    assert sim.world.room is before and not sim.drifted


def test_a_drift_room_whose_start_does_not_fit_is_refused_at_start(make_node, tmp_path):
    tight = tmp_path / 'tight.yaml'   # a start 0.1 m from the wall: no room for the robot
    tight.write_text('walls: [[0, 0], [4, 0], [4, 4], [0, 4]]\nstart: [0.1, 2.0, 0.0]\n')
    with pytest.raises(InputError, match='start'):
        make_node(BaseSim, drift_file=str(tight), drift_at_time=5.0)


def test_markov_drift_file_must_have_the_models_names(make_node, tmp_path):
    other = tmp_path / 'other.yaml'
    other.write_text(TABLE1.read_text().replace('left_bumper', 'front_bumper'))
    with pytest.raises(InputError, match='drift_file'):
        make_node(BaseSim, world='markov', model_file=str(TABLE1), drift_file=str(other))


def test_a_node_started_with_a_bad_value_says_why_in_one_line():
    proc = subprocess.run([node_executable('learner'), '--ros-args', '-p', 'solver:=bogus'],
                          capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 2
    assert "[learner] error: solver: must be one of ['policy-iteration', 'brute']" \
        in proc.stderr
    assert 'Traceback' not in proc.stderr + proc.stdout


def test_a_primed_learner_publishes_its_strategy_once_when_primed(make_node, tmp_path):
    from bumper_mdp.app.cli import main as cli
    prime = tmp_path / 'prime.jsonl'
    assert cli(['simulate', str(TABLE1), '--presentations', '30', '--seed', '4',
                '--out', str(prime)]) == 0

    published = []

    class Counting(Learner):
        """A learner whose ``strategy`` publisher notes each message it publishes."""

        def create_publisher(self, msg_type, topic, *args, **kwargs):
            pub = super().create_publisher(msg_type, topic, *args, **kwargs)
            if topic == 'strategy':
                send = pub.publish
                pub.publish = lambda msg: (published.append(tuple(msg.data)), send(msg))
            return pub
    learner = make_node(Counting, model_file=str(TABLE1), prime_files=[str(prime)])
    assert learner.est.presentations == 30
    assert published == [(0, 1)]  # not one per primed presentation on the way


def test_learner_require_identifiable_takes_effect_at_once(make_node, table1):
    # the paper's rule; exploring, the learner need not wait to be identifiable
    learner = make_node(Learner, model_file=str(TABLE1), publish_period=0.0,
                        exploration='none')
    # one presentation that never decides 2 in state 2: not identifiable
    p = Presentation((0, 1, 0, 1), (1, 0, 0), 120.0)
    learner.take(__import__('json').loads(dumps(p, table1.states, table1.decisions,
                                                {'session': 's', 'index': 0})))
    assert learner.core.running is None and not learner.est.identifiable()
    # ~/publish_strategy names what holds it back, whatever publish_when says
    from std_srvs.srv import Trigger
    assert set_param(learner, 'publish_when', 'confident').successful
    assert set_param(learner, 'confidence_threshold', 0.0).successful
    answer = learner.on_publish_strategy(None, Trigger.Response())
    assert not answer.success and answer.message == 'no identifiable strategy yet'
    assert set_param(learner, 'require_identifiable', False).successful
    learner.publish_if_dirty()
    assert learner.core.running is not None


def test_learner_exploration_runs_posterior_samples_and_publishes_what_it_believes(
        make_node, table1):
    import json
    import numpy as np
    from bumper_mdp.mdp.operator import simulate
    learner = make_node(Learner, model_file=str(TABLE1), publish_period=0.0,
                        exploration='thompson')
    ps = simulate(table1, 12, 30, np.random.default_rng(1))
    run, best = [], []
    for q, p in enumerate(ps):
        learner.take(json.loads(dumps(p, table1.states, table1.decisions,
                                      {'session': 's', 'index': q})))
        learner.publish_if_dirty()
        run.append(learner.core.running)
        best.append(learner.core.published_best)
    assert all(b == tuple(int(k) for k in learner.est.solve().strategy) for b in best[-1:])
    assert any(r != b for r, b in zip(run, best))  # it explored
    assert set_param(learner, 'exploration', 'none').successful
    assert learner.on_publish_strategy(None, __import__('std_srvs.srv').srv.Trigger.Response()
                                       ).success
    assert learner.core.running == learner.core.published_best
    assert not set_param(learner, 'exploration', 'greedy').successful


def test_keyboard_teleop_lets_go_after_release_after_and_shows_who_drives(make_node):
    import io
    import time
    from std_msgs.msg import String
    from bumper_mdp.nodes.keyboard_teleop import KeyboardTeleop
    from bumper_mdp.robot.teleop_screen import render
    teleop = make_node(lambda **kw: KeyboardTeleop(stream=io.StringIO(), out=io.StringIO(),
                                                   **kw),
                       release_after=0.3, reaction_control='timed')
    teleop.on_source(String(data='executor'))
    assert teleop.idle_command() is None and teleop.choose(0) is None  # not driving
    assert teleop.view.waiting is None       # the executor's bump
    teleop.on_key('h')                       # not a driving key: still let go
    assert teleop.idle_command() is None
    teleop.on_key('i')
    assert teleop.idle_command() == (teleop.settings.forward_speed, 0.0)
    assert teleop.choose(1) is None and teleop.view.waiting == 1  # a bump waits for you
    time.sleep(0.2)                          # on screen, then seen
    teleop.on_key('2')                       # react: the manoeuvre runs, still yours
    time.sleep(0.35)
    assert teleop.in_control()               # the manoeuvre has not ended yet
    teleop.active = None
    assert not teleop.in_control() and teleop.idle_command() is None
    assert 'driving the robot: executor' in '\n'.join(render(teleop.view))
    teleop.on_source(String(data=''))        # nobody drives: a bump is the person's
    assert teleop.choose(0) is None and teleop.view.waiting == 0
    teleop.view.waiting = None
    assert set_param(teleop, 'release_after', 0.0).successful
    assert teleop.idle_command() == (0.0, 0.0)  # 0: it always drives


def test_recorders_in_namespaces_get_their_own_default_session(make_node, tmp_path):
    a = make_node(TeleopRecorder, session_dir='')
    assert a.session.endswith('_' + a.get_namespace().strip('/'))


def test_a_float_parameter_is_never_nan(make_node):
    from bumper_mdp.io.errors import InputError
    from bumper_mdp.nodes.base_sim import BaseSim
    with pytest.raises((InputError, ParameterException), match='metres_per_payoff'):
        make_node(BaseSim, world='markov', model_file=str(TABLE1),
                  metres_per_payoff=float('nan'))
    sim = make_node(BaseSim)
    assert not set_param(sim, 'cmd_vel_timeout', float('nan')).successful
    assert set_param(sim, 'cmd_vel_timeout', 0.0).successful  # 0: never, as twist_mux


def test_the_mux_refuses_what_is_not_finite_and_clips_the_rest(make_node):
    from geometry_msgs.msg import Twist
    mux = make_node(CmdVelMux)
    out = []
    mux.out.publish = out.append
    handler = next(s.callback for s in mux.subscriptions
                   if s.topic_name.endswith('/executor_cmd_vel'))
    for v in (math.inf, -math.inf, math.nan):
        bad = Twist()
        bad.angular.z = v
        handler(bad)
    fast = Twist()
    fast.linear.x, fast.angular.z = 1e308, -50.0
    handler(fast)
    assert rejected(mux)['executor_cmd_vel'] == 3
    assert [(m.linear.x, m.angular.z) for m in out] == [(2.0, -10.0)]


def test_a_fleet_robots_teleop_shows_only_its_own_presentations(make_node):
    """A fleet's /presentations carries every robot's: the screen keeps its recorder's."""
    import io
    import json
    from std_msgs.msg import String
    from bumper_mdp.nodes.keyboard_teleop import KeyboardTeleop
    teleop = make_node(lambda **kw: KeyboardTeleop(stream=io.StringIO(), out=io.StringIO(),
                                                   **kw))
    teleop.on_recording(String(data=json.dumps(
        {'session': 'demo_robot2', 'index': 0, 'bumps': 0, 'decisions': 0,
         'bumps_per_presentation': 2})))
    p = Presentation((0, 1, 0), (0, 1), 3.0)
    for session in ('demo_robot1', 'demo_robot2'):
        teleop.on_presentation(String(data=dumps(
            p, ['left_bumper', 'right_bumper'], ['back_turn_left', 'back_turn_right'],
            {'session': session, 'index': 0, 't_start': 0.0, 't_end': 5.0})))
    assert [o['session'] for o in teleop.view.finished] == ['demo_robot2']
