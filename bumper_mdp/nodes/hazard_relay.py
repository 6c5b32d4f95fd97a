"""
``hazard_relay``: a Create 3's (TurtleBot 4's) bumper hazards as ``bumper`` events.

Subscribes ``hazard_detection`` (irobot_create_msgs/HazardDetectionVector: the hazards
the robot senses now, published over and over while there are any; best effort, as
the Create 3 publishes it). Only ``BUMP`` detections count; each detection's
``header.frame_id`` (``bump_left``, ``bump_front_left``, ``bump_front_center``,
``bump_front_right``, ``bump_right``) is a contact, mapped to a state by ``frames`` and
``states``. Publishes ``bumper`` (std_msgs/Header, reliable: ``frame_id`` the state,
``stamp`` the detection's): one message per new contact, none while it is held
(:mod:`bumper_mdp.robot.contacts`). A frame not reported for ``release_timeout`` s is
released. Needs the irobot_create_msgs package; without it the node says how to get
it and exits 2.

Tests: test_relays_ros.py (and test_contacts.py for what it does per report).
"""

import sys

from rclpy.node import Node
from std_msgs.msg import Header

from bumper_mdp.nodes.common import (
    BUMPER_QOS, declare_params, EVENTS_QOS, Param, robot_messages, run, subscribe)
from bumper_mdp.nodes.messages import stamp_s
from bumper_mdp.robot.contacts import ContactEdges, CREATE3_FRAMES, CREATE3_STATES, state_map

#: Where the message package comes from.
PACKAGE, INSTALL = 'irobot_create_msgs', 'sudo apt install ros-jazzy-irobot-create-msgs'

PARAMETERS = (
    Param('frames', list(CREATE3_FRAMES), 'the bump frame ids relayed (others are ignored)'),
    Param('states', list(CREATE3_STATES), "the state each of frames is, one per frame ([''] "
          ': the frame ids themselves)'),
    Param('release_timeout', 0.5, 'a frame not reported for this long is released (s)',
          float_range=(0.0, 10.0)),
)


class HazardRelay(Node):
    """Relays a Create 3's bumps to ``bumper``; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('hazard_relay', **kwargs)
        msgs = robot_messages(PACKAGE, INSTALL)
        self.BUMP = msgs.HazardDetection.BUMP
        v = declare_params(self, PARAMETERS)
        self.edges = ContactEdges(state_map(v['frames'], v['states']), v['release_timeout'])
        self.pub = self.create_publisher(Header, 'bumper', EVENTS_QOS)
        subscribe(self, msgs.HazardDetectionVector, 'hazard_detection', self.on_hazards,
                  BUMPER_QOS)  # the Create 3 publishes best effort
        self.said_unknown = set()
        self.get_logger().info('relaying ' + ', '.join(
            f'{f} -> {s}' for f, s in self.edges.state_of.items()))

    def on_hazards(self, msg):
        """Publish a bump for each state a new BUMP detection presses."""
        bumps = [d for d in msg.detections if d.type == self.BUMP]
        frames = [d.header.frame_id for d in bumps]
        unknown = set(self.edges.unknown(frames) or ()) - self.said_unknown
        if unknown:
            self.said_unknown |= unknown
            self.get_logger().warn(f'bump frames {sorted(unknown)} are not in frames: ignored')
        now = self.get_clock().now()
        for state in self.edges.held(now.nanoseconds * 1e-9, frames):
            stamps = [d.header.stamp for d in bumps if self.edges.state_of.get(
                d.header.frame_id) == state] + [msg.header.stamp]
            stamp = next((s for s in stamps if stamp_s(s) > 0.0), now.to_msg())
            self.pub.publish(Header(stamp=stamp, frame_id=state))


def main(args=None):
    """Run the hazard_relay node."""
    return run(HazardRelay, args)


if __name__ == '__main__':
    sys.exit(main())
