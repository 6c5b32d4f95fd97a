"""The kinds of world by name (``sim.worlds``): each read, checked and built the same way."""

import math

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.model import load_model
from bumper_mdp.sim.markov_world import MarkovWorld
from bumper_mdp.sim.room import RoomWorld
from bumper_mdp.sim.worlds import WorldOptions, WORLDS
from conftest import ROOT

OPTIONS = WorldOptions(radius=0.17, turn_angles=(math.pi / 2, -math.pi / 2),
                       metres_per_payoff=1.0)


@pytest.mark.parametrize('name, world_type, has_walls', [
    ('room', RoomWorld, True), ('markov', MarkovWorld, False)])
def test_each_kind_builds_its_world_from_its_shipped_file(name, world_type, has_walls):
    kind = WORLDS[name]
    definition = kind.load(config_path(kind.default_file))
    world = kind.build(definition, np.random.default_rng(0), OPTIONS)
    assert isinstance(world, world_type) and world.in_contact is False
    assert world.walls.shape[1:] == (2, 2) and (len(world.walls) > 0) == has_walls
    assert kind.scans == has_walls  # a lidar needs walls to see
    # the same seed, the same start
    again = kind.build(definition, np.random.default_rng(0), OPTIONS)
    assert (again.x, again.y, again.theta) == (world.x, world.y, world.theta)


def test_the_markov_world_classifies_into_its_models_decisions_and_a_room_any_turn():
    model = WORLDS['markov'].load(config_path('paper_table1.yaml'))
    assert WORLDS['markov'].decisions(model) == ('back_turn_left', 'back_turn_right')
    room = WORLDS['room'].load(config_path('rooms/square.yaml'))
    assert WORLDS['room'].decisions(room) is None
    assert {k.file_parameter for k in WORLDS.values()} == {'room_file', 'model_file'}


def test_a_drift_it_cannot_switch_to_is_refused_by_name(tmp_path):
    markov, room = WORLDS['markov'], WORLDS['room']
    table1 = load_model(config_path('paper_table1.yaml'))
    markov.check_drift('swapped.yaml', table1,
                       load_model(ROOT / 'config' / 'paper_table1_swapped.yaml'), OPTIONS)
    other = tmp_path / 'other.yaml'
    other.write_text(config_path('paper_table1.yaml').read_text().replace(
        'left_bumper', 'front_bumper'))
    with pytest.raises(InputError, match='drift_file'):
        markov.check_drift(str(other), table1, load_model(other), OPTIONS)
    square = room.load(config_path('rooms/square.yaml'))
    tight = tmp_path / 'tight.yaml'
    tight.write_text('walls: [[0, 0], [4, 0], [4, 4], [0, 4]]\nstart: [0.1, 2, 0]\n')
    with pytest.raises(InputError, match='start'):
        room.check_drift(str(tight), square, room.load(tight), OPTIONS)
