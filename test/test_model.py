"""Model files: loading, validation with one-line errors naming the field."""

import numpy as np
import pytest
import yaml

from bumper_mdp.io.errors import ModelError
from bumper_mdp.mdp.model import load_model, model_from_dict, save_model


def base():
    return {'states': ['a', 'b'], 'decisions': ['x', 'y'],
            'P': [[[0.5, 0.5], [0.1, 0.9]], [[1.0, 0.0], [0.0, 1.0]]],
            'R': [[[1, 2], [3, 4]], [[5, 6], [7, 8]]]}


def test_table1_loads_with_paper_names_and_r(table1):
    assert table1.states == ('left_bumper', 'right_bumper')
    assert table1.decisions == ('back_turn_left', 'back_turn_right')
    # r[k, i] = sum_j P R, e.g. r[1,1] = 0.05*45 + 0.95*79
    assert table1.r[0, 0] == pytest.approx(0.05 * 45 + 0.95 * 79)
    assert table1.r[1, 1] == pytest.approx(0.48 * 93 + 0.52 * 45)
    assert table1.start.tolist() == [0.5, 0.5]


@pytest.mark.parametrize('change, field', [
    (lambda d: d['P'][0][1].__setitem__(0, 0.2), 'P[0][1]'),        # row sums to 1.1
    (lambda d: d['P'][1][0].__setitem__(0, float('nan')), 'P[1][0][0]'),
    (lambda d: d['R'][0][0].__setitem__(1, float('inf')), 'R[0][0][1]'),
    (lambda d: d.__setitem__('P', [[[1.0]]]), 'P'),
    (lambda d: d.__setitem__('states', ['a', 'a']), 'states'),
    (lambda d: d.__setitem__('decisions', []), 'decisions'),
    (lambda d: d.pop('R'), 'R'),
    (lambda d: d.__setitem__('start', [0.7, 0.7]), 'start'),
    (lambda d: d.__setitem__('P', [[[1.5, -0.5], [0.1, 0.9]], [[1, 0], [0, 1]]]),
     'P[0][0][1]'),
    (lambda d: d.__setitem__('colour', 'red'), 'colour'),
])
def test_bad_model_names_field(change, field):
    d = base()
    change(d)
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    assert e.value.field == field
    assert '\n' not in str(e.value)


def test_row_sum_tolerance_is_1e9():
    d = base()
    d['P'][0][0] = [0.5, 0.5 + 5e-10]
    model_from_dict(d)
    d['P'][0][0] = [0.5, 0.5 + 5e-9]
    with pytest.raises(ModelError):
        model_from_dict(d)


def test_file_round_trip_and_error_names_the_file(tmp_path):
    m = model_from_dict(base())
    path = tmp_path / 'm.yaml'
    save_model(m, path)
    again = load_model(path)
    assert np.array_equal(again.P, m.P) and again.states == m.states
    bad = base()
    bad['P'][0][0] = [0.9, 0.9]
    path.write_text(yaml.safe_dump(bad))
    with pytest.raises(ModelError, match=r'm\.yaml: P\[0\]\[0\]'):
        load_model(path)
    with pytest.raises(ModelError, match='not valid YAML'):
        path.write_text('states: [a, b\n')
        load_model(path)


def test_model_arrays_are_read_only(table1):
    with pytest.raises(ValueError):
        table1.P[0, 0, 0] = 1.0


def test_a_model_file_with_a_context_names_its_zones_and_has_their_states(tmp_path):
    P = [[[0.25] * 4 for _ in range(4)] for _ in range(2)]
    R = [[[1.0] * 4 for _ in range(4)] for _ in range(2)]
    data = {'states': ['left_bumper', 'right_bumper'], 'context': 'short_leg',
            'decisions': ['back_turn_left', 'back_turn_right'], 'P': P, 'R': R}
    path = tmp_path / 'context.yaml'
    path.write_text(yaml.safe_dump(data))
    model = load_model(str(path))
    assert model.m == 4 and model.states[1] == 'left_bumper|long'
    assert model.zones == ('left_bumper', 'right_bumper')
    again = model_from_dict(model.to_dict())
    assert again.states == model.states and again.to_dict() == model.to_dict() == \
        dict(data, P=P, R=R)
    with pytest.raises(ModelError, match='P'):  # the arrays are over the states
        model_from_dict(dict(data, P=P[0][:2]))
    with pytest.raises(ModelError, match='context'):
        model_from_dict(dict(data, context='sideways'))
