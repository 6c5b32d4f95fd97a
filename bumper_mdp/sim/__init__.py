"""The simulated worlds behind ``base_sim``: a room, or an abstract Markov chain (no ROS)."""
