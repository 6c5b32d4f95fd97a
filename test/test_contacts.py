"""A robot's bumper reports made into bumps (robot.contacts), without ROS."""

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.robot.contacts import (
    ContactEdges, CREATE3_FRAMES, CREATE3_STATES, KOBUKI_BUMPERS, KOBUKI_STATES, state_map)


def test_a_held_contact_fires_once_and_again_after_a_release_or_a_silence():
    e = ContactEdges(state_map(CREATE3_FRAMES, CREATE3_STATES), release_timeout=0.5)
    assert e.held(0.0, ['bump_front_left']) == ['left_bumper']
    assert e.held(0.1, ['bump_front_left', 'bump_left']) == []   # the same state, held
    assert e.held(0.2, ['bump_left', 'bump_right']) == ['right_bumper']
    assert e.held(0.3, []) == []                                 # all released
    assert e.held(0.4, ['bump_front_center']) == ['left_bumper']
    assert e.held(0.8, ['bump_front_center']) == []              # still reported
    assert e.held(1.5, ['bump_front_center']) == ['left_bumper']  # silent 0.7 s: released
    assert e.held(1.6, ['cliff_front_left']) == []               # not a bump frame
    assert e.unknown(['bump_left', 'x']) == ['x'] and e.unknown(['bump_left']) is None


def test_press_and_release_events_fire_on_the_first_press_of_a_state():
    e = ContactEdges(state_map(KOBUKI_BUMPERS, KOBUKI_STATES), release_timeout=0.0)
    assert e.press(0.0, 'left') == ['left_bumper']
    assert e.press(9.0, 'center') == []       # left still held (no timeout): same state
    e.release('left')
    assert e.press(9.1, 'left') == []         # center still holds left_bumper
    e.release('left')
    e.release('center')
    assert e.press(9.2, 'right') == ['right_bumper']
    assert e.press(9.3, 'nose') == []


def test_the_states_are_one_per_contact_or_the_contacts_names():
    assert state_map(['a', 'b'], ['']) == {'a': 'a', 'b': 'b'}
    with pytest.raises(InputError, match='states'):
        state_map(['a', 'b'], ['x'])
    with pytest.raises(InputError, match='states'):
        state_map(['a', 'b'], ['x', ''])
    with pytest.raises(InputError, match='release_timeout'):
        ContactEdges({}, release_timeout=-1.0)
