"""Records and files, no rclpy: presentations, the journal, YAML, MCAP bags, shipped files."""
