"""
bumper_mdp: learn a robot's bumper reactions from teleoperation, act on them live.

Layers, each importing only those before it: :mod:`bumper_mdp.io` (records and files),
:mod:`bumper_mdp.mdp` (the maths), :mod:`bumper_mdp.robot` (robot behaviour),
:mod:`bumper_mdp.sim` (simulated worlds), none of them importing rclpy; then
:mod:`bumper_mdp.nodes` (the rclpy nodes), :mod:`bumper_mdp.app` (the command line and
the demo) and :mod:`bumper_mdp.bench`.
"""

__version__ = '0.1.0'
