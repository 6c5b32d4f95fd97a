"""
A simulated bumper switch: which contacts are bump events, debounced as a driver does.

A world reports the zone that newly touched something at each step; a real bumper
driver does not pass every such touch on. :class:`BumperSwitch` makes the events
``base_sim`` publishes: a contact within ``debounce`` s of the bumper's release is the
same contact (a command still in flight when the robot stopped pushes it against the
wall again), no new event; while the robot keeps pushing forward against what it
bumped, the event is said again every ``repeat`` s (a real bumper reports its state,
and an event lost on the way must not stall the loop). No ROS here.

Tests: test_base_sim.py.
"""

from dataclasses import dataclass
from typing import Optional, Tuple


@dataclass
class Contact:
    """A bumper held pressed: its zone and when its last event was said (s)."""

    zone: str
    last_event: float


@dataclass
class SwitchEvent:
    """A step's bump event: the zone, and whether it repeats a held contact."""

    zone: str
    repeated: bool = False


class BumperSwitch:
    """Debounces a world's contacts into bump events; see the module docstring."""

    def __init__(self) -> None:
        self.bumps = 0  # new contacts so far (repeats and bounces not counted)
        self.pressed: Optional[Contact] = None  # while a bumper is pressed
        self.released: Optional[Tuple[Contact, float]] = None  # the last release, and when

    def step(self, t: float, fired: Optional[str], in_contact: bool, pushing: bool,
             debounce: float, repeat: float) -> Optional[SwitchEvent]:
        """
        Take one step of the world ending at ``t`` s; return the event to say, if any.

        ``fired``: the zone that newly touched in the step; ``in_contact``: whether it
        still touches at its end; ``pushing``: whether it was commanded forward.
        ``debounce`` and ``repeat`` (s; a repeat of 0: never said again) are taken as
        they are now: they may change between steps.
        """
        event = None
        if fired is not None:
            if self.released is not None and t - self.released[1] < debounce:
                # let go of for less than the debounce time: the same contact again
                self.pressed = self.released[0]
            else:
                self.bumps += 1
                self.pressed = Contact(fired, t)
                event = SwitchEvent(fired)
        elif in_contact and self.pressed is not None and pushing and repeat > 0.0 and \
                t - self.pressed.last_event >= repeat:
            self.pressed.last_event = t
            event = SwitchEvent(self.pressed.zone, repeated=True)
        if not in_contact and self.pressed is not None:
            self.released = (self.pressed, t)
            self.pressed = None
        return event
