"""Context states: what is observed at a bump, binned, and the states it makes."""

import math

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.context import (CONTEXT_KINDS, ContextStates, ContextTracker,
                                    forward_path, Observation, SHORT_LEG)

ZONES = ('left_bumper', 'right_bumper')


def test_none_is_the_zones_themselves():
    s = ContextStates.of(ZONES)
    assert s.m == 2 and s.names == ZONES
    assert s.state(Observation(1, 0.1, 0)) == 1 and s.zone(1) == 1 and s.label(1) == ''


def test_short_leg_states_are_named_and_numbered_zone_major():
    s = ContextStates.of(ZONES, 'short_leg')
    assert s.names == ('left_bumper|short', 'left_bumper|long',
                       'right_bumper|short', 'right_bumper|long')
    assert s.state(Observation(0, SHORT_LEG - 0.01)) == 0
    assert s.state(Observation(0, SHORT_LEG)) == 1
    assert s.state(Observation(1, 0.0)) == 2
    assert s.state(Observation(1, None)) == 3  # unknown: long
    assert [s.zone(i) for i in range(4)] == [0, 0, 1, 1]
    assert s.spread([0.5, -0.5]) == (0.5, 0.5, -0.5, -0.5)


def test_previous_zone_with_short_leg_has_every_combination():
    s = ContextStates.of(ZONES, 'previous_zone_short_leg')
    assert s.m == 8 and len(set(s.names)) == 8
    assert s.names[s.state(Observation(1, 5.0, 0))] == 'right_bumper|after_left_bumper|long'
    # the first bump has no zone before it: its own
    assert s.names[s.state(Observation(0, 0.5, None))] == \
        'left_bumper|after_left_bumper|short'
    assert sorted(s.state(Observation(z, leg, p)) for z in (0, 1) for p in (0, 1)
                  for leg in (0.0, 9.0)) == list(range(8))


def test_bad_kinds_and_observations_are_refused_by_name():
    with pytest.raises(InputError, match="context: .*short_leg.*'sideways'"):
        ContextStates.of(ZONES, 'sideways')
    s = ContextStates.of(ZONES, 'previous_zone')
    for o, field in ((Observation(2), 'zone'), (Observation(0, 1.0, 5), 'previous_zone'),
                     (Observation(0, float('nan')), 'leg')):
        with pytest.raises(InputError, match=field):
            s.state(o)
    with pytest.raises(InputError, match='per_zone'):
        s.spread([1.0])
    assert set(CONTEXT_KINDS) >= {'none', 'short_leg', 'previous_zone'}


def test_the_tracker_counts_a_leg_as_the_forward_path_since_the_bump_before():
    t = ContextTracker()
    t.moved(5.0)  # before any bump: the leg is unknown
    assert t.bumped(0) == Observation(0, None, None)
    t.moved(-0.3)  # no forward path
    t.moved(0.4)
    t.moved(1.0)
    assert t.bumped(1) == Observation(1, 1.4, 0)
    # a bump during the reaction: a leg of nothing
    assert t.bumped(1) == Observation(1, 0.0, 1)


def test_forward_path_counts_only_moves_along_the_heading():
    assert forward_path((0, 0, 0), (0.3, 0.4, 0.1)) == pytest.approx(0.5)
    assert forward_path((0, 0, 0), (-0.3, 0.0, 0.0)) == 0.0  # a back-up
    assert forward_path((1, 1, math.pi / 2), (1, 1.2, 0.0)) == pytest.approx(0.2)
    assert forward_path((1, 1, math.pi / 2), (1, 1.0, 1.0)) == 0.0  # a turn in place


def test_the_zone_of_each_state_is_read_from_its_name():
    from bumper_mdp.mdp.context import zones_of
    s = ContextStates.of(ZONES, 'previous_zone_short_leg')
    assert zones_of(s.names) == s.zones_of_states == (0, 0, 0, 0, 1, 1, 1, 1)
    assert zones_of(ZONES) == (0, 1)


def test_zones_named_left_and_right_are_each_other_s_mirror_images():
    from bumper_mdp.mdp.context import mirror_zone, mirrors_of, shared_mirrors_of
    s = ContextStates.of(ZONES, 'short_leg')
    assert s.mirrors == (2, 3, 0, 1) == mirrors_of(s.names)  # same context, other zone
    assert s.shared_mirrors == s.mirrors and ContextStates.of(ZONES).shared_mirrors is None
    assert shared_mirrors_of(ZONES) is None and shared_mirrors_of(s.names) == s.mirrors
    lidar = ContextStates.of(('front_left', 'front', 'front_right'))
    assert lidar.mirrors == (2, None, 0)  # the front is its own image: not shared
    assert mirror_zone('bump_front_left') == 'bump_front_right'
    assert mirror_zone('leftover') == 'leftover'  # whole words only
