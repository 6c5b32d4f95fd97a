"""Presentation records and lines: what a message or a file line may hold, refused by name."""

import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import load_obj, parse_line, presentation_id
from conftest import NAMES

GOOD = '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'


@pytest.mark.parametrize('text, field', [
    ('[' * 100000 + ']' * 100000, 'json'),              # RecursionError before
    (GOOD + '"payoff":' + '9' * 401 + '}', 'payoff'),   # OverflowError before
    (GOOD + '"payoff":1,"index":' + '7' * 5000 + '}', 'json'),  # ValueError before
    (GOOD + '"payoff":true}', 'payoff'),
    (GOOD + '"payoff":NaN}', 'payoff'),
    ('{"states":[["x"]],"decisions":[],"payoff":1}', 'states[0]'),
])
def test_killer_messages_are_input_errors_naming_the_field(text, field):
    with pytest.raises(InputError) as e:
        parse_line(text, *NAMES)
    assert e.value.field == field
    assert len(str(e.value)) < 400  # the value is cut, not logged whole


@pytest.mark.parametrize('extra, field', [
    ({'session': 3, 'index': 0}, 'session'), ({'session': None, 'index': 0}, 'session'),
    ({'session': '', 'index': 0}, 'session'), ({'session': 's', 'index': 1.0}, 'index'),
    ({'session': 's', 'index': '1'}, 'index'), ({'session': 's', 'index': True}, 'index'),
    ({'session': 's', 'index': -1}, 'index'), ({'session': 's', 'index': 2**60}, 'index'),
    ({'session': 's', 'run': 5, 'index': 0}, 'run'), ({'index': 0}, 'session')])
def test_presentation_ids_are_validated_strictly(extra, field):
    with pytest.raises(InputError) as e:
        presentation_id(extra)
    assert e.value.field == field


def test_load_obj_refuses_deep_nesting_without_recursing_forever():
    with pytest.raises(InputError, match='nested too deeply'):
        load_obj('{"a":' * 100000 + '1' + '}' * 100000)
