"""
Virtual bumpers from a laser scan (no ROS): named angular zones with hysteresis.

A zone is a sector of bearings ``[min_angle, max_angle]`` (rad, REP 103: 0 straight
ahead, counter-clockwise positive, so the left of the robot is positive) and a
distance: it fires when the nearest valid return in its sector comes closer than
``distance``, and re-arms only once that return is farther than
``release_distance`` (hysteresis: a wall at the threshold does not fire on every
scan). While it stays pressed it fires again every ``repeat`` s (0: never), as
base_sim's bumpers do when the robot keeps pushing. When several zones fire in one
scan the nearest one wins: one bump per scan, like one bumper contact.

Returns follow REP 117: -inf is an obstacle nearer than the sensor can measure (read
as range 0); a range outside ``[range_min, range_max]``, +inf (no return) or NaN is
no obstacle.
"""

from dataclasses import dataclass
import math
from typing import Any, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from bumper_mdp.io.errors import InputError

#: The defaults: two front bumpers for a robot of radius ~0.17 m with its lidar at the
#: centre (a TurtleBot 3's LDS): each fires 8 cm before the body would touch.
DEFAULT_ZONES = (('left_bumper', 0.0, math.pi / 2, 0.25, 0.30),
                 ('right_bumper', -math.pi / 2, 0.0, 0.25, 0.30))


@dataclass
class Zone:
    """One virtual bumper."""

    name: str
    min_angle: float         # rad
    max_angle: float         # rad
    distance: float          # m: fires below this
    release_distance: float  # m: re-arms above this
    pressed: bool = False
    last_event: float = -math.inf

    def __post_init__(self) -> None:
        for field in ('min_angle', 'max_angle', 'distance', 'release_distance'):
            if not math.isfinite(getattr(self, field)):
                raise InputError(f'zones.{self.name}.{field}', getattr(self, field),
                                 'must be finite')
        if not -math.pi <= self.min_angle < self.max_angle <= math.pi:
            raise InputError(f'zones.{self.name}.max_angle', self.max_angle,
                             f'must be above min_angle ({self.min_angle}), both in '
                             '[-pi, pi]')
        if self.distance <= 0.0:
            raise InputError(f'zones.{self.name}.distance', self.distance, 'must be > 0')
        if self.release_distance < self.distance:
            raise InputError(f'zones.{self.name}.release_distance', self.release_distance,
                             f'must be >= distance ({self.distance})')


def wrap(a: Any) -> np.ndarray:
    """Wrap bearings to [-pi, pi)."""
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


class ZoneDetector:
    """Feed scans with :meth:`update`; it returns the zone that fires, if any."""

    def __init__(self, zones: Iterable['Zone'], repeat: float = 2.0) -> None:
        self.zones = list(zones)
        names = [z.name for z in self.zones]
        if not names or len(set(names)) != len(names):
            raise InputError('zones', names, 'must be one or more distinct names')
        self.repeat = float(repeat)

    def nearest(self, angle_min: float, angle_increment: float, ranges: Sequence[float],
                range_min: float, range_max: float) -> List[float]:
        """Return each zone's nearest valid return (inf: none), validating the scan."""
        for field, v in (('angle_min', angle_min), ('angle_increment', angle_increment),
                         ('range_min', range_min), ('range_max', range_max)):
            if not math.isfinite(v):
                raise InputError(f'scan.{field}', v, 'must be finite')
        if range_min < 0.0 or range_max < range_min:
            # a distance is never negative: such a scan has no valid reading (REP 117)
            raise InputError('scan.range_min', range_min, f'must be within 0..range_max '
                             f'({range_max})')
        if angle_increment == 0.0 and len(ranges) > 1:
            raise InputError('scan.angle_increment', angle_increment, 'must not be 0')
        r = np.asarray(ranges, dtype=float)
        bearing = wrap(angle_min + angle_increment * np.arange(r.size))
        too_close = np.isneginf(r)  # REP 117: something nearer than range_min
        r = np.where(too_close, 0.0, r)
        with np.errstate(invalid='ignore'):
            valid = too_close | (np.isfinite(r) & (r >= range_min) & (r <= range_max))
        out: List[float] = []
        for z in self.zones:
            inside = valid & (bearing >= z.min_angle) & (bearing <= z.max_angle)
            out.append(float(r[inside].min()) if inside.any() else math.inf)
        return out

    def update(self, t: float, angle_min: float, angle_increment: float,
               ranges: Sequence[float], range_min: float, range_max: float) -> Optional[str]:
        """Take one scan stamped ``t`` (s); returns the name of the zone that fires."""
        near = self.nearest(angle_min, angle_increment, ranges, range_min, range_max)
        fired: List[Tuple[float, Zone]] = []
        for z, d in zip(self.zones, near):
            if z.pressed and d > z.release_distance:
                z.pressed = False
            if d < z.distance:
                if not z.pressed:
                    fired.append((d, z))
                elif self.repeat > 0.0 and t - z.last_event >= self.repeat:
                    fired.append((d, z))
        if not fired:
            return None
        d, z = min(fired, key=lambda x: x[0])
        for _, other in fired:
            other.pressed = True  # the nearer one reports; the others are held too
            other.last_event = t
        return z.name
