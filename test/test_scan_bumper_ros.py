"""
Laser-scan virtual bumpers over DDS: base_sim's simulated scan into scan_bumper.

The robot drives straight at a wall. base_sim's own contact bumper is remapped to
``contact``; scan_bumper publishes ``bumper`` from the scan. The virtual bumper must
fire first, with the robot still clear of the wall, and name the right zone.
"""

import time

from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
import pytest
from std_msgs.msg import Header

from bumper_mdp.nodes.common import EVENTS_QOS
from ros_harness import spin_for, spin_until

pytestmark = pytest.mark.ros
NS = '/scan_test'


def test_a_scan_zone_fires_before_the_physical_contact(ros_node, nodes, tmp_path):
    room = tmp_path / 'room.yaml'   # the wall x = 4 is 0.8 m ahead, its nearest point left
    room.write_text('name: near_wall\nwalls: [[0, 0], [4, 0], [4, 4], [0, 4]]\n'
                    'obstacles: []\nstart: [3.2, 2.0, -0.35]\n')
    events = {'bumper': [], 'contact': []}
    pose = []
    subs = [ros_node.create_subscription(Header, f'{NS}/{topic}', lambda m, t=topic: events[
        t].append((m.frame_id, m.stamp.sec + m.stamp.nanosec * 1e-9,
                   pose[-1] if pose else None)), EVENTS_QOS) for topic in events]
    ros_node.create_subscription(Odometry, f'{NS}/odom', lambda m: pose.append(
        m.pose.pose.position.x), 10)
    cmd = ros_node.create_publisher(Twist, f'{NS}/cmd_vel', 10)
    nodes('base_sim', {'room_file': str(room), 'seed': 0, 'scan_rate': 10.0},
          remaps={'__ns': NS, 'bumper': 'contact'})
    nodes('scan_bumper', remaps={'__ns': NS})
    forward = Twist()
    forward.linear.x = 0.2
    # matched before the robot moves, not only started: a busy fresh-clone run lost the
    # left zone's event to a match that came late, and its first event was the right one
    assert spin_until(ros_node, lambda: all(s.get_publisher_count() >= 1 for s in subs)
                      and cmd.get_subscription_count() >= 1, 30)
    spin_for(ros_node, 0.5)  # the nodes' side of the matches

    def contact():
        cmd.publish(forward)
        return bool(events['contact'])
    deadline = time.monotonic() + 30
    while not contact() and time.monotonic() < deadline:
        spin_for(ros_node, 0.05)
    assert events['contact'], 'the robot never reached the wall'
    assert events['bumper'], 'the scan zone never fired'
    zone, t_zone, x_zone = events['bumper'][0]
    _, t_contact, _ = events['contact'][0]
    assert zone == 'left_bumper'  # heading -0.35 rad: the wall's nearest point is left
    assert t_zone < t_contact
    # the wall's nearest point is 4 - x away: the body (0.17 m) is still clear of it
    assert x_zone is not None and 4.0 - x_zone > 0.17
