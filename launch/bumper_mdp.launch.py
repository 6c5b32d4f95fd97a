"""
Bring up the whole loop on a ROS 2 install: ``ros2 launch bumper_mdp bumper_mdp.launch.py``.

base_sim, scripted_operator, teleop_recorder, learner, policy_executor and
cmd_vel_mux (and scan_bumper with ``sensor:=scan``), each loading
``config/bumper_mdp.yaml``. The operator drives
``teleop_cmd_vel`` and the executor ``executor_cmd_vel``; the mux gives the base's
``cmd_vel`` to one of them (the operator first), so the operator can take over at
any time and hands back by letting go. ``operator:=keyboard`` leaves the teaching to
you: run the ``keyboard_teleop`` command the launch prints in a terminal (it needs
one). ``executor_enabled:=true`` lets the policy drive from the start;
``exploration:=thompson`` lets the learner explore while it drives. At real time the
markov world needs about two minutes before the learner's first strategy (30 bumps
of ~1.5 s per presentation, 2-3 presentations): ``use_sim_time:=true
real_time_factor:=20`` gets there in seconds.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, LogInfo
from launch.conditions import IfCondition
from launch.substitutions import EqualsSubstitution, LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    """Launch the six nodes with the shared parameter file."""
    share = get_package_share_directory('bumper_mdp')
    params = LaunchConfiguration('params_file')
    world = LaunchConfiguration('world')
    use_sim_time = ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool)
    enabled = ParameterValue(LaunchConfiguration('executor_enabled'), value_type=bool)
    rtf = ParameterValue(LaunchConfiguration('real_time_factor'), value_type=float)
    exploration = LaunchConfiguration('exploration')
    sensor = LaunchConfiguration('sensor')
    common = [params, {'use_sim_time': use_sim_time}]
    return LaunchDescription([
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'bumper_mdp.yaml'),
                              description='parameter file every node loads'),
        DeclareLaunchArgument('world', default_value='room', description='room or markov'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='base_sim publishes /clock, all run on it'),
        DeclareLaunchArgument('real_time_factor', default_value='1.0',
                              description='simulated seconds per wall second, with '
                              'use_sim_time:=true'),
        DeclareLaunchArgument('operator', default_value='scripted',
                              description='scripted (teaches by itself) or keyboard (you '
                              'teach: ros2 run bumper_mdp keyboard_teleop in a terminal)'),
        DeclareLaunchArgument('executor_enabled', default_value='false',
                              description='let policy_executor drive from the start (false: '
                              'it runs, takes every new strategy, and waits)'),
        DeclareLaunchArgument('sensor', default_value='bumper',
                              description='bumper (the base reports contacts) or scan '
                              "(scan_bumper makes bumps of the lidar's scan; base_sim's "
                              'contacts go to contact_bumper)'),
        DeclareLaunchArgument('exploration', default_value='none',
                              description="what the learner has the executor run: none "
                              "(the estimates' optimum), thompson or epsilon"),
        Node(package='bumper_mdp', executable='base_sim', name='base_sim',
             parameters=[params, {'world': world, 'publish_clock': use_sim_time,
                                  'real_time_factor': rtf}], output='screen',
             condition=IfCondition(EqualsSubstitution(sensor, 'bumper'))),
        Node(package='bumper_mdp', executable='base_sim', name='base_sim',
             parameters=[params, {'world': world, 'publish_clock': use_sim_time,
                                  'real_time_factor': rtf}], output='screen',
             remappings=[('bumper', 'contact_bumper')],
             condition=IfCondition(EqualsSubstitution(sensor, 'scan'))),
        Node(package='bumper_mdp', executable='scan_bumper', name='scan_bumper',
             parameters=common, output='screen',
             condition=IfCondition(EqualsSubstitution(sensor, 'scan'))),
        LogInfo(condition=IfCondition(EqualsSubstitution(LaunchConfiguration('operator'),
                                                         'keyboard')),
                msg=['you teach: in a terminal run  ros2 run bumper_mdp keyboard_teleop '
                     '--ros-args --params-file ', params, ' -p use_sim_time:=',
                     LaunchConfiguration('use_sim_time'), ' -p release_after:=2.0 '
                     '-r cmd_vel:=teleop_cmd_vel']),
        Node(package='bumper_mdp', executable='scripted_operator', name='scripted_operator',
             parameters=common, output='screen', remappings=[('cmd_vel', 'teleop_cmd_vel')],
             condition=IfCondition(EqualsSubstitution(LaunchConfiguration('operator'),
                                                      'scripted'))),
        Node(package='bumper_mdp', executable='teleop_recorder', name='teleop_recorder',
             parameters=common, output='screen'),
        Node(package='bumper_mdp', executable='learner', name='learner',
             parameters=common + [{'exploration': exploration}], output='screen'),
        Node(package='bumper_mdp', executable='policy_executor', name='policy_executor',
             parameters=common + [{'enabled': enabled}], output='screen',
             remappings=[('cmd_vel', 'executor_cmd_vel')]),
        Node(package='bumper_mdp', executable='cmd_vel_mux', name='cmd_vel_mux',
             parameters=common, output='screen', remappings=[('cmd_vel_out', 'cmd_vel')]),
    ])
