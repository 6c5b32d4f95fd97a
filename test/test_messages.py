"""Messages and the records they carry (``nodes.messages``): round trips and refusals."""

import math

from geometry_msgs.msg import Quaternion
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray, Int32MultiArray

from bumper_mdp.io.errors import InputError
from bumper_mdp.nodes.messages import (
    array_from_msg, float_array, labelled_array, reactions_from_msg, reactions_msg, set_yaw,
    strategy_from_msg, strategy_msg, yaw_of)

STATES = ('left_bumper', 'right_bumper')
DECISIONS = ('back_turn_left', 'back_turn_right', 'turn_around')


def test_a_strategy_goes_out_and_comes_back_and_a_bad_one_is_named():
    msg = strategy_msg((2, 0))
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [('state', 2, 2)]
    assert strategy_from_msg(msg, STATES, DECISIONS) == (2, 0)
    with pytest.raises(InputError, match=r"data\[1\].*right_bumper"):
        strategy_from_msg(strategy_msg((0, 3)), STATES, DECISIONS)
    unlabelled = labelled_array(Int32MultiArray, [0, 1], [('decision', 2)])
    with pytest.raises(InputError, match='layout.dim'):
        strategy_from_msg(unlabelled, STATES, DECISIONS)


def test_reactions_keep_their_turns_within_the_limits():
    msg = reactions_msg((math.pi, -math.pi / 2))
    assert reactions_from_msg(msg, STATES) == (math.pi, -math.pi / 2)
    with pytest.raises(InputError, match=r'data\[0\].*turn_limits'):
        reactions_from_msg(msg, STATES, limits=(-2.0, 2.0))
    with pytest.raises(InputError, match=r'data\[1\]'):
        reactions_from_msg(reactions_msg((0.5, math.nan)), STATES)


def test_an_estimate_array_is_row_major_with_its_labels():
    r = np.arange(6.0).reshape(3, 2)  # r_hat[k, i]
    msg = float_array(r, ('decision', 'state'))
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [
        ('decision', 3, 6), ('state', 2, 2)]
    assert array_from_msg(msg, ('decision', 'state')) == r.tolist()
    with pytest.raises(InputError, match='layout.dim'):
        array_from_msg(msg, ('state', 'decision'))
    short = labelled_array(Float64MultiArray, [1.0], [('decision', 3), ('state', 2)])
    with pytest.raises(InputError, match='data'):
        array_from_msg(short, ('decision', 'state'))


def test_a_heading_survives_the_quaternion():
    for yaw in (0.0, 1.0, -2.5, math.pi - 1e-9):
        q = Quaternion()
        set_yaw(q, yaw)
        assert yaw_of(q) == pytest.approx(yaw, abs=1e-12)


def test_a_reaction_result_goes_out_and_comes_back_and_a_bad_ending_is_refused():
    from bumper_mdp.nodes.messages import reaction_result_from_msg, reaction_result_msg
    from bumper_mdp.robot.reactions import ReactionResult, turn_errors_deg
    result = ReactionResult(1.5708, 1.55, 0.1, 1.7, 'timeout')
    msg = reaction_result_msg(1, 0, result)
    assert [d.label for d in msg.layout.dim] == ['field'] and len(msg.data) == 7
    assert reaction_result_from_msg(msg) == (1, 0, result)
    msg.data[6] = 4.0  # no such ending
    with pytest.raises(InputError, match=r'data\[6\]'):
        reaction_result_from_msg(msg)
    cut = ReactionResult(1.5708, 0.2, 0.1, 0.4, 'cut')
    assert turn_errors_deg([result, cut]) == pytest.approx([math.degrees(0.0208)])
