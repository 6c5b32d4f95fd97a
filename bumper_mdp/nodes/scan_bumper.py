"""
``scan_bumper``: virtual bumpers from a laser scan, so a lidar robot uses the package as is.

Subscribes ``scan`` (sensor_msgs/LaserScan, sensor-data QoS: best effort, so it
takes a lidar driver's scan and base_sim's alike). Publishes ``bumper``
(std_msgs/Header, the same contract as a real bumper: one message per new contact,
``frame_id`` the zone's name = the state, ``stamp`` the scan's stamp).

Zones (:mod:`bumper_mdp.robot.scan_zones`): per zone ``zones.<name>.min_angle`` and
``.max_angle`` (rad in the scan's frame, REP 103: 0 ahead, + to the left),
``.distance`` (fires below it, m) and ``.release_distance`` (re-arms above it:
hysteresis), flat or nested in a YAML file as twist_mux's ``topics``. The zones are
the names so configured (sorted), or those ``zone_names`` lists, or by default
``left_bumper`` and ``right_bumper``; a zone configured but not listed is refused.
The defaults fire 8 cm before a 0.17 m robot with its lidar at the centre touches.
``bump_repeat`` (runtime): seconds after which a zone still pressed fires again (0:
never).
"""

from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.common import (
    configured_names, declare_params, EVENTS_QOS, Param, run, subscribe)
from bumper_mdp.nodes.messages import stamp_s
from bumper_mdp.robot.scan_zones import DEFAULT_ZONES, Zone, ZoneDetector

#: A scan longer than this is refused unread (a 0.1 degree lidar has 3,600 beams).
MAX_BEAMS = 100_000


#: Its parameters: the zones' names, then four per zone (``zone_spec``), then this. Not
#: ``zones``: a list by that name and the ``zones.<name>.*`` could not share a YAML file
#: (``ros2 param dump``).
ZONES = Param('zone_names', [''], "zone names (= the states, bumper frame ids); [''] : "
              'those configured as zones.<name>.*, or left_bumper and right_bumper')
REPEAT = Param('bump_repeat', 2.0, 'a zone still pressed fires again after this long (s, 0: '
               'never)', writable=True, float_range=(0.0, 600.0))


def zone_spec(name: str, lo: float, hi: float, distance: float, release: float):
    """Return zone ``name``'s parameters, in :class:`Zone`'s order, with defaults."""
    return tuple(Param(f'zones.{name}.{field}', float(default), doc) for field, default, doc in (
        ('min_angle', lo, 'sector start (rad, + left)'),
        ('max_angle', hi, 'sector end (rad)'),
        ('distance', distance, 'fires when a return is nearer (m)'),
        ('release_distance', release, 're-arms when the nearest return is farther (m)')))


class ScanBumper(Node):
    """Turns scans into bumper events; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('scan_bumper', **kwargs)
        names = self.zone_names(declare_params(self, (ZONES,))[ZONES.name])
        defaults = {d[0]: d for d in DEFAULT_ZONES}
        zones = []
        for name in names:
            spec = zone_spec(*defaults.get(name, (name, -0.5, 0.5, 0.25, 0.30)))
            values = declare_params(self, spec)
            zones.append(Zone(name, *(values[p.name] for p in spec)))
        repeat = declare_params(self, (REPEAT,), apply={'bump_repeat': lambda v: setattr(
            self.detector, 'repeat', v)}.get)['bump_repeat']
        self.detector = ZoneDetector(zones, repeat)
        self.pub = self.create_publisher(Header, 'bumper', EVENTS_QOS)
        subscribe(self, LaserScan, 'scan', self.on_scan, qos_profile_sensor_data)
        self.get_logger().info('zones: ' + ', '.join(
            f'{z.name} [{z.min_angle:.2f}, {z.max_angle:.2f}] rad below {z.distance} m'
            for z in zones))

    def zone_names(self, listed):
        """Return the zones' names: listed, else configured, else the defaults."""
        configured = configured_names(self, 'zones')
        listed = [n for n in listed if n]
        if not listed:
            return configured or [d[0] for d in DEFAULT_ZONES]
        unlisted = sorted(set(configured) - set(listed))
        if unlisted:
            raise InputError(ZONES.name, listed, f'zones configured but not listed: '
                             f'{unlisted} (list them too, or leave {ZONES.name} out)')
        return listed

    def on_scan(self, msg):
        """Fire the zone an obstacle entered, if any."""
        if len(msg.ranges) > MAX_BEAMS:
            raise InputError('scan.ranges', f'{len(msg.ranges)} beams', f'more than '
                             f'{MAX_BEAMS}')
        fired = self.detector.update(stamp_s(msg.header.stamp), msg.angle_min,
                                     msg.angle_increment, msg.ranges, msg.range_min,
                                     msg.range_max)
        if fired is not None:
            self.pub.publish(Header(stamp=msg.header.stamp, frame_id=fired))


def main(args=None):
    """Run the scan_bumper node."""
    return run(ScanBumper, args)


if __name__ == '__main__':
    main()
