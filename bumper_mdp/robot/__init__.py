"""What a robot does, no rclpy: reactions, cutting presentations, arbitration, scan zones."""
