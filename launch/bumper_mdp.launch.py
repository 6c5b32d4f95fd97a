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

from bumper_mdp.app.processes import ros_value
from bumper_mdp.app.run_spec import (
    file_parameters, OPERATORS, render, ROBOTS, RunSpec, SENSORS)
from bumper_mdp.mdp.context import CONTEXT_KINDS
from bumper_mdp.mdp.exploration import EXPLORATION
from bumper_mdp.io.errors import InputError
from bumper_mdp.sim.worlds import WORLDS

#: How long the keyboard teleop keeps the robot after the last key, when the executor
#: drives between your keys (s).
KEYBOARD_RELEASE_AFTER = 2.0

#: name, default, description, choices (None: any value). '' as a default: not given,
#: the parameter file's value (or the node's default) holds.
ARGUMENTS = (
    ('params_file', None, 'parameter file every node loads', None),
    ('world', '', "base_sim's world: room (kinematic), markov (the paper's chain) or mujoco "
     "(physics, free-running: a robot's stand-in) (default: the parameter file's; the "
     'shipped one: room)', ('', *WORLDS)),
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
     ROBOTS),
    ('operator', '', 'scripted (teaches by itself) or keyboard (you teach: the launch '
     'prints the keyboard_teleop command to run in a terminal) (default: scripted in '
     'simulation, keyboard on a real robot)', ('', *OPERATORS)),
    ('executor_enabled', '', 'let policy_executor drive from the start (default: the '
     "parameter file's, else true with the scripted operator, which overrides it while it "
     'teaches; false with the keyboard: it takes every new strategy and waits until you '
     'set its enabled)', ('', 'true', 'false')),
    ('sensor', 'bumper', "bumper (the base reports contacts) or scan (scan_bumper makes "
     "bumps of the lidar's scan; base_sim's contacts go to contact_bumper)",
     SENSORS),
    ('exploration', '', "what the learner has the executor run: none (the estimates' "
     "optimum), thompson or epsilon (default: the parameter file's; the learner's own: "
     'thompson)', ('', *EXPLORATION)),
    ('discover', '', 'true: reaction discovery, the learner proposes turns never shown and '
     "the recorder records every turn (default: the parameter file's; the nodes' own: "
     'false)', ('', 'true', 'false')),
    ('context', '', 'what a state adds to its bumper zone: none, short_leg, previous_zone '
     "or previous_zone_short_leg (default: the parameter file's; the nodes' own: none)",
     ('', *CONTEXT_KINDS)),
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
    return robots


def spec_of(arg):
    """Return the run the arguments describe; an argument left out is ``None``."""
    robot = arg['robot']

    def flag(name):
        return arg[name].lower() == 'true' if arg[name] else None
    return RunSpec(
        robot=robot, robots=check(arg), learner_per_robot=flag('learner_per_robot') is True,
        sensor=arg['sensor'], operator=arg['operator'] or (
            'scripted' if robot == 'sim' else 'keyboard'),
        world=arg['world'] or None, use_sim_time=flag('use_sim_time'),
        real_time_factor=float(arg['real_time_factor']) if arg['real_time_factor'] else None,
        lockstep=flag('lockstep'), executor_enabled=flag('executor_enabled'),
        exploration=arg['exploration'] or None, discover=flag('discover'),
        context=arg['context'] or None,
        release_after=KEYBOARD_RELEASE_AFTER)


def nodes(context):
    """Build the nodes for the arguments given."""
    arg = {name: LaunchConfiguration(name).perform(context) for name, _, _, _ in ARGUMENTS}
    # a PushRosNamespace around this file: the nodes get it from launch_ros, the printed
    # keyboard command and the names parameters hold must say it
    pushed = (context.launch_configurations.get('ros_namespace', '') or '').rstrip('/') \
        if context is not None else ''
    try:
        spec = spec_of(arg)
        return actions(spec, arg['params_file'], pushed)
    except InputError as e:
        raise ValueError(f"launch argument {e.field}:='{arg.get(e.field, e.value)}': "
                         f'{e.reason}') from None


def actions(spec, params, pushed=''):
    """
    Return the launch actions of ``spec``: a Node each, a LogInfo for a keyboard teleop.

    Each node loads ``params`` and then what the spec gives it (:func:`render`).
    """
    out = []
    for run in render(spec, file_parameters(params), pushed):
        node, values = run.node, run.parameters
        if node.executable == 'keyboard_teleop':
            which = f' robot {node.namespace}' if node.namespace else ''
            ns = pushed + node.namespace
            waiting = 'executor' in values
            waits = '' if not waiting else (
                '; policy_executor waits: press r in the teleop to hand the robot to it '
                f'(or  ros2 param set {ns}/policy_executor enabled true)')
            out.append(LogInfo(msg=f'you teach{which}: in a terminal run  ' +
                               keyboard_command(params, values, node.remaps, ns) + waits))
            continue
        out.append(Node(package='bumper_mdp', executable=node.executable,
                        name=node.executable, namespace=node.namespace, output='screen',
                        parameters=[params] + ([values] if values else []),
                        remappings=list(node.remaps.items()),
                        on_exit=Shutdown(reason=f'{node.executable} exited: the loop '
                                         'cannot run without it')))
    return out


def keyboard_command(params, values, remaps, ns):
    """Return the ``ros2 run`` line that wires keyboard_teleop as the launch wires the rest."""
    line = ['ros2', 'run', 'bumper_mdp', 'keyboard_teleop', '--ros-args',
            '--params-file', params]
    line += [f'-p {k}:={v if isinstance(v, str) else ros_value(v)}' for k, v in values.items()]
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
