"""
Bring up the whole loop on a ROS 2 install: ``ros2 launch bumper_mdp bumper_mdp.launch.py``.

base_sim, scripted_operator, teleop_recorder, learner, policy_executor and
cmd_vel_mux (and scan_bumper with ``sensor:=scan``), each loading
``config/bumper_mdp.yaml``. The operator drives ``teleop_cmd_vel`` and the executor
``executor_cmd_vel``; the mux gives the base's ``cmd_vel`` to one of them (the
operator first), so the operator can take over at any time and hands back by letting
go. ``operator:=keyboard`` leaves the teaching to you: run the ``keyboard_teleop``
command the launch prints in a terminal (it needs one). ``executor_enabled:=true``
lets the policy drive from the start, the learner exploring while it drives
(``exploration:=none``: the paper's rule, no exploration). ``robots:=N`` starts N
robots in ``/robot1`` ... ``/robotN`` feeding one learner
(``learner_per_robot:=true``: one each), as
``bumper-mdp demo --robots N`` does (docs/interfaces.md, Fleets). At real time the
markov world needs about a minute before the learner's first strategy (a
presentation of 30 bumps of ~1.5 s; 2-3 presentations with ``exploration:=none``):
``use_sim_time:=true real_time_factor:=20`` gets there in seconds.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, LogInfo, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from bumper_mdp.processes import REMAPS

ARGUMENTS = (
    ('params_file', None, 'parameter file every node loads'),
    ('world', 'room', 'room or markov'),
    ('use_sim_time', 'false', 'base_sim publishes /clock, all run on it'),
    ('real_time_factor', '1.0', 'simulated seconds per wall second, with '
     'use_sim_time:=true'),
    ('lockstep', 'false', 'with use_sim_time:=true: base_sim steps once per command, so '
     'at a high real_time_factor the robot still does what its nodes command'),
    ('operator', 'scripted', 'scripted (teaches by itself) or keyboard (you teach: '
     'ros2 run bumper_mdp keyboard_teleop in a terminal)'),
    ('executor_enabled', 'false', 'let policy_executor drive from the start (false: it '
     'runs, takes every new strategy, and waits)'),
    ('sensor', 'bumper', "bumper (the base reports contacts) or scan (scan_bumper makes "
     "bumps of the lidar's scan; base_sim's contacts go to contact_bumper)"),
    ('exploration', '', "what the learner has the executor run: none (the estimates' "
     "optimum), thompson or epsilon (empty: the learner's default, thompson)"),
    ('robots', '1', 'how many robots, each in /robotI when more than one'),
    ('learner_per_robot', 'false', 'with robots > 1: a learner in each namespace '
     'instead of one for the fleet'),
)


def remaps(node):
    """Return ``node``'s remaps as launch_ros takes them (one home: processes.REMAPS)."""
    return list(REMAPS.get(node, {}).items())


def nodes(context):
    """Build the nodes for the arguments given."""
    arg = {name: LaunchConfiguration(name).perform(context) for name, _, _ in ARGUMENTS}
    params, sim_time = arg['params_file'], arg['use_sim_time'].lower() == 'true'
    robots = int(arg['robots'])
    shared = robots > 1 and arg['learner_per_robot'].lower() != 'true'
    common = [params, {'use_sim_time': sim_time}]
    explore = [{'exploration': arg['exploration']}] if arg['exploration'] else []
    out = []
    for i in range(robots):
        ns = f'robot{i + 1}' if robots > 1 else ''
        # a fleet's robots: own topics and clock; presentations in and the strategy
        # and hints out are the one learner's
        fleet = [('presentations', '/presentations'), ('strategy', '/strategy'),
                 ('next_demonstration', '/next_demonstration')] if shared else []
        clock = [('/clock', f'/{ns}/clock')] if ns else []
        bumper = [('bumper', 'contact_bumper')] if arg['sensor'] == 'scan' else []
        out.append(Node(package='bumper_mdp', executable='base_sim', name='base_sim',
                        namespace=ns, output='screen', remappings=bumper + clock,
                        parameters=[params, {'world': arg['world'],
                                             'publish_clock': sim_time, 'seed': i,
                                             'real_time_factor':
                                                 float(arg['real_time_factor']),
                                             'lockstep': arg['lockstep'].lower() == 'true'}]))
        if arg['sensor'] == 'scan':
            out.append(Node(package='bumper_mdp', executable='scan_bumper',
                            name='scan_bumper', namespace=ns, output='screen',
                            parameters=common, remappings=clock))
        if arg['operator'] == 'scripted':
            out.append(Node(package='bumper_mdp', executable='scripted_operator',
                            name='scripted_operator', namespace=ns, output='screen',
                            parameters=common + [{'seed': i}],
                            remappings=remaps('scripted_operator') + fleet + clock))
        else:
            out.append(LogInfo(msg=f'you teach{" robot " + ns if ns else ""}: in a terminal '
                               'run  ros2 run bumper_mdp keyboard_teleop --ros-args '
                               f'--params-file {params} -p use_sim_time:={sim_time} '
                               '-p release_after:=2.0 -r cmd_vel:=teleop_cmd_vel'
                               + (f' -r __ns:=/{ns}' if ns else '')))
        out.append(Node(package='bumper_mdp', executable='teleop_recorder',
                        name='teleop_recorder', namespace=ns, output='screen',
                        parameters=common, remappings=fleet + clock))
        out.append(Node(package='bumper_mdp', executable='policy_executor',
                        name='policy_executor', namespace=ns, output='screen',
                        parameters=common + [{'enabled':
                                              arg['executor_enabled'].lower() == 'true'}],
                        remappings=remaps('policy_executor') + fleet + clock))
        out.append(Node(package='bumper_mdp', executable='cmd_vel_mux', name='cmd_vel_mux',
                        namespace=ns, output='screen', parameters=common,
                        remappings=remaps('cmd_vel_mux') + clock))
        if not shared:
            out.append(Node(package='bumper_mdp', executable='learner', name='learner',
                            namespace=ns, output='screen', remappings=clock,
                            parameters=common + explore))
    if shared:  # one for the fleet, on no robot's clock
        out.append(Node(package='bumper_mdp', executable='learner', name='learner',
                        output='screen',
                        parameters=[params, {'use_sim_time': False}] + explore))
    return out


def generate_launch_description():
    """Declare the arguments; the nodes are built once they are known."""
    share = get_package_share_directory('bumper_mdp')
    default_params = os.path.join(share, 'config', 'bumper_mdp.yaml')
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default_params if default is None
                               else default,
                               description=description)
         for name, default, description in ARGUMENTS] + [OpaqueFunction(function=nodes)])
