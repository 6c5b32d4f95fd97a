"""``bumper-mdp teach`` without DDS (``app.teach``): the nodes' settings, bad options."""

import pytest

from bumper_mdp.app.cli import main
from bumper_mdp.app.teach import node_parameters, TeachSettings
from bumper_mdp.io.errors import InputError


def test_teach_wires_the_nodes_as_the_launch_does_and_refuses_bad_options(tmp_path):
    settings = TeachSettings(bumps=5, payoff='coverage', session_dir=str(tmp_path),
                             speed=2.0)
    params = node_parameters(settings, 's')
    for name in ('teleop_recorder', 'keyboard_teleop'):  # the teleop counts as it cuts
        assert params[name]['bumps_per_presentation'] == 5
        assert params[name]['payoff'] == 'coverage' and params[name]['use_sim_time']
    assert params['base_sim']['publish_clock'] and params['base_sim']['real_time_factor'] == 2
    assert params['learner']['checkpoint'] == str(tmp_path / 's.learner.json')  # its own
    assert not node_parameters(TeachSettings(), 's')['keyboard_teleop']['use_sim_time']
    for bad, field in ((dict(bumps=0), '--bumps'), (dict(speed=100.0), '--speed'),
                       (dict(room=str(tmp_path / 'none.yaml')), '--room')):
        with pytest.raises(InputError, match=field):
            TeachSettings(**bad).check()
    assert main(['teach', '--bumps', '0']) == 2
