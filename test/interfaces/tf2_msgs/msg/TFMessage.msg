# The transforms of one instant (tf2_msgs, the type of /tf and /tf_static).
geometry_msgs/TransformStamped[] transforms
