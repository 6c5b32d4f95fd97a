"""
Bring up the whole loop on a ROS 2 install: ``ros2 launch bumper_mdp bumper_mdp.launch.py``.

base_sim, scripted_operator, teleop_recorder, learner and policy_executor, each
loading ``config/bumper_mdp.yaml``. ``operator:=keyboard`` leaves the teaching to
you: run ``ros2 run bumper_mdp keyboard_teleop`` in a terminal (it needs one).
``executor_enabled:=true`` lets the policy drive from the start. At real time the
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
    """Launch the five nodes with the shared parameter file."""
    share = get_package_share_directory('bumper_mdp')
    params = LaunchConfiguration('params_file')
    world = LaunchConfiguration('world')
    use_sim_time = ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool)
    enabled = ParameterValue(LaunchConfiguration('executor_enabled'), value_type=bool)
    rtf = ParameterValue(LaunchConfiguration('real_time_factor'), value_type=float)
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
        Node(package='bumper_mdp', executable='base_sim', name='base_sim',
             parameters=[params, {'world': world, 'publish_clock': use_sim_time,
                                  'real_time_factor': rtf}], output='screen'),
        LogInfo(condition=IfCondition(EqualsSubstitution(LaunchConfiguration('operator'),
                                                         'keyboard')),
                msg=['you teach: in a terminal run  ros2 run bumper_mdp keyboard_teleop '
                     '--ros-args --params-file ', params, ' -p use_sim_time:=',
                     LaunchConfiguration('use_sim_time')]),
        Node(package='bumper_mdp', executable='scripted_operator', name='scripted_operator',
             parameters=common, output='screen',
             condition=IfCondition(EqualsSubstitution(LaunchConfiguration('operator'),
                                                      'scripted'))),
        Node(package='bumper_mdp', executable='teleop_recorder', name='teleop_recorder',
             parameters=common, output='screen'),
        Node(package='bumper_mdp', executable='learner', name='learner',
             parameters=common, output='screen'),
        Node(package='bumper_mdp', executable='policy_executor', name='policy_executor',
             parameters=common + [{'enabled': enabled}], output='screen'),
    ])
