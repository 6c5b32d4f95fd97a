"""The one description of a run (bumper_mdp.app.run_spec): what each node is given."""

import pytest

from bumper_mdp.app.run_spec import (
    COUNTS_BUMPS, file_parameters, render, RunSpec, world_id)
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.resources import config_path


def by_key(spec, file=None):
    runs = render(spec, file) if file else render(spec)
    return {run.node.key: run.parameters for run in runs}


def test_a_world_is_named_by_its_kind_its_file_and_the_files_content(tmp_path):
    assert world_id('room').startswith('room:square@')  # the shipped defaults
    assert world_id('markov').startswith('markov:paper_table1@')
    room = tmp_path / 'mine.yaml'
    room.write_text('a')
    first = world_id('room', room_file=str(room), model_file='ignored.yaml')
    room.write_text('b')  # an edited copy is another world
    assert first.startswith('room:mine@') and world_id('room', str(room)) != first
    with pytest.raises(InputError,
                       match=r"world: must be room or markov or mujoco \(got 'lawn'\)"):
        world_id('lawn')
    with pytest.raises(InputError, match=r'model_file: cannot be read: .*gone.yaml'):
        world_id('markov', room_file=str(room), model_file=str(tmp_path / 'gone.yaml'))


@pytest.mark.parametrize('operator', ['scripted', 'keyboard'])
def test_the_bumps_are_set_once_and_every_node_that_counts_them_agrees(operator):
    nodes = by_key(RunSpec(robots=2, operator=operator, bumps=7))
    counting = {k for k, p in nodes.items() if 'bumps_per_presentation' in p}
    assert counting == {f'robot{i}/{n}' for i in (1, 2) for n in COUNTS_BUMPS
                        if n != ('keyboard_teleop' if operator == 'scripted'
                                 else 'scripted_operator')}
    assert {nodes[k]['bumps_per_presentation'] for k in counting} == {7}
    # not given: no node is given one, so the parameter file's count holds for all
    assert not any('bumps_per_presentation' in p for p in by_key(RunSpec()).values())


def test_a_fleet_s_robots_get_their_own_seed_and_session_and_the_learner_no_clock():
    nodes = by_key(RunSpec(robots=3, seed=10, use_sim_time=True, session_name='demo'))
    assert [nodes[f'robot{i}/base_sim']['seed'] for i in (1, 2, 3)] == [10, 11, 12]
    assert [nodes[f'robot{i}/scripted_operator']['seed'] for i in (1, 2, 3)] == [10, 11, 12]
    assert [nodes[f'robot{i}/teleop_recorder']['session_name'] for i in (1, 2, 3)] == [
        'demo_robot1', 'demo_robot2', 'demo_robot3']
    assert nodes['learner']['use_sim_time'] is False  # it follows no robot's clock
    assert nodes['robot1/base_sim']['use_sim_time'] is False  # it is the clock
    assert nodes['robot1/base_sim']['publish_clock'] is True
    assert nodes['robot2/policy_executor']['use_sim_time'] is True
    one = by_key(RunSpec(use_sim_time=True, seed=4))
    assert one['learner']['use_sim_time'] is False and one['base_sim']['seed'] == 4
    assert [by_key(RunSpec(robots=2))[f'robot{i}/base_sim']['seed'] for i in (1, 2)] == [0, 1]


def test_a_teaching_run_hands_the_robot_over_to_the_best_strategy():
    runs = {run.node.key: run for run in render(RunSpec(operator='keyboard'))}
    assert runs['policy_executor'].parameters['enabled'] is False  # it waits for you
    assert runs['keyboard_teleop'].parameters['executor'] == 'policy_executor'
    assert 'strategy' not in runs['policy_executor'].node.remaps
    best = {run.node.key: run for run in render(RunSpec(
        robots=2, operator='keyboard', executor_follows='best_strategy'))}
    assert best['robot2/policy_executor'].node.remaps['strategy'] == '/best_strategy'
    assert 'executor' not in by_key(RunSpec(operator='keyboard', executor_enabled=True))[
        'keyboard_teleop']


@pytest.mark.parametrize('changes, field', [
    ({'robot': 'roomba'}, 'robot'), ({'sensor': 'sonar'}, 'sensor'),
    ({'operator': 'ai'}, 'operator'), ({'world': 'lawn'}, 'world'),
    ({'robots': 0}, 'robots'), ({'robots': True}, 'robots'),
    ({'context': 'sideways'}, 'context'),
    ({'robot': 'kobuki', 'lockstep': True}, 'lockstep'),
    ({'robot': 'create3', 'sensor': 'scan'}, 'sensor'),
    ({'world': 'markov', 'sensor': 'scan'}, 'sensor'),
    ({'executor_follows': 'presentations'}, 'executor_follows')])
def test_a_spec_that_cannot_run_is_refused_naming_the_field(changes, field):
    with pytest.raises(InputError) as e:
        RunSpec(**changes).check()
    assert e.value.field == field


def test_what_the_parameter_file_sets_names_the_learner_s_world_and_the_mux_trust(tmp_path):
    own = tmp_path / 'p.yaml'
    own.write_text('/**:\n  ros__parameters:\n    bumps_per_presentation: 3\n'
                   '/**/base_sim:\n  ros__parameters:\n    world: markov\n'
                   '    lockstep: true\n    publish_clock: true\n')
    file = file_parameters(str(own))
    assert file('base_sim') == {'bumps_per_presentation': 3, 'world': 'markov',
                                'lockstep': True, 'publish_clock': True}
    assert file('learner') == {'bumps_per_presentation': 3}
    nodes = by_key(RunSpec(), file)
    assert nodes['learner']['world'].startswith('markov:paper_table1@')
    assert nodes['cmd_vel_mux'] == {'lockstepped_base': True}
    assert 'lockstepped_base' not in by_key(RunSpec(lockstep=False), file)['cmd_vel_mux']
    shipped = file_parameters(str(config_path('bumper_mdp.yaml')))
    assert shipped('learner')['checkpoint'].startswith('$ROS_HOME')
    for bad in ('[1, 2]\n', 'a: [\n'):
        own.write_text(bad)
        with pytest.raises(InputError, match='params_file'):
            file_parameters(str(own))


def test_a_new_world_kind_is_one_registry_line_for_the_demo_and_teach(new_world, tmp_path):
    """A world registered beside the others: every front end takes it, no other edit."""
    from bumper_mdp.app.cli import build_parser
    from bumper_mdp.app.demo import Demo
    from bumper_mdp.app.demo_args import DemoOptions
    from bumper_mdp.app.teach import node_parameters, TeachSettings
    assert world_id(new_world).startswith(f'{new_world}:corridor@')
    nodes = by_key(RunSpec(world=new_world, sensor='scan'))
    assert nodes['base_sim']['world'] == new_world and 'scan_bumper' in nodes
    assert nodes['learner']['world'].startswith(f'{new_world}:corridor@')
    demo = Demo(DemoOptions(world=new_world, out=str(tmp_path)))
    assert demo.parameters('base_sim')['world'] == new_world and demo.bumps == 8
    args = build_parser().parse_args(['teach', '--world', new_world])
    settings = TeachSettings(world=args.world, session_dir=str(tmp_path)).check()
    assert node_parameters(settings, 's')['base_sim']['world'] == new_world
