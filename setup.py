"""ament_python build of bumper_mdp (colcon build; pip install . in the venv)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'bumper_mdp'

# The rclpy nodes: ``ros2 run bumper_mdp <name>`` finds them in lib/bumper_mdp.
NODES = {
    'base_sim': 'bumper_mdp.nodes.launcher:base_sim',
    'policy_executor': 'bumper_mdp.nodes.launcher:policy_executor',
    'teleop_recorder': 'bumper_mdp.nodes.launcher:teleop_recorder',
    'learner': 'bumper_mdp.nodes.launcher:learner',
    'scripted_operator': 'bumper_mdp.nodes.launcher:scripted_operator',
    'keyboard_teleop': 'bumper_mdp.nodes.launcher:keyboard_teleop',
    'cmd_vel_mux': 'bumper_mdp.nodes.launcher:cmd_vel_mux',
    'scan_bumper': 'bumper_mdp.nodes.launcher:scan_bumper',
    'hazard_relay': 'bumper_mdp.nodes.launcher:hazard_relay',
    'kobuki_relay': 'bumper_mdp.nodes.launcher:kobuki_relay',
}

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/rooms', glob('config/rooms/*.yaml')),
        # bumper-mdp on the PATH of a colcon install (colcon.pkg lists the hooks)
        ('share/' + package_name + '/bin', ['bin/bumper-mdp']),
        ('share/' + package_name + '/hook', ['resource/cli_path.dsv',
                                             'resource/cli_path.sh']),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'pyyaml', 'matplotlib', 'rosbags'],
    # as ament_python packages declare it: colcon test then runs pytest, not unittest
    extras_require={'test': ['pytest'], 'mujoco': ['mujoco']},
    zip_safe=True,
    maintainer='bumper_mdp maintainers',
    maintainer_email='maintainers@bumper-mdp.invalid',
    description='Learn bumper reactions from teleoperation; hot-swap the learned strategy.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': ['bumper-mdp = bumper_mdp.app.cli:main'] +
        [f'{name} = {target}' for name, target in NODES.items()],
    },
)
