"""The room world without ROS: kinematics, contact and bumper zones, coverage, rooms."""

import math

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.sim.room import load_room, room_from_dict, RoomWorld
from conftest import ROOT

SQUARE = {'walls': [[0, 0], [4, 0], [4, 4], [0, 4]], 'start': [2, 2, 0]}


def world(heading=0.0, data=SQUARE, x=2.0, y=2.0):
    w = RoomWorld(room_from_dict(data), np.random.default_rng(0), start_jitter=0.0)
    w.x, w.y, w.theta = x, y, heading
    return w


def test_straight_and_turning_kinematics():
    w = world()
    w.step(0.5, 0.0, 1.0)
    assert (w.x, w.y) == pytest.approx((2.5, 2.0))
    w.step(0.0, math.pi / 2, 1.0)  # turn in place
    assert (w.x, w.y) == pytest.approx((2.5, 2.0)) and w.theta == pytest.approx(math.pi / 2)
    # an arc of radius 0.5 for a quarter turn: (2.5, 2) -> (2.0, 2.5)
    w.step(0.5 * math.pi / 2, math.pi / 2, 1.0)
    assert (w.x, w.y) == pytest.approx((2.0, 2.5), abs=1e-3)


@pytest.mark.parametrize('heading, bumper', [(0.3, 'right_bumper'), (-0.3, 'left_bumper')])
def test_contact_fires_the_side_that_touches_and_stops(heading, bumper):
    # driving at the east wall (x = 4) turned a little: the wall is on the other side
    w = world(heading)
    fired = [w.step(0.5, 0.0, 0.02) for _ in range(400)]
    hits = [f for f in fired if f]
    assert hits == [bumper]  # once, on the new contact only
    assert w.x < 4.0 - w.radius + 1e-9 and w.x > 4.0 - w.radius - 0.02
    assert w.v == 0.0


def test_backing_away_then_returning_fires_again_and_rear_contact_never_fires():
    w = world(0.0)
    while not w.step(0.5, 0.0, 0.02):
        pass
    for _ in range(20):
        assert w.step(-0.2, 0.0, 0.05) is None
    assert any(w.step(0.5, 0.0, 0.02) for _ in range(100))
    w2 = world(math.pi)  # back into the east wall from facing west: no front bumper
    assert not any(w2.step(-0.5, 0.0, 0.02) for _ in range(400))
    assert w2.x <= 4.0 - w2.radius + 1e-9


def test_obstacles_block_and_rooms_load():
    room = load_room(ROOT / 'config' / 'rooms' / 'furnished.yaml')
    assert len(room.obstacles) == 3 and not room.contains(2.5, 1.5)
    w = RoomWorld(room, np.random.default_rng(1))
    for _ in range(20000):
        w.step(0.3, 0.0 if not w.in_contact else 1.0, 0.02)
        assert room.contains(w.x, w.y)
        assert room.nearest(w.x, w.y)[0] >= w.radius - 1e-9


def test_coverage_counts_swept_area_once():
    w = world(0.0, x=1.0)
    a0 = w.coverage.area
    assert a0 == pytest.approx(math.pi * w.radius ** 2, rel=0.15)
    w.step(0.5, 0.0, 2.0)  # 1 m straight: about 1 m x diameter more
    assert w.coverage.area - a0 == pytest.approx(2 * w.radius, rel=0.15)
    w.step(-0.5, 0.0, 2.0)  # back over the same strip: nothing new
    assert w.coverage.area - a0 == pytest.approx(2 * w.radius, rel=0.15)


def test_bad_room_names_the_field():
    with pytest.raises(InputError, match='start'):
        room_from_dict(dict(SQUARE, start=[9, 9, 0]))
    with pytest.raises(InputError, match=r'obstacles\[0\]'):
        room_from_dict(dict(SQUARE, obstacles=[[[1, 1], [2, 2]]]))


def test_the_room_start_heading_is_honoured():
    from bumper_mdp.io.resources import config_path
    room = load_room(config_path('rooms/furnished.yaml'))
    for seed in range(10):
        w = RoomWorld(room, np.random.default_rng(seed))
        assert abs(w.theta - room.start[2]) <= 0.3


def test_a_room_switch_that_cannot_place_the_robot_changes_nothing():
    square = load_room(ROOT / 'config' / 'rooms' / 'square.yaml')
    w = RoomWorld(square, np.random.default_rng(0))
    # furniture where the robot is, and the new start hard against a wall
    moved = room_from_dict({'walls': [[0, 0], [4, 0], [4, 4], [0, 4]],
                            'obstacles': [[[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]]],
                            'start': [0.1, 3.0, 0.0]})
    before = (w.room, w.x, w.y, w.theta)
    with pytest.raises(InputError, match='start'):
        w.switch(moved)
    assert (w.room, w.x, w.y, w.theta) == before
