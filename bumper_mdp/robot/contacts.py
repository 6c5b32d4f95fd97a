"""
A robot's own bumper reports made into bumps: one per new contact, none while held.

Robots report contacts in two ways. A Create 3 publishes, over and over, the hazards
it senses now (``irobot_create_msgs/HazardDetectionVector``): :meth:`ContactEdges.held`
takes such a report. A Kobuki publishes an event when a bumper is pressed and when it
is released (``kobuki_ros_interfaces/BumperEvent``): :meth:`ContactEdges.press` and
:meth:`ContactEdges.release` take those. Either way each of the robot's contact names
(a frame id, a bumper) maps to a state, and a state fires when it goes from no contact
held to one: two frames of one state pressed together, or one after the other without
a release between, are one bump. No ROS here: the relays (``nodes/hazard_relay.py``,
``nodes/kobuki_relay.py``) feed it.
"""

import math
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Set

from bumper_mdp.io.errors import InputError

#: The Create 3's bumper frames, left to right, and the package's default state of
#: each: a head-on hit counts as left, as the room world counts a contact at 0 degrees.
CREATE3_FRAMES = ('bump_left', 'bump_front_left', 'bump_front_center', 'bump_front_right',
                  'bump_right')
CREATE3_STATES = ('left_bumper', 'left_bumper', 'left_bumper', 'right_bumper',
                  'right_bumper')
#: The Kobuki's bumpers (BumperEvent.LEFT, CENTER, RIGHT = 0, 1, 2) and their states.
KOBUKI_BUMPERS = ('left', 'center', 'right')
KOBUKI_STATES = ('left_bumper', 'left_bumper', 'right_bumper')


def state_map(contacts: Sequence[str], states: Sequence[str], field: str = 'states',
              ) -> Dict[str, str]:
    """
    Return ``{contact: state}``; ``states`` is one per contact, or ``['']`` (the names).

    InputError naming ``field`` if the lengths differ or a name is empty.
    """
    states = list(states)
    if states == ['']:
        states = list(contacts)
    if len(states) != len(contacts):
        raise InputError(field, states, f'must name one state per contact {list(contacts)} '
                         "(or [''] : the contacts' own names)")
    for name in list(contacts) + states:
        if not isinstance(name, str) or not name:
            raise InputError(field, states, 'names must be non-empty strings')
    return dict(zip(contacts, states))


class ContactEdges:
    """
    One bump per new contact; see the module docstring.

    ``release_timeout`` (s): with :meth:`held` reports, a contact not reported for this
    long is released (a robot that reports only while something is held); 0: never
    by time, only by a report without it or :meth:`release`.
    """

    def __init__(self, state_of: Mapping[str, str], release_timeout: float = 0.5):
        if not (math.isfinite(release_timeout) and release_timeout >= 0.0):
            raise InputError('release_timeout', release_timeout, 'must be >= 0 s')
        self.state_of = dict(state_of)
        self.release_timeout = float(release_timeout)
        self.seen: Dict[str, float] = {}   # contact held -> when last reported (s)

    def _held_states(self, now: float) -> Set[str]:
        return {self.state_of[c] for c, t in self.seen.items()
                if not self.release_timeout or now - t <= self.release_timeout}

    def held(self, now: float, contacts: Iterable[str]) -> List[str]:
        """
        Take a report of every contact held at ``now``; return the states that fired.

        Contacts it does not know are ignored (see :meth:`unknown`).
        """
        before = self._held_states(now)
        self.seen = {c: now for c in contacts if c in self.state_of}
        return self._fired(before, now)

    def press(self, now: float, contact: str) -> List[str]:
        """Take a press event; return the state that fired (or nothing: already held)."""
        if contact not in self.state_of:
            return []
        before = self._held_states(now)
        self.seen[contact] = now
        return self._fired(before, now)

    def release(self, contact: str) -> None:
        """Take a release event."""
        self.seen.pop(contact, None)

    def _fired(self, before: Set[str], now: float) -> List[str]:
        fired = self._held_states(now) - before
        return sorted(fired)

    def unknown(self, contacts: Iterable[str]) -> Optional[List[str]]:
        """Return the contacts it has no state for (None if it knows them all)."""
        out = sorted(set(contacts) - set(self.state_of))
        return out or None
