"""
bumper_mdp: learn a robot's bumper reactions from teleoperation, act on them live.

The maths lives in :mod:`bumper_mdp.core` (no ROS import), the simulated worlds in
:mod:`bumper_mdp.sim` (no ROS import), and the rclpy nodes in :mod:`bumper_mdp.nodes`.
"""

__version__ = '0.1.0'
