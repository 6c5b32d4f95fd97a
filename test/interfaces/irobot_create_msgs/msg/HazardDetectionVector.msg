# Every hazard the robot senses now.
std_msgs/Header header
irobot_create_msgs/HazardDetection[] detections
