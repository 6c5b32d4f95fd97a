"""Virtual bumpers from a laser scan (robot.scan_zones) and the simulated scan."""

import math

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.robot.scan_zones import DEFAULT_ZONES, Zone, ZoneDetector
from bumper_mdp.sim.room import load_room, RoomWorld
from conftest import ROOT

N = 360
INC = 2 * math.pi / N


def scan(obstacles, far=math.inf):
    """360 beams from 0 rad; ``obstacles`` maps a bearing (deg) to a range."""
    r = np.full(N, far)
    for deg, d in obstacles.items():
        r[deg % N] = d
    return 0.0, INC, r.tolist(), 0.12, 3.5


def detector(repeat=2.0):
    return ZoneDetector([Zone(*d) for d in DEFAULT_ZONES], repeat)


def test_a_zone_fires_once_below_its_distance_and_rearms_past_release():
    z = detector(repeat=0.0)
    assert z.update(0.0, *scan({10: 0.40})) is None
    assert z.update(0.2, *scan({10: 0.24})) == 'left_bumper'
    assert z.update(0.4, *scan({10: 0.22})) is None          # still pressed
    assert z.update(0.6, *scan({10: 0.27})) is None          # between: still held
    assert z.update(0.8, *scan({10: 0.24})) is None
    assert z.update(1.0, *scan({10: 0.31})) is None          # released
    assert z.update(1.2, *scan({350: 0.20})) == 'right_bumper'  # -10 deg: the right


def test_a_pressed_zone_repeats_and_the_nearest_wins():
    z = detector(repeat=1.0)
    assert z.update(0.0, *scan({5: 0.24, 355: 0.20})) == 'right_bumper'
    assert z.update(0.5, *scan({5: 0.24, 355: 0.20})) is None
    assert z.update(1.0, *scan({5: 0.24, 355: 0.20})) == 'right_bumper'


def test_invalid_returns_are_no_obstacle_and_a_bad_scan_changes_nothing():
    z = detector()
    for d in (math.nan, math.inf, 0.05, 9.0):  # NaN, no return, below min, beyond max
        assert z.update(0.0, *scan({10: d})) is None
    with pytest.raises(InputError, match='angle_increment'):
        z.update(0.0, 0.0, math.nan, [0.2] * 10, 0.12, 3.5)
    with pytest.raises(InputError, match='angle_increment'):
        z.update(0.0, 0.0, 0.0, [0.2] * 10, 0.12, 3.5)
    # a negative range_min makes no reading valid (REP 117): -0.1 fired a bump
    with pytest.raises(InputError, match='scan.range_min'):
        z.update(0.0, 0.0, INC, [-0.1] * N, -1.0, 3.5)
    with pytest.raises(InputError, match='scan.range_min'):
        z.update(0.0, 0.0, INC, [0.2] * N, 0.5, 0.3)
    assert not any(zone.pressed for zone in z.zones)
    # a scan whose beams start behind the robot still finds the front
    assert z.update(1.0, -math.pi, INC, [math.inf] * 170 + [0.2] + [math.inf] * 189,
                    0.12, 3.5) == 'right_bumper'


@pytest.mark.parametrize('args, field', [
    (('z', 0.5, 0.2, 0.25, 0.3), 'max_angle'), (('z', 0.0, 0.5, -0.1, 0.3), 'distance'),
    (('z', 0.0, 0.5, 0.3, 0.2), 'release_distance'), (('z', 0.0, math.nan, 0.3, 0.4),
                                                      'max_angle')])
def test_bad_zones_name_the_parameter(args, field):
    with pytest.raises(InputError, match=f'zones.z.{field}'):
        Zone(*args)


def test_the_simulated_scan_sees_the_walls_per_rep_103():
    w = RoomWorld(load_room(ROOT / 'config' / 'rooms' / 'square.yaml'),
                  np.random.default_rng(0))
    w.x, w.y, w.theta = 1.0, 2.0, math.pi / 2   # facing +y
    r = w.scan(360, 0.12, 3.5)
    assert r[0] == pytest.approx(2.0)     # ahead: the wall at y = 4
    assert r[90] == pytest.approx(1.0)    # to the left (+90 deg): the wall at x = 0
    assert r[270] == pytest.approx(3.0)   # to the right: x = 4
    assert r[45] == pytest.approx(math.sqrt(2))  # ahead-left: the wall x = 0 at y = 3
    assert math.isinf(w.scan(360, 0.12, 2.5)[270])  # beyond range_max: no return
