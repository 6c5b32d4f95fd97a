"""
Velocity arbitration as twist_mux does it (no ROS): priorities, timeouts, locks.

Each velocity source has a priority (0-255, higher wins) and a timeout: a source whose
last command is older than its timeout has expired (timeout 0: it never expires).
Each lock (a ``std_msgs/Bool`` topic) has a priority too; it is engaged while its last
message said true, or, with a timeout > 0, when no message came within the timeout
(a heartbeat: a lock whose publisher dies stops the robot). An engaged lock masks
every source of a lower priority. The selected source is the unmasked, unexpired
one of the highest priority (the first configured on a tie; priority 0 never wins);
only its commands go out.

One difference from twist_mux, on purpose: when the selection falls to nobody (every
source expired or masked) one zero command goes out, so a base whose own command
timeout is long stops at once. And a source may promise that its command holds
until a time (a command horizon). On a robot (the default) a promise changes
nothing: a source that stops sending commands expires after its timeout, whatever it
promised, so a dead driver never keeps the robot moving. Only with a lock-stepped
simulator (``lockstepped``), whose clock jumps over the stretch in one step, does a
promise keep its source from expiring until it ends. Either way a promise never
selects a source: one from a source that has expired is ignored.
"""

from dataclasses import dataclass
import math
from typing import Any, Iterable, List, Optional, Sequence

from bumper_mdp.io.errors import InputError

PRIORITY_RANGE = (0, 255)
#: What a small base saturates at (m/s, rad/s): the mux and base_sim clip commands to
#: these by default, so an absurd command never reaches the wheels.
MAX_LINEAR_SPEED, MAX_ANGULAR_SPEED = 2.0, 10.0


def clipped(values: Iterable[float], limit: float, field: str = 'twist') -> List[float]:
    """Return ``values`` clipped to +-``limit``; InputError ``field`` if one is not finite."""
    out: List[float] = []
    for v in values:
        if not math.isfinite(v):
            raise InputError(field, v, 'must be finite')
        out.append(min(max(v, -limit), limit))
    return out


@dataclass
class Input:
    """A velocity source or a lock: where it listens and how it ranks."""

    name: str
    topic: str
    timeout: float   # s; 0: never expires
    priority: int    # 0..255, higher wins
    stamp: float = -math.inf   # when the last message came (clock s)
    value: bool = False        # a lock's last message
    hold: float = -math.inf    # a source's command holds until then (clock s)

    def __post_init__(self) -> None:
        check_input(self.name, self.topic, self.timeout, self.priority)

    def expired(self, now: float) -> bool:
        """
        Whether the last message is older than the timeout (never with timeout 0).

        A message stamped after ``now`` came before the clock jumped back (a simulator
        reset, a bag replayed again): it has expired, whatever the timeout.
        """
        if self.stamp > now:
            return True
        return self.timeout > 0.0 and now - max(self.stamp, self.hold) > self.timeout


def check_input(name: str, topic: Any, timeout: Any, priority: Any) -> None:
    """Refuse a source or lock that cannot work, naming the parameter and value."""
    if not isinstance(topic, str) or not topic:
        raise InputError(f'{name}.topic', topic, 'must be a topic name')
    if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout >= 0):
        raise InputError(f'{name}.timeout', timeout, 'must be a finite number of seconds '
                         '>= 0 (0: never expires)')
    lo, hi = PRIORITY_RANGE
    if not (isinstance(priority, int) and lo <= priority <= hi):
        raise InputError(f'{name}.priority', priority, f'must be an integer in {lo}..{hi}')


class Arbiter:
    """Chooses which source drives; feed it messages, ask it what goes out."""

    def __init__(self, sources: Iterable[Input], locks: Iterable[Input] = (),
                 lockstepped: bool = False) -> None:
        self.sources, self.locks = list(sources), list(locks)
        self.lockstepped = lockstepped  # promises keep sources alive (see the module)
        names = [s.name for s in self.sources] + [lk.name for lk in self.locks]
        if len(set(names)) != len(names):
            raise InputError('topics', names, 'names must be unique')
        if not self.sources:
            raise InputError('topics', [], 'at least one velocity source is needed')

    def lock_priority(self, now: float) -> int:
        """Return the highest priority of an engaged lock (0: none engaged)."""
        return max((lk.priority for lk in self.locks
                    if lk.value or lk.expired(now)), default=0)

    def selected(self, now: float) -> Optional[Input]:
        """Return the source that drives now, or None."""
        floor = self.lock_priority(now)
        best: Optional[Input] = None
        top = 0
        for s in self.sources:
            if s.expired(now) or s.stamp == -math.inf or s.priority < floor:
                continue
            if s.priority > top:
                best, top = s, s.priority
        return best

    def command(self, name: str, now: float) -> bool:
        """Take a command from source ``name``; returns whether it goes out."""
        source = self._find(self.sources, name)
        source.stamp = now
        return self.selected(now) is source

    def promise(self, name: str, until: float, now: float) -> bool:
        """
        Take source ``name``'s promise that its command holds until ``until``.

        Returns whether the promise goes out (its source drives now). A promise is
        bounded by the caller. It keeps its source from expiring only when the base is
        ``lockstepped``, and never revives one that expired or sent no command.
        """
        source = self._find(self.sources, name)
        if source.stamp == -math.inf or source.expired(now):
            return False
        if self.lockstepped:
            source.hold = until
        return self.selected(now) is source

    def lock(self, name: str, value: bool, now: float) -> None:
        """Take a lock's message (true: engaged)."""
        lk = self._find(self.locks, name)
        lk.stamp, lk.value = now, bool(value)

    @staticmethod
    def _find(inputs: Sequence[Input], name: str) -> Input:
        for x in inputs:
            if x.name == name:
                return x
        raise KeyError(name)
