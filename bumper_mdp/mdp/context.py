"""
Context states: the bumper zone and what was observed at the bump (no ROS).

The method's state need not be the bumper alone: it can be anything observed at a
bump, so long as the chain over it is closer to Markov. What a turn is worth depends
on where the robot stands when a bumper fires, and that depends on what it did just
before. A **context kind** says what is observed and how it is binned:

* ``none``: nothing; the state is the zone (the paper's model, the default);
* ``short_leg``: whether the leg before this bump (the forward path driven since the
  bump before, :func:`forward_path`) was shorter than :data:`SHORT_LEG` m: ``short``
  or ``long``;
* ``previous_zone``: the zone of the bump before this one;
* ``previous_zone_short_leg``: both.

The states are the zones times the context's labels, zone-major: state
``zone * L + label``, named ``left_bumper|short`` (the zone's name alone for
``none``). The inverse and direct problems are unchanged: ``m`` grows.

A leg is unknown at the first bump of a run (no bump before it); it counts as long.
The first bump's previous zone is its own.
"""

from dataclasses import dataclass
import math
from typing import Callable, Dict, Optional, Sequence, Tuple

from bumper_mdp.io.errors import InputError

#: A leg shorter than this (m) is ``short`` (``short_leg``).
SHORT_LEG = 2.0
#: What separates a zone from its context in a state's name.
SEPARATOR = '|'


@dataclass(frozen=True)
class Observation:
    """What is known when a bumper fires (0-based zone numbers)."""

    zone: int                            # the zone that fired
    leg: Optional[float] = None          # m driven forward since the bump before
    previous_zone: Optional[int] = None  # the zone of the bump before


def _short(o: Observation) -> int:
    return 0 if o.leg is not None and o.leg < SHORT_LEG else 1


def _previous(o: Observation) -> int:
    return o.zone if o.previous_zone is None else o.previous_zone


@dataclass(frozen=True)
class ContextKind:
    """
    One way to observe a context: its labels, given the zones, and an observation's label.

    ``labels(zones)`` names the context's values (``zones``: their names);
    ``label(observation, m)`` is the 0-based one an observation has (``m``: how many
    zones there are).
    """

    name: str
    doc: str
    labels: Callable[[Sequence[str]], Tuple[str, ...]]
    label: Callable[[Observation, int], int]


def _leg_labels(zones: Sequence[str]) -> Tuple[str, ...]:
    return ('short', 'long')


def _zone_labels(zones: Sequence[str]) -> Tuple[str, ...]:
    return tuple(f'after_{z}' for z in zones)


#: The context kinds, by the name files and parameters give them.
CONTEXT_KINDS: Dict[str, ContextKind] = {k.name: k for k in (
    ContextKind('none', 'the zone alone', lambda zones: ('',), lambda o, m: 0),
    ContextKind('short_leg', f'whether the leg before the bump was shorter than '
                f'{SHORT_LEG:g} m', _leg_labels, lambda o, m: _short(o)),
    ContextKind('previous_zone', 'the zone of the bump before', _zone_labels,
                lambda o, m: _previous(o)),
    ContextKind('previous_zone_short_leg', 'the zone before, and whether the leg was '
                'short', lambda zones: tuple(f'{z}{SEPARATOR}{s}' for z in _zone_labels(zones)
                                             for s in _leg_labels(zones)),
                lambda o, m: 2 * _previous(o) + _short(o)),
)}
#: The default: the paper's states.
DEFAULT_CONTEXT = 'none'


def context_kind(name: object, field: str = 'context') -> ContextKind:
    """Return the registered :class:`ContextKind` ``name``; InputError naming the kinds."""
    kind = CONTEXT_KINDS.get(name) if isinstance(name, str) else None
    if kind is None:
        raise InputError(field, name, f'must be one of {", ".join(CONTEXT_KINDS)}')
    return kind


@dataclass(frozen=True)
class ContextStates:
    """The states of a context kind over some zones: numbers, names, and back."""

    zones: Tuple[str, ...]
    kind: ContextKind

    @classmethod
    def of(cls, zones: Sequence[str], context: object = DEFAULT_CONTEXT) -> 'ContextStates':
        """Build the states of ``zones`` (names, 0-based order) under a context kind's name."""
        if not zones:
            raise InputError('zones', list(zones), 'needs at least one zone')
        kind = context_kind(context)
        for n, z in enumerate(zones):
            if kind.name != DEFAULT_CONTEXT and SEPARATOR in z:
                raise InputError(f'states[{n}]', z, f'a zone under a context has no '
                                 f'{SEPARATOR!r} in its name')
        return cls(tuple(zones), kind)

    @property
    def labels(self) -> Tuple[str, ...]:
        """Return the context's labels."""
        return self.kind.labels(self.zones)

    @property
    def m(self) -> int:
        """Return the number of states."""
        return len(self.zones) * len(self.labels)

    @property
    def names(self) -> Tuple[str, ...]:
        """Return the states' names, zone-major: ``left_bumper|short``."""
        return tuple(z if not c else f'{z}{SEPARATOR}{c}' for z in self.zones
                     for c in self.labels)

    def state(self, observation: Observation) -> int:
        """Return the 0-based state of an observation; InputError if its zone is unknown."""
        z = observation.zone
        if not 0 <= z < len(self.zones):
            raise InputError('zone', z, f'must be in 0..{len(self.zones) - 1}')
        p = observation.previous_zone
        if p is not None and not 0 <= p < len(self.zones):
            raise InputError('previous_zone', p, f'must be in 0..{len(self.zones) - 1}')
        if observation.leg is not None and not math.isfinite(observation.leg):
            raise InputError('leg', observation.leg, 'must be a finite distance')
        return z * len(self.labels) + self.kind.label(observation, len(self.zones))

    @property
    def zones_of_states(self) -> Tuple[int, ...]:
        """Return the 0-based zone of each state."""
        return zones_of(self.names)

    @property
    def mirrors(self) -> Tuple[Optional[int], ...]:
        """Return each state's mirror image (:func:`mirrors_of`)."""
        return mirrors_of(self.names)

    @property
    def shared_mirrors(self) -> Optional[Tuple[Optional[int], ...]]:
        """Return the mirror images discovery shares with (:func:`shared_mirrors_of`)."""
        return shared_mirrors_of(self.names)

    def zone(self, state: int) -> int:
        """Return the 0-based zone of a state."""
        return state // len(self.labels)

    def label(self, state: int) -> str:
        """Return the context label of a state (empty for ``none``)."""
        return self.labels[state % len(self.labels)]

    def spread(self, per_zone: Sequence[float]) -> Tuple[float, ...]:
        """Return a value per zone (a turn, a decision) as one per state: same in each context."""
        if len(per_zone) != len(self.zones):
            raise InputError('per_zone', len(per_zone), f'must have one per zone '
                             f'({len(self.zones)})')
        return tuple(per_zone[self.zone(i)] for i in range(self.m))


def mirror_zone(zone: str) -> str:
    """Return the name of a zone's mirror image: ``left`` and ``right`` swapped."""
    return '_'.join({'left': 'right', 'right': 'left'}.get(w, w) for w in zone.split('_'))


def mirrors_of(states: Sequence[str]) -> Tuple[Optional[int], ...]:
    """
    Return each state's mirror image: the same context in the mirrored zone (or None).

    Zones whose names differ by ``left`` and ``right`` are each other's images
    (:func:`mirror_zone`): on a robot symmetric about its heading, a turn of ``a`` at
    one is like a turn of ``-a`` at the other. A zone that is its own image has none.
    """
    return tuple(None if (m := f'{mirror_zone(z)}{rest}') == s or m not in states
                 else states.index(m)
                 for s in states for z, rest in [_split(s)])


def _split(state: str) -> Tuple[str, str]:
    zone, sep, label = state.partition(SEPARATOR)
    return zone, sep + label


def shared_mirrors_of(states: Sequence[str]) -> Optional[Tuple[Optional[int], ...]]:
    """
    Return the mirror images discovery shares what it learns with: with a context only.

    Over the zones alone a state has the data of a whole zone, and sharing with the
    mirror only biases it where a room is not symmetric (the square's best turns are
    -135 and 180 degrees): seeds 16-25 of ``bench discovery``, 3.45 m per bump apart
    against 3.12 shared. Over the short-leg contexts, where each state has a fraction
    of the data, it gains: 3.60 to 3.95 in the square, 1.97 to 2.31 in the furnished
    room (docs/benchmarks.md).
    """
    return mirrors_of(states) if any(SEPARATOR in s for s in states) else None


def zone_names(states: Sequence[str]) -> Tuple[str, ...]:
    """Return the zones states are of, in order, by their names (``zone|label``)."""
    return tuple(dict.fromkeys(_split(s)[0] for s in states))


def zones_of(states: Sequence[str]) -> Tuple[int, ...]:
    """Return the 0-based zone of each state, by its name (``zone|label``)."""
    zones = zone_names(states)
    return tuple(zones.index(_split(s)[0]) for s in states)


def forward_path(before: Tuple[float, float, float], after: Tuple[float, float, float]
                 ) -> float:
    """
    Return the forward path (m) between two odometry poses ``(x, y, yaw)``.

    The distance between them if the move was along the heading before it, else 0: a
    back-up is no forward path, and neither is a turn in place. The recorder's useful
    path and a leg are both counted so.
    """
    (px, py, pyaw), (x, y, _) = before, after
    dx, dy = x - px, y - py
    return math.hypot(dx, dy) if dx * math.cos(pyaw) + dy * math.sin(pyaw) > 0.0 else 0.0


class ContextTracker:
    """
    Follows a robot's odometry and bumps, and says what is observed at each bump.

    ``moved(d)`` adds forward path (:func:`forward_path`) to the leg; ``bumped(zone)``
    at a bump gives its :class:`Observation` and starts the next leg. The leg before a
    bump is the forward path since the bump before it: a reaction's back-up and turn
    add nothing, so a bump during a reaction has a leg of about 0. One rule serves the
    recorder, the drivers and the benchmarks, so they agree on the state.
    """

    def __init__(self) -> None:
        self.leg: Optional[float] = None          # None: unknown (no bump yet)
        self.previous_zone: Optional[int] = None

    def moved(self, distance: float) -> None:
        """Add ``distance`` m of forward path to the leg."""
        if self.leg is not None and math.isfinite(distance) and distance > 0:
            self.leg += distance

    def bumped(self, zone: int) -> Observation:
        """Return what is observed at a bump in ``zone``; the next leg starts here."""
        o = Observation(zone, self.leg, self.previous_zone)
        self.previous_zone, self.leg = zone, 0.0
        return o
