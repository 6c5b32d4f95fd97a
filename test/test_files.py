"""Reading YAML (``io.files``): every file that cannot be taken is one error naming it."""

import pytest

from bumper_mdp.io import files
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.files import read_yaml


def test_a_plain_file_is_read(tmp_path):
    path = tmp_path / 'room.yaml'
    path.write_text('walls: [[0, 0], [1, 0], [1, 1]]\nstart: [0.5, 0.5, 0]\n')
    assert read_yaml(path, 'room_file') == {'walls': [[0, 0], [1, 0], [1, 1]],
                                            'start': [0.5, 0.5, 0]}


@pytest.mark.parametrize('content, reason', [
    (None, 'No such file'), (b'a: [1, 2\n', 'not valid YAML'), (b'\xff\xfe\x00', 'not UTF-8'),
    (b'a: &x [1]\nb: *x\n', 'aliases'), (b'[' * 60 + b']' * 60, 'nested deeper than 50')])
def test_what_cannot_be_taken_is_refused_naming_the_field_and_the_file(
        tmp_path, content, reason):
    path = tmp_path / 'model.yaml'
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError, match=reason) as e:
        read_yaml(path, 'model_file')
    assert e.value.field == 'model_file' and e.value.value == str(path)


def test_a_file_larger_than_a_model_can_be_is_not_read(tmp_path, monkeypatch):
    monkeypatch.setattr(files, 'MAX_BYTES', 10)
    path = tmp_path / 'big.yaml'
    path.write_text('a: ' + '1' * 20)
    with pytest.raises(InputError, match='more than a model or a room'):
        read_yaml(path, 'model_file')
