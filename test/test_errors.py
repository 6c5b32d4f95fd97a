"""Errors on bad input (``io.errors``): the field, the value shown short, loggable text."""

import pytest

from bumper_mdp.io.errors import bytes_over, InputError, loggable, MultichainError, shown


def test_an_input_error_names_the_field_the_reason_and_the_value():
    e = InputError('topics.executor.priority', -3, 'must be >= 0')
    assert str(e) == 'topics.executor.priority: must be >= 0 (got -3)'
    assert (e.field, e.value, e.reason) == ('topics.executor.priority', -3, 'must be >= 0')
    assert isinstance(e, ValueError)


def test_a_hostile_value_is_shown_short_and_never_raises():
    assert shown('x' * 1000).endswith('... (1002 chars)') and len(shown('x' * 1000)) < 160
    assert shown([1, 2]) == '[1, 2]'

    class Bad:
        def __repr__(self):
            raise RuntimeError('no')
    assert shown(Bad()) == '<Bad>'


def test_a_log_line_is_cut_and_a_lone_surrogate_escaped():
    assert loggable('a' * 400).endswith('... (400 chars)')
    line = loggable('bad \ud800 char')
    line.encode('utf-8')  # would raise on the surrogate itself
    assert '\\ud800' in line


@pytest.mark.parametrize('text, limit, over', [
    ('abc', 3, None), ('abcd', 3, 4), ('é' * 2, 3, 4), ('\ud800', 2, 3), ('\ud800', 3, None)])
def test_bytes_over_counts_utf8_bytes_only_past_the_limit(text, limit, over):
    assert bytes_over(text, limit) == over


def test_a_multichain_strategy_is_said_with_1_based_numbers():
    e = MultichainError((0, 1), [{1}, {0}])
    assert e.strategy == (0, 1) and e.classes == [[1], [0]]
    assert str(e).startswith('strategy (1, 2) has 2 closed classes of states ({2}; {1})')
