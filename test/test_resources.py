"""Shipped files (``io.resources``): the checkout's own, else the ament index's."""

import pytest

from bumper_mdp.io import resources
from bumper_mdp.io.errors import InputError


def test_a_source_checkout_uses_its_own_config(monkeypatch, tmp_path):
    (tmp_path / 'config').mkdir()
    (tmp_path / 'package.xml').write_text('<package/>')
    (tmp_path / 'config' / 'room.yaml').write_text('walls: []\n')
    monkeypatch.setattr(resources, '_SOURCE', tmp_path)
    assert resources.share_dir() == tmp_path
    assert resources.config_path('room.yaml') == tmp_path / 'config' / 'room.yaml'
    with pytest.raises(InputError, match='not found in') as e:
        resources.config_path('nothing.yaml')
    assert e.value.field == 'config' and e.value.value == 'nothing.yaml'


def test_installed_it_is_found_through_the_ament_index(monkeypatch, tmp_path):
    from ament_index_python.packages import get_package_share_directory
    monkeypatch.setattr(resources, '_SOURCE', tmp_path)  # no checkout there
    assert str(resources.share_dir()) == get_package_share_directory('bumper_mdp')
    assert (resources.config_dir() / 'bumper_mdp.yaml').is_file()


def test_with_no_index_and_no_prefix_of_its_own_it_says_what_to_source(monkeypatch, tmp_path):
    monkeypatch.setattr(resources, '_SOURCE', tmp_path)
    monkeypatch.setattr(resources, '_own_prefix', lambda: None)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path / 'nowhere'))
    with pytest.raises(InputError, match='source install/setup.bash') as e:
        resources.share_dir()
    assert e.value.field == 'AMENT_PREFIX_PATH'
