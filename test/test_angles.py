"""Turn angles (``mdp.angles``): wrapping to [-pi, pi) and one distinct angle per decision."""

import math

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.angles import check_turn_angles, wrap_angle

DECISIONS = ('back_turn_left', 'back_turn_right')


@pytest.mark.parametrize('a, wrapped', [
    (0.0, 0.0), (math.pi, -math.pi), (-math.pi, -math.pi), (3 * math.pi / 2, -math.pi / 2),
    (-3 * math.pi / 2, math.pi / 2), (4 * math.pi + 0.5, 0.5)])
def test_wrap_angle_lands_in_the_half_open_circle(a, wrapped):
    assert wrap_angle(a) == pytest.approx(wrapped)
    assert -math.pi <= wrap_angle(a) < math.pi


def test_one_finite_distinct_angle_per_decision_is_taken_as_floats():
    assert check_turn_angles(['1.5', -1.5], DECISIONS) == [1.5, -1.5]


@pytest.mark.parametrize('angles, field', [
    ([1.0], 'turn_angles'), ('ab', 'turn_angles'), ([None, 1.0], 'turn_angles'),
    ([1.0, math.inf], r'turn_angles\[1\]'), ([1.0, 4.0], r'turn_angles\[1\]'),
    ([math.pi, -math.pi], r'turn_angles\[1\]'),  # one turn, wrapped: not told apart
    ([1.0, 1.0 + 1e-4], r'turn_angles\[1\]')])
def test_a_bad_list_is_refused_naming_the_field(angles, field):
    with pytest.raises(InputError, match=field):
        check_turn_angles(angles, DECISIONS)
