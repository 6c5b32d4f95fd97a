"""
How far a simulated world steps: command horizons (lock-step) and free-running catch-up.

``base_sim`` asks these for the number of time steps to take; they hold no ROS and
no world. A controller's promise (``cmd_vel_horizon``) says its command holds until a
time: :func:`promised_until` says whether it holds for the command just taken, and
until when. A free-running world (a robot's stand-in) makes up for a late timer:
:func:`steps_due` says how many steps the wall clock asks for, and how many it skips
when it is too far behind.

Tests: test_base_sim.py.
"""

from dataclasses import dataclass
from typing import Optional, Tuple

#: The longest stretch of simulated time one promised command is integrated (s).
MAX_HORIZON = 10.0
#: Free-running: the most world time one timer call makes up for (s); beyond, skipped.
MAX_CATCH_UP = 1.0


@dataclass(frozen=True)
class Promise:
    """A controller's promise: its twist ``(linear, angular)`` holds until ``until_ns``."""

    until_ns: int
    linear: float
    angular: float


def promised_until(promise: Optional[Promise], command: Tuple[float, float], now_ns: int,
                   against_contact: bool, scanned: bool) -> Optional[int]:
    """
    Return until when (ns) ``promise`` holds for ``command`` just taken; None: one step.

    It holds only for the twist it promised, while nothing else can change the
    command within its stretch: not while someone reads the scan (a bump from the scan
    may come at any tick), nor for a forward command while the robot is against what
    it bumped (one sent before the bump was heard: the reaction comes with the next
    command). At most :data:`MAX_HORIZON` s ahead; a promise that has ended holds
    nothing.
    """
    if promise is None or (promise.linear, promise.angular) != command:
        return None
    if scanned or (against_contact and command[0] > 0.0):
        return None
    if promise.until_ns <= now_ns:
        return None
    return min(promise.until_ns, now_ns + int(MAX_HORIZON * 1e9))


def steps_due(elapsed: float, factor: float, dt: float, done: int) -> Tuple[int, int]:
    """
    Return ``(steps to take, steps skipped)`` of a free-running world now.

    ``elapsed`` wall seconds since it started, running ``factor`` times the wall clock in
    steps of ``dt``, ``done`` taken (skipped ones counted) so far. Behind by more than
    :data:`MAX_CATCH_UP` s of its time, it takes that much and skips the rest.
    """
    due = int(elapsed * factor / dt) - done
    most = max(1, int(MAX_CATCH_UP / dt))
    return (most, due - most) if due > most else (max(due, 0), 0)
