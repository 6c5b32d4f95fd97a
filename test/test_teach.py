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


def test_teach_lock_steps_off_real_time_and_runs_free_at_it():
    """Lock-stepped, one step per control tick: a finer step waits out the timeout."""
    from bumper_mdp.app.run_spec import LOCKSTEP_TIME_STEP
    fast = node_parameters(TeachSettings(speed=3.0), 's')['base_sim']
    assert fast['lockstep'] and fast['publish_clock']
    assert fast['time_step'] == LOCKSTEP_TIME_STEP == 1 / 20.0  # the drivers' control_rate
    real = node_parameters(TeachSettings(world='mujoco'), 's')['base_sim']
    assert not real['lockstep'] and not real['publish_clock'] and 'time_step' not in real
    assert real['world'] == 'mujoco'
    # the mux trusts the drivers' promises only while base_sim is lock-stepped
    assert node_parameters(TeachSettings(speed=3.0), 's')['cmd_vel_mux']['lockstepped_base']
    assert not node_parameters(TeachSettings(), 's')['cmd_vel_mux'].get('lockstepped_base')
    with pytest.raises(InputError, match='--speed'):
        TeachSettings(world='mujoco', speed=2.0).check()
    with pytest.raises(InputError, match='--world'):
        TeachSettings(world='markov').check()
