"""The worlds without ROS: kinematics, contact and bumper zones, coverage, Markov world."""

import math

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.sim.markov_world import MarkovWorld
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


def test_markov_world_follows_the_chain(table1):
    rng = np.random.default_rng(4)
    w = MarkovWorld(table1, [math.pi / 2, -math.pi / 2], rng)
    steps, bumped = [], None
    for _ in range(200000):
        if bumped is None:
            bumped = w.step(0.3, 0.0, 0.05)
            if bumped is not None:
                turn = 0
            continue
        if turn < 10:  # react: turn ~ +90 deg (decision 1) in 10 steps
            w.step(0.0, math.pi / 2 / 0.5, 0.05)
            turn += 1
            continue
        x0, y0 = w.x, w.y
        nxt = w.step(0.3, 0.0, 0.05)
        i, k, j, payoff = w.last_step
        assert table1.states[i] == bumped and k == 0
        # the payoff R[k, i, j] shows up as forward travel, in one step that ends at
        # the next bump, in state j
        assert math.hypot(w.x - x0, w.y - y0) == pytest.approx(payoff)
        assert payoff == table1.R[k, i, j] and nxt == table1.states[j] and w.in_contact
        steps.append((i, j))
        bumped, turn = nxt, 0
        if len(steps) == 3000:
            break
    # empirical P[k=1, i=1, j=1] against Table 1's 0.05
    from_1 = [j for i, j in steps if i == 0]
    assert np.mean(np.array(from_1) == 0) == pytest.approx(0.05, abs=0.03)
    from_2 = [j for i, j in steps if i == 1]
    assert np.mean(np.array(from_2) == 0) == pytest.approx(0.19, abs=0.04)


def test_markov_world_ignores_forward_pushes_before_the_reaction(table1):
    w = MarkovWorld(table1, [1.0, -1.0], np.random.default_rng(0))
    while w.step(0.3, 0.0, 0.05) is None:
        pass
    for _ in range(5):  # an executor that has not seen the bump yet keeps pushing
        assert w.step(0.3, 0.0, 0.05) is None
    assert w.in_contact and w.last_step is None


def test_markov_world_reaction_shorter_than_a_step_does_not_deadlock(table1):
    # back-up and turn commands both arrive between two steps; only forward is sampled
    w = MarkovWorld(table1, [1.0, -1.0], np.random.default_rng(0))
    while w.step(0.3, 0.0, 0.05) is None:
        pass
    w.command(-0.2, 0.0)
    w.command(0.0, 4.0)
    w.command(0.3, 0.0)
    assert w.step(0.3, 0.0, 0.05) is not None  # the leg, and at its end the next bump
    assert w.in_contact and w.last_step is not None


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
