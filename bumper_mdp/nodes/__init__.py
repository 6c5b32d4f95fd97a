"""
The rclpy nodes; each module is one node class and its ``main(args=None)``.

``launcher`` holds the executables' entry points, which run those ``main``.
"""
