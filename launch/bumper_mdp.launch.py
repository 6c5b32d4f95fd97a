"""
Bring up the whole loop on a ROS 2 install: ``ros2 launch bumper_mdp bumper_mdp.launch.py``.

base_sim, scripted_operator, teleop_recorder, learner, policy_executor and
cmd_vel_mux (and scan_bumper with ``sensor:=scan``), each loading ``params_file``
(``config/bumper_mdp.yaml``). The operator drives ``teleop_cmd_vel`` and the executor
``executor_cmd_vel``; the mux gives the base's ``cmd_vel`` to one of them (the
operator first), so the operator can take over at any time and hands back by letting
go. ``operator:=keyboard`` leaves the teaching to you: run the ``keyboard_teleop``
command the launch prints in a terminal (it needs one). ``robots:=N`` starts N robots
in ``/robot1`` ... ``/robotN`` feeding one learner (``learner_per_robot:=true``: one
each), as ``bumper-mdp demo --robots N`` does (docs/interfaces.md, Fleets).

What wins: an argument given on the command line, then the parameter file, then the
node's own default. launch_ros passes the launch's parameter dict as a parameter file
after ``params_file``, and rcl takes the later file's value, so only the arguments
that were given go into it (the node-parameter arguments default to ''); a fleet's
robots also get their own ``seed`` (robot I: I - 1). If any node exits, the launch ends,
saying which: the loop cannot run without it.
"""

import math
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, LogInfo, OpaqueFunction, Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from bumper_mdp.app.processes import node_graph, world_id
from bumper_mdp.sim.worlds import WORLDS

#: name, default, description, choices (None: any value). '' as a default: not given,
#: the parameter file's value (or the node's default) holds.
ARGUMENTS = (
    ('params_file', None, 'parameter file every node loads', None),
    ('world', '', "base_sim's world: room (kinematic), markov (the paper's chain) or mujoco "
     "(physics, free-running: a robot's stand-in) (default: the parameter file's; the "
     'shipped one: room)', ('', 'room', 'markov', 'mujoco')),
    ('use_sim_time', '', 'true: base_sim publishes /clock and every node runs on it '
     "(default: the parameter file's; the shipped one: false)", ('', 'true', 'false')),
    ('real_time_factor', '', 'simulated seconds per wall second, with use_sim_time:=true '
     "(default: the parameter file's; base_sim's own: 1.0)", None),
    ('lockstep', '', 'with use_sim_time:=true: base_sim steps once per command, so at a '
     'high real_time_factor the robot still does what its nodes command (default: the '
     "parameter file's; base_sim's own: false)", ('', 'true', 'false')),
    ('robot', 'sim', 'sim (base_sim) or a real robot, whose own driver runs: create3 '
     '(hazard_relay on hazard_detection), kobuki (kobuki_relay on events/bumper) or '
     'turtlebot3 (scan_bumper on its lidar); no base_sim then (docs/robots.md)',
     ('sim', 'create3', 'kobuki', 'turtlebot3')),
    ('operator', '', 'scripted (teaches by itself) or keyboard (you teach: the launch '
     'prints the keyboard_teleop command to run in a terminal) (default: scripted in '
     'simulation, keyboard on a real robot)', ('', 'scripted', 'keyboard')),
    ('executor_enabled', '', 'let policy_executor drive from the start (default: the '
     "parameter file's, else true with the scripted operator, which overrides it while it "
     'teaches; false with the keyboard: it takes every new strategy and waits until you '
     'set its enabled)', ('', 'true', 'false')),
    ('sensor', 'bumper', "bumper (the base reports contacts) or scan (scan_bumper makes "
     "bumps of the lidar's scan; base_sim's contacts go to contact_bumper)",
     ('bumper', 'scan')),
    ('exploration', '', "what the learner has the executor run: none (the estimates' "
     "optimum), thompson or epsilon (default: the parameter file's; the learner's own: "
     'thompson)', ('', 'none', 'thompson', 'epsilon')),
    ('discover', '', 'true: reaction discovery, the learner proposes turns never shown and '
     "the recorder records every turn (default: the parameter file's; the nodes' own: "
     'false)', ('', 'true', 'false')),
    ('robots', '1', 'how many robots (1 or more), each in /robotI when more than one', None),
    ('learner_per_robot', 'false', 'with robots > 1: a learner in each namespace '
     'instead of one for the fleet', ('true', 'false')),
)


def check(arg):
    """Refuse an argument that cannot work, naming it and its value; returns robots."""
    for name, _, _, choices in ARGUMENTS:
        if choices is not None and arg[name].lower() not in choices:
            shown = ', '.join(c for c in choices if c)
            raise ValueError(f"launch argument {name}:='{arg[name]}': must be one of "
                             f'{shown}' + (' (or left out)' if '' in choices else ''))
    try:
        robots = int(arg['robots'])
    except ValueError:
        robots = 0
    if robots < 1:
        raise ValueError(f"launch argument robots:='{arg['robots']}': must be a whole "
                         'number of robots, 1 or more')
    if arg['real_time_factor']:
        try:
            rtf = float(arg['real_time_factor'])
        except ValueError:
            rtf = math.nan
        if not (math.isfinite(rtf) and rtf > 0.0):
            raise ValueError("launch argument real_time_factor:="
                             f"'{arg['real_time_factor']}': must be a number > 0 "
                             '(simulated seconds per wall second)')
    if arg['robot'] != 'sim':
        for name in ('world', 'use_sim_time', 'real_time_factor', 'lockstep'):
            if arg[name]:
                raise ValueError(f"launch argument {name}:='{arg[name]}': only with "
                                 f"robot:=sim (robot:={arg['robot']} runs on its own clock)")
        if arg['sensor'] != 'bumper':
            raise ValueError(f"launch argument sensor:='{arg['sensor']}': only with "
                             'robot:=sim (robot:=turtlebot3 uses its lidar)')
    return robots


def file_parameters(params_file, node):
    """
    Return the parameters ``params_file`` sets for ``node``, read once.

    As rcl reads them for a node in any namespace: ``/**``, overridden by the
    ``/**/<node>`` section, overridden by the node's own.
    """
    import yaml
    try:
        with open(params_file, encoding='utf-8') as f:
            data = yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ValueError(f"launch argument params_file:='{params_file}': {e}") from None
    out = {}
    for section in ('/**', f'/**/{node}', f'/{node}'):
        out.update((data.get(section) or {}).get('ros__parameters') or {})
    return out


def nodes(context):
    """Build the nodes for the arguments given."""
    arg = {name: LaunchConfiguration(name).perform(context) for name, _, _, _ in ARGUMENTS}
    robots = check(arg)
    robot = arg['robot']
    operator = arg['operator'] or ('scripted' if robot == 'sim' else 'keyboard')
    # a PushRosNamespace around this file: the nodes get it from launch_ros, the printed
    # keyboard command must say it
    pushed = (context.launch_configurations.get('ros_namespace', '') or '').rstrip('/') \
        if context is not None else ''
    params = arg['params_file']
    shared = robots > 1 and arg['learner_per_robot'].lower() != 'true'
    given = {k: v.lower() == 'true' for k, v in arg.items()
             if k in ('use_sim_time', 'lockstep', 'executor_enabled', 'discover') and v}
    sim = {'use_sim_time': given['use_sim_time']} if 'use_sim_time' in given else {}
    base = {}
    if arg['world']:
        base['world'] = arg['world']
    if 'use_sim_time' in given:  # base_sim is the clock, it never waits for one
        base.update(publish_clock=given['use_sim_time'], use_sim_time=False)
    if arg['real_time_factor']:
        base['real_time_factor'] = float(arg['real_time_factor'])
    if 'lockstep' in given:
        base['lockstep'] = given['lockstep']
    executor = {'enabled': given['executor_enabled']} if 'executor_enabled' in given else (
        {'enabled': False} if operator == 'keyboard' else {})  # it waits for you
    # what the learner learns about: its checkpoint is that world's, never another's
    sim_file = file_parameters(params, 'base_sim')
    world = arg['world'] or sim_file.get('world', 'room')
    # the mux lets promises keep a source alive only for a base_sim that is lock-stepped
    # (on the clock it publishes); on a robot a dead driver's promise holds nothing
    lockstepped = base.get('lockstep', sim_file.get('lockstep', False)) is True and \
        base.get('publish_clock', sim_file.get('publish_clock', False)) is True and \
        world in WORLDS and not WORLDS[world].free_running
    mux = {'lockstepped_base': True} if lockstepped else {}
    learner = {'world': world_id(world, sim_file.get('room_file', ''),
                                 sim_file.get('model_file', '')) if robot == 'sim'
               else f'robot:{robot}'}  # a robot's room is what it learns in
    if arg['exploration']:
        learner['exploration'] = arg['exploration']
    recorder = {}
    if 'discover' in given:  # the recorder records the turns the learner learns from
        learner['discover'] = recorder['discover'] = given['discover']
        if given['discover'] and robots > 1:
            raise ValueError("launch argument discover:='true': runs one robot (a fleet "
                             'shares no reaction_strategy)')

    def node(executable, ns, overrides=None, remaps=None):
        values = dict(sim, **(overrides or {}))
        return Node(package='bumper_mdp', executable=executable, name=executable,
                    namespace=ns, output='screen',
                    parameters=[params] + ([values] if values else []),
                    remappings=list((remaps or {}).items()),
                    on_exit=Shutdown(reason=f'{executable} exited: the loop cannot run '
                                     'without it'))
    out = []
    for spec in node_graph(robots, arg['sensor'], operator, not shared, robot):
        seed = {'seed': spec.robot} if robots > 1 else {}
        if spec.executable == 'keyboard_teleop':
            which = f' robot {spec.namespace}' if spec.namespace else ''
            ns = pushed + spec.namespace
            waiting = not executor.get('enabled', True)
            waits = '' if not waiting else (
                '; policy_executor waits: press r in the teleop to hand the robot to it '
                f'(or  ros2 param set {ns}/policy_executor enabled true)')
            out.append(LogInfo(msg=f'you teach{which}: in a terminal run  ' +
                               keyboard_command(params, sim, spec.remaps, ns, waiting)
                               + waits))
            continue
        odom = {} if robot == 'sim' else {  # a robot's odometry comes best effort
            f'qos_overrides.{pushed}{spec.namespace}/odom.subscription.reliability':
            'best_effort'}
        overrides = {'base_sim': dict(base, **seed), 'scripted_operator': seed,
                     'teleop_recorder': dict(recorder, **odom), 'policy_executor': executor,
                     'cmd_vel_mux': mux,
                     'learner': learner if spec.robot is not None else
                     dict(learner, use_sim_time=False)}.get(spec.executable)
        out.append(node(spec.executable, spec.namespace, overrides, spec.remaps))
    return out


def keyboard_command(params, sim, remaps, ns, hand_over=False):
    """
    Return the ``ros2 run`` line that wires keyboard_teleop as the launch wires the rest.

    ``hand_over``: the executor waits for the teleop's ``r`` key (its ``executor``).
    """
    line = ['ros2', 'run', 'bumper_mdp', 'keyboard_teleop', '--ros-args',
            '--params-file', params]
    line += [f'-p use_sim_time:={str(v).lower()}' for v in sim.values()]
    line += ['-p release_after:=2.0'] + (['-p executor:=policy_executor'] if hand_over else [])
    if ns:
        line += [f'-r __ns:={ns}']
    line += [f'-r {a}:={b}' for a, b in remaps.items()]
    return ' '.join(line)


def generate_launch_description():
    """Declare the arguments; the nodes are built once they are known."""
    share = get_package_share_directory('bumper_mdp')
    default_params = os.path.join(share, 'config', 'bumper_mdp.yaml')
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default_params if default is None
                               else default, description=description,
                               **({'choices': list(choices)} if choices else {}))
         for name, default, description, choices in ARGUMENTS]
        + [OpaqueFunction(function=nodes)])
