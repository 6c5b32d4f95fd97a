"""The rclpy nodes; each module is one node class and its ``main(args=None)``."""
