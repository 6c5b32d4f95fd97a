"""
The launch file's node list, built without the launch package (not on PyPI here).

``launch`` and ``launch_ros`` are stood in for by records of what the file asks for,
so the test checks our choices (namespaces, remaps, one learner for a fleet), not
launch itself; ``ros2 launch`` on a ROS install runs the real thing.
"""

import importlib.util
import re
import sys
import types

import pytest

from bumper_mdp.sim.worlds import WORLDS

from conftest import ROOT


class Record:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


@pytest.fixture
def launch_module(monkeypatch):
    given = {}

    class LaunchConfiguration:
        def __init__(self, name):
            self.name = name

        def perform(self, context):
            return given[self.name]
    fake = {'launch': types.ModuleType('launch'),
            'launch.actions': types.ModuleType('launch.actions'),
            'launch.substitutions': types.ModuleType('launch.substitutions'),
            'launch_ros': types.ModuleType('launch_ros'),
            'launch_ros.actions': types.ModuleType('launch_ros.actions')}
    fake['launch'].LaunchDescription = Record
    for name in ('DeclareLaunchArgument', 'LogInfo', 'OpaqueFunction', 'Shutdown'):
        setattr(fake['launch.actions'], name, Record)
    fake['launch.substitutions'].LaunchConfiguration = LaunchConfiguration
    fake['launch_ros.actions'].Node = Record
    for name, module in fake.items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location(
        'bumper_mdp_launch', ROOT / 'launch' / 'bumper_mdp.launch.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)

    # the defaults the file declares, as ros2 launch would fill them in
    declared = {r.args[0]: r.kwargs['default_value']
                for r in module.generate_launch_description().args[0] if r.args}

    def build(**args):
        given.clear()
        given.update(declared)
        given.update(args)
        return [n.kwargs for n in module.nodes(None) if 'executable' in n.kwargs]
    build.module = module
    build.declared = declared
    return build


def test_one_robot_all_nodes_through_the_mux(launch_module):
    nodes = {n['executable']: n for n in launch_module()}
    assert set(nodes) == {'base_sim', 'scripted_operator', 'teleop_recorder',
                          'policy_executor', 'cmd_vel_mux', 'learner'}
    assert ('cmd_vel', 'executor_cmd_vel') in nodes['policy_executor']['remappings']
    assert ('cmd_vel', 'teleop_cmd_vel') in nodes['scripted_operator']['remappings']
    assert ('cmd_vel_out', 'cmd_vel') in nodes['cmd_vel_mux']['remappings']
    assert ('cmd_vel_out_horizon', 'cmd_vel_horizon') in nodes['cmd_vel_mux']['remappings']
    assert all(n['namespace'] == '' for n in nodes.values())
    # nothing given: the parameter file alone sets the nodes (the learner gets its world)
    assert all(n['parameters'][1:] == [] for k, n in nodes.items() if k != 'learner')
    assert set(nodes['learner']['parameters'][1]) == {'world'}
    assert nodes['learner']['parameters'][1]['world'].startswith('room:square@')
    # any node exiting ends the launch (launch.actions.Shutdown), saying which
    assert all(n['on_exit'].kwargs['reason'].startswith(f'{k} exited')
               for k, n in nodes.items())


def test_lockstep_reaches_base_sim(launch_module):
    sim = [n for n in launch_module(use_sim_time='true', lockstep='true',
                                    real_time_factor='50') if n['executable'] == 'base_sim']
    assert sim[0]['parameters'][1] == {'lockstep': True, 'real_time_factor': 50.0,
                                       'publish_clock': True, 'use_sim_time': False}


def test_exploration_reaches_the_learner_only_when_given(launch_module):
    def learner_params(**args):
        learner = [n for n in launch_module(**args) if n['executable'] == 'learner'][0]
        return {k: v for p in learner['parameters'] if isinstance(p, dict)
                for k, v in p.items()}
    assert 'exploration' not in learner_params()  # the node's own default
    assert learner_params(exploration='none')['exploration'] == 'none'
    assert learner_params(robots='2', exploration='epsilon')['exploration'] == 'epsilon'


def test_discover_reaches_the_learner_and_the_recorder_only_when_given(launch_module):
    def params(node, **args):
        found = [n for n in launch_module(**args) if n['executable'] == node][0]
        return {k: v for p in found['parameters'] if isinstance(p, dict)
                for k, v in p.items()}
    assert 'discover' not in params('learner') and 'discover' not in params('teleop_recorder')
    assert params('learner', discover='true')['discover'] is True
    assert params('teleop_recorder', discover='true')['discover'] is True
    assert params('teleop_recorder', discover='false')['discover'] is False
    # a fleet discovers with its one learner: every executor runs its reaction_strategy
    fleet = launch_module(discover='true', robots='2', context='short_leg')
    executors = [n for n in fleet if n['executable'] == 'policy_executor']
    assert len(executors) == 2 and all(
        dict(n['remappings'])['reaction_strategy'] == '/reaction_strategy' for n in executors)
    assert all({k: v for p in n['parameters'] if isinstance(p, dict)
                for k, v in p.items()}['context'] == 'short_leg' for n in executors)


def test_a_fleet_shares_one_learner_and_keeps_its_clocks_apart(launch_module):
    nodes = launch_module(robots='2', use_sim_time='true', sensor='scan')
    learners = [n for n in nodes if n['executable'] == 'learner']
    assert len(learners) == 1 and learners[0]['namespace'] == ''
    assert learners[0]['parameters'][1]['use_sim_time'] is False
    assert learners[0]['parameters'][1]['world'].startswith('room:square@')
    for ns in ('robot1', 'robot2'):
        mine = {n['executable']: n for n in nodes if n['namespace'] == f'/{ns}'}
        assert set(mine) == {'base_sim', 'scan_bumper', 'scripted_operator',
                             'teleop_recorder', 'policy_executor', 'cmd_vel_mux'}
        assert (('/clock', f'/{ns}/clock') in mine['base_sim']['remappings'] and
                ('bumper', 'contact_bumper') in mine['base_sim']['remappings'])
        assert ('presentations', '/presentations') in mine['teleop_recorder']['remappings']
        assert ('strategy', '/strategy') in mine['policy_executor']['remappings']
    seeds = [n['parameters'][1]['seed'] for n in nodes if n['executable'] == 'base_sim']
    assert seeds == [0, 1]


def test_a_learner_per_robot_when_asked(launch_module):
    nodes = launch_module(robots='3', learner_per_robot='true')
    assert sorted(n['namespace'] for n in nodes if n['executable'] == 'learner') == [
        '/robot1', '/robot2', '/robot3']
    assert not any(('presentations', '/presentations') in n.get('remappings', [])
                   for n in nodes)


def test_only_the_arguments_given_reach_the_nodes_so_the_file_wins_over_defaults(
        launch_module, tmp_path):
    """launch_ros files the launch's dict under the node's full name (it beats ``/**/``)."""
    own = tmp_path / 'p.yaml'
    own.write_text("/**/base_sim:\n  ros__parameters:\n    real_time_factor: 20.0\n"
                   "    world: markov\n")
    nodes = {n['executable']: n for n in launch_module(params_file=str(own))}
    assert nodes['base_sim']['parameters'] == [str(own)]  # the file's 20x holds
    assert nodes['learner']['parameters'][1]['world'].startswith('markov:paper_table1@')
    given = {n['executable']: n for n in launch_module(params_file=str(own),
                                                       real_time_factor='5')}
    assert given['base_sim']['parameters'][1] == {'real_time_factor': 5.0}  # given: wins


@pytest.mark.parametrize('args, named', [
    ({'robots': 'abc'}, "robots:='abc'"), ({'robots': '0'}, "robots:='0'"),
    ({'world': 'bogus'}, "world:='bogus'"), ({'sensor': 'sonar'}, "sensor:='sonar'"),
    ({'real_time_factor': 'fast'}, "real_time_factor:='fast'"),
    ({'real_time_factor': '0'}, "real_time_factor:='0'"),
    ({'real_time_factor': '-2'}, "real_time_factor:='-2'"),
    ({'robot': 'roomba'}, "robot:='roomba'"),
    ({'robot': 'create3', 'world': 'room'}, "world:='room'"),
    ({'robot': 'kobuki', 'use_sim_time': 'true'}, "use_sim_time:='true'"),
    ({'robot': 'turtlebot3', 'sensor': 'scan'}, "sensor:='scan'"),
    ({'use_sim_time': 'yes'}, "use_sim_time:='yes'")])
def test_a_bad_argument_is_refused_naming_it(launch_module, args, named):
    with pytest.raises(ValueError, match=re.escape(named)):
        launch_module(**args)


def test_arguments_with_choices_declare_them(launch_module):
    declared = {r.args[0]: r.kwargs
                for r in launch_module.module.generate_launch_description().args[0] if r.args}
    assert declared['world']['choices'] == ['', *WORLDS]  # every kind base_sim has
    assert declared['operator']['choices'] == ['', 'scripted', 'keyboard']
    from bumper_mdp.app.run_spec import ROBOTS
    assert declared['robot']['choices'] == list(ROBOTS)  # every kind node_graph knows
    for kwargs in declared.values():  # the default is one of them, as launch requires
        assert 'choices' not in kwargs or kwargs['default_value'] in kwargs['choices']


def test_a_fleet_taught_by_hand_gets_a_teleop_command_wired_to_its_robot(launch_module):
    module = launch_module.module
    launch_module(operator='keyboard', robots='2', use_sim_time='true')  # builds cleanly
    logs = [r.kwargs['msg'] for r in module.nodes(None) if 'msg' in r.kwargs]
    assert len(logs) == 2
    line = logs[1].split('run  ', 1)[1]
    for part in ('-r __ns:=/robot2', '-r /clock:=/robot2/clock', '-r cmd_vel:=teleop_cmd_vel',
                 '-r strategy:=/strategy', '-r best_strategy:=/best_strategy',
                 '-r confidence:=/confidence', '-r presentations:=/presentations',
                 '-p use_sim_time:=true'):
        assert part in line, (part, line)


@pytest.mark.ros
def test_rcl_lets_the_launch_dict_beat_the_file_so_only_given_arguments_go_in(tmp_path):
    """
    What launch_ros does with ``parameters=[file, {dict}]``, pinned with rcl itself.

    It passes ``--params-file file`` and then the dict as a file of its own, keyed by
    the node's full name (launch_ros/actions/node.py, ``_create_params_file_from_dict``);
    rcl takes the later file's value. Any value the launch put in the dict would
    silence the user's file, hence only the arguments given go in.
    """
    import rclpy
    user = tmp_path / 'p.yaml'
    user.write_text('/**/base_sim:\n  ros__parameters:\n    real_time_factor: 20.0\n')
    launch_dict = tmp_path / 'launch_params_x.yaml'
    launch_dict.write_text('/base_sim:\n  ros__parameters:\n    real_time_factor: 5.0\n')
    got = []
    for files in ([user], [user, launch_dict]):
        context = rclpy.Context()
        rclpy.init(context=context, args=['--ros-args'] + [
            a for f in files for a in ('--params-file', str(f))])
        try:
            node = rclpy.create_node('base_sim', context=context,
                                     automatically_declare_parameters_from_overrides=True)
            got.append(node.get_parameter('real_time_factor').value)
            node.destroy_node()
        finally:
            rclpy.shutdown(context=context)
    assert got == [20.0, 5.0]


def demo_of(tmp_path, argv):
    from bumper_mdp.app.cli import build_parser
    from bumper_mdp.app.demo import Demo
    from bumper_mdp.app.demo_args import demo_options
    return Demo(demo_options(build_parser().parse_args(['demo', '--out', str(tmp_path)] +
                                                       argv)))


DEMOS = [[], ['--robots', '2', '--sensor', 'scan'], ['--discover', '--seed', '3'],
         ['--world', 'markov', '--no-lockstep'], ['--world', 'mujoco', '--robots', '3']]


@pytest.mark.parametrize('argv', DEMOS)
def test_the_launch_and_the_demo_render_one_spec_alike(launch_module, tmp_path, argv):
    """The demo's spec through the launch file's actions: the same nodes, given the same."""
    import yaml
    from bumper_mdp.io.resources import config_path
    demo = demo_of(tmp_path, argv)
    written = yaml.safe_load(demo.write_params().read_text())
    config = str(config_path('bumper_mdp.yaml'))
    launched = [n.kwargs for n in launch_module.module.actions(demo.spec, config)]
    assert [(n['executable'], n['name'], n['namespace'], dict(n['remappings']),
             n['parameters']) for n in launched] == [
        (s.executable, s.executable, s.namespace, s.remaps,
         [config, written[s.full_name]['ros__parameters']]) for s in demo.graph]
    counts = {p['bumps_per_presentation'] for n in launched for p in n['parameters'][1:]
              if 'bumps_per_presentation' in p}
    assert counts == {demo.bumps}  # one count, in every node that counts


@pytest.mark.ros
def test_rcl_gives_each_node_of_the_demo_s_file_what_the_launch_gives_it(
        launch_module, tmp_path):
    """
    The demo's one file against the launch's file and dict, as rcl reads them for a node.

    The demo writes each node's values in a section of its full name after the shipped
    sections; launch_ros passes them as a file of their own after the shipped file.
    """
    import rclpy
    import yaml
    from bumper_mdp.io.resources import config_path
    demo = demo_of(tmp_path, ['--robots', '2', '--seed', '5'])
    demo_file = demo.write_params()
    config = str(config_path('bumper_mdp.yaml'))
    launched = {(n.kwargs['namespace'], n.kwargs['executable']): n.kwargs['parameters'][1]
                for n in launch_module.module.actions(demo.spec, config)}

    def values(files, name, namespace):
        context = rclpy.Context()
        rclpy.init(context=context, args=['--ros-args'] + [
            a for f in files for a in ('--params-file', str(f))])
        try:
            node = rclpy.create_node(name, namespace=namespace or None, context=context,
                                     automatically_declare_parameters_from_overrides=True)
            out = {k: p.value for k, p in node._parameters.items()}
            node.destroy_node()
            return out
        finally:
            rclpy.shutdown(context=context)
    for namespace, name in (('/robot2', 'base_sim'), ('', 'learner'),
                            ('/robot1', 'teleop_recorder')):
        own = tmp_path / f'launch_{name}.yaml'
        own.write_text(yaml.safe_dump({f'{namespace}/{name}': {
            'ros__parameters': launched[(namespace, name)]}}))
        from_demo = values([demo_file], name, namespace)
        assert from_demo == values([config, own], name, namespace), name
        if name == 'base_sim':
            assert from_demo['seed'] == 6 and from_demo['bumps_per_presentation'] == 8
        if name == 'learner':  # the demo's own, over the shipped file's
            assert from_demo['checkpoint'] == str(tmp_path / 'learner_checkpoint.json')


def test_a_new_world_kind_is_a_launch_choice_and_reaches_base_sim(new_world, launch_module):
    declared = {r.args[0]: r.kwargs
                for r in launch_module.module.generate_launch_description().args[0] if r.args}
    assert new_world in declared['world']['choices']
    nodes = {n['executable']: n for n in launch_module(world=new_world)}
    assert nodes['base_sim']['parameters'][1] == {'world': new_world}
    assert nodes['learner']['parameters'][1]['world'].startswith(f'{new_world}:corridor@')


def test_the_mux_trusts_promises_only_of_a_lock_stepped_base_sim(launch_module):
    def mux(**args):
        return next(n for n in launch_module(**args)
                    if n['executable'] == 'cmd_vel_mux')['parameters'][1:]
    assert mux() == []  # a robot, or a free-running base_sim: promises hold nothing
    assert mux(use_sim_time='true', lockstep='true') == [{'use_sim_time': True,
                                                          'lockstepped_base': True}]
    assert mux(use_sim_time='true', lockstep='true', world='mujoco') == [
        {'use_sim_time': True}]  # physics never waits
    assert mux(lockstep='true') == []  # without its clock base_sim does not lock-step


@pytest.mark.parametrize('robot, sensing', [('create3', 'hazard_relay'),
                                            ('kobuki', 'kobuki_relay'),
                                            ('turtlebot3', 'scan_bumper')])
def test_a_real_robot_gets_its_relay_no_base_sim_and_waits_for_you(launch_module, robot,
                                                                   sensing):
    module = launch_module.module
    nodes = {n['executable']: n for n in launch_module(robot=robot)}
    assert set(nodes) == {sensing, 'teleop_recorder', 'policy_executor', 'cmd_vel_mux',
                          'learner'}  # the robot's own driver is its base; you teach
    assert nodes['policy_executor']['parameters'][1] == {'enabled': False}
    assert nodes['learner']['parameters'][1] == {'world': f'robot:{robot}'}
    assert nodes['teleop_recorder']['parameters'][1] == {
        'qos_overrides./odom.subscription.reliability': 'best_effort'}
    cmd_vel = 'commands/velocity' if robot == 'kobuki' else 'cmd_vel'  # its driver's
    assert ('cmd_vel_out', cmd_vel) in nodes['cmd_vel_mux']['remappings']
    assert (robot == 'kobuki') == (('cmd_vel', cmd_vel) in nodes['teleop_recorder'][
        'remappings'])
    logs = [r.kwargs['msg'] for r in module.nodes(None) if 'msg' in r.kwargs]
    assert len(logs) == 1 and 'keyboard_teleop' in logs[0] and 'enabled true' in logs[0]
    scripted = {n['executable'] for n in launch_module(robot=robot, operator='scripted')}
    assert 'scripted_operator' in scripted and 'base_sim' not in scripted


def test_sim_is_the_default_robot_and_the_keyboard_command_says_a_pushed_namespace(
        launch_module):
    assert 'base_sim' in {n['executable'] for n in launch_module()}
    module = launch_module.module
    launch_module(operator='keyboard')

    class Context:  # as launch gives it under PushRosNamespace('/lab')
        launch_configurations = {'ros_namespace': '/lab'}
    logs = [r.kwargs['msg'] for r in module.nodes(Context()) if 'msg' in r.kwargs]
    assert '-r __ns:=/lab' in logs[0] and 'ros2 param set /lab/policy_executor' in logs[0]
    assert '-p executor:=policy_executor' in logs[0] and 'press r' in logs[0]
    executor = next(n.kwargs for n in module.nodes(Context())
                    if n.kwargs.get('executable') == 'policy_executor')
    assert executor['parameters'][1] == {'enabled': False}  # it waits for you
