"""
The kinds of world ``base_sim`` simulates, by name: how each is read, checked and built.

``base_sim`` asks :data:`WORLDS` for its ``world`` parameter's kind and does the same
for each: no branch of its own on which world it is.
"""

from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from bumper_mdp.mdp.model import check_same_names, ControlledMarkovChain, load_model
from bumper_mdp.sim import World
from bumper_mdp.sim.markov_world import MarkovWorld
from bumper_mdp.sim.room import check_start, load_room, Room, RoomWorld


@dataclass(frozen=True)
class WorldOptions:
    """What ``base_sim``'s parameters say of any world; a kind takes what it uses."""

    radius: float                    # the robot disc's (m)
    turn_angles: Sequence[float]     # the heading change of each decision (rad)
    metres_per_payoff: float         # a Markov world's forward travel per payoff unit


@dataclass(frozen=True)
class WorldKind:
    """
    One kind of world.

    ``file_parameter`` names the parameter of its file, ``default_file`` the shipped
    one (config-relative) used when it is empty; ``load`` reads a file into the
    world's definition (a room, a model); ``check_drift`` refuses, at start, a
    definition it could not switch to (``(file, definition, drift, options)``);
    ``build`` makes the world; ``decisions`` names the decisions its reactions are
    classified into (None: it takes any turn); ``scans``: it has walls a simulated
    lidar can see (it is a :class:`~bumper_mdp.sim.ScanningWorld`); ``free_running``:
    it runs on its own clock and is never lock-stepped, as a robot (a physics engine).
    """

    name: str
    file_parameter: str
    default_file: str
    load: Callable[[str], Any]
    check_drift: Callable[[str, Any, Any, WorldOptions], None]
    build: Callable[[Any, np.random.Generator, WorldOptions], World]
    decisions: Callable[[Any], Optional[Tuple[str, ...]]]
    scans: bool
    free_running: bool = False


def _room_drift(path: str, room: Room, drift: Room, options: WorldOptions) -> None:
    check_start(drift, options.radius)


def _model_drift(path: str, model: ControlledMarkovChain, drift: ControlledMarkovChain,
                 options: WorldOptions) -> None:
    check_same_names('drift_file', path, model, drift)


def _mujoco_world(room: Room, rng: np.random.Generator, options: WorldOptions) -> World:
    from bumper_mdp.sim.mujoco_world import MujocoWorld  # needs mujoco: only when used
    return MujocoWorld(room, rng, options.radius)


#: Every kind, by the name ``base_sim``'s ``world`` parameter takes.
WORLDS: Dict[str, WorldKind] = {kind.name: kind for kind in (
    WorldKind('room', 'room_file', 'rooms/square.yaml', load_room, _room_drift,
              lambda room, rng, o: RoomWorld(room, rng, o.radius),
              lambda room: None, scans=True),
    WorldKind('markov', 'model_file', 'paper_table1.yaml', load_model, _model_drift,
              lambda model, rng, o: MarkovWorld(model, o.turn_angles, rng,
                                                o.metres_per_payoff, width=2 * o.radius),
              lambda model: tuple(model.decisions), scans=False),
    WorldKind('mujoco', 'room_file', 'rooms/square.yaml', load_room, _room_drift,
              _mujoco_world, lambda room: None, scans=True, free_running=True))}
